"""What the autopilot step's speed-ups (issue 15, session 21) rest on, checked where it can
break: `ndarray.dot` gives the same bits as `@` for every matrix the step multiplies (it uses
`.dot` for the matmul ufunc's dispatch cost; a numpy whose two paths summed differently would
move the outputs), and Kinematics refuses a gains file whose model rows have the terms its
eta leaves out as structural zeros."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from steepland_autopilot.autopilot import Autopilot, load_gains
from steepland_autopilot.kinematics import Kinematics


def _step_matrices(ap: Autopilot) -> dict[str, np.ndarray]:
    out = {}
    for axis, f in (("lat", ap.lat), ("lon", ap.lon)):
        out[f"{axis} step"] = f._step_matrix
        out[f"{axis} step held"] = f._step_matrix_held
        out[f"{axis} half"] = f._half_matrix
        out[f"{axis} meas"] = f._meas_matrix
        out.update({f"{axis} gain {k}": F for k, F in f.gains.items()})
        out[f"{axis} law"] = ap._law_fused[axis]
    out.update({"lateral A": ap.law_l["A"], "longitudinal Az": ap.law_g["Az"], "Aw": ap.Aw_lon,
                "equilibrium": ap._eq_fused, "Cw9 u row": ap._cw9_u[None, :], "Cw9 alpha row": ap._cw9_a[None, :]})
    return out


def test_dot_gives_the_bits_of_matmul_for_every_matrix_of_the_step():
    ap = Autopilot()
    rng = np.random.default_rng(15)
    for name, M in _step_matrices(ap).items():
        for _ in range(300):
            # states of the step's sizes, spread over many binades
            v = rng.standard_normal(M.shape[1]) * 10.0 ** rng.uniform(-6, 3, M.shape[1])
            assert np.array_equal(M.dot(v), M @ v), name
        row = M[0]                      # the step's vector-vector products (Cw9 rows)
        v = rng.standard_normal(M.shape[1])
        assert row.dot(v) == row @ v, name


@pytest.mark.parametrize("where", [("longitudinal", "A9", 4, 3), ("longitudinal", "A9", 5, 8),
                                   ("lateral", "law", "A", 5, 4), ("longitudinal", "D9", 5, 0)])
def test_a_gains_file_with_terms_eta_leaves_out_is_refused(where):
    g = copy.deepcopy(load_gains())
    *path, row, col = where
    node = g
    for key in path:
        node = node[key]
    node[row][col] = 0.25
    with pytest.raises(ValueError, match="assumes"):
        Kinematics(g)
