"""Design of the autopilot: discrete models, sampled-data LQR, steady-state Kalman gains.

    steepland design [--config FILE] [--report]

Modules: models (design models, wind generators, the 3D longitudinal model of eqs
118-120), discretize (eqs 94-98, Van Loan), cost (eqs 103-108), lqr (eq 109), kalman
(eqs 80-92), guidance (desired-path constants), pipeline (config -> gains file), report.
docs/autopilot.md has the derivations and the readings of the paper.
"""

from __future__ import annotations

from .pipeline import (
    DEFAULT_CONFIG,
    GAINS_FILE,
    GAINS_PATH,
    Design,
    gains_dict,
    load_config,
    run_design,
    write_gains,
)

__all__ = ["DEFAULT_CONFIG", "GAINS_FILE", "GAINS_PATH", "Design", "gains_dict", "load_config",
           "run_design", "write_gains", "main"]


def main(args) -> int:
    """The `steepland design` command."""
    design = run_design(getattr(args, "config", None))
    out = write_gains(design, getattr(args, "output", None))
    print(f"steepland design: gains written to {out}")
    if getattr(args, "report", False):
        from .report import report_lines
        print("\n".join(report_lines(design)))
    return 0
