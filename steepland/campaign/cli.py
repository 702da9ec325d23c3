"""`steepland campaign run|report`: registered on the main parser by steepland.commands.cli."""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("campaign", help="Monte Carlo landing campaigns on Dask, with touchdown-box risk",
                       description="Run a seeded Monte Carlo landing campaign (docs/campaigns.md).")
    csub = p.add_subparsers(dest="campaign_command", required=True)
    r = csub.add_parser("run", help="run (or resume) a campaign file, then write its report")
    r.add_argument("campaign", help="campaign file (TOML), e.g. campaigns/paper.toml")
    r.add_argument("--ssp", default="build/steepland.ssp", help="system archive (default: build/steepland.ssp)")
    r.add_argument("--out", help="results directory (default: results/campaigns/<name>)")
    r.add_argument("--workers", type=whole(0), default=None,
                   help="LocalCluster worker processes (default: the local cores; 0: in this process, no Dask)")
    r.add_argument("--scheduler", help="address of an existing Dask scheduler (tcp://host:8786)")
    r.add_argument("--runs", type=whole(0), help="override the file's N (extends or shortens the campaign)")
    r.add_argument("--max-runs", type=whole(1), help="run at most this many of the missing runs now")
    r.add_argument("--retry-failed", action="store_true", help="run the stored failed runs again")
    r.add_argument("--stall-timeout", type=whole(1), default=None, metavar="S",
                   help="seconds without a finished Dask task before the runs in flight are recorded as "
                        "failed and the campaign stops (default: runner.STALL_TIMEOUT, 600)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("--no-report", action="store_true", help="do not write the report afterwards")
    r.set_defaults(func=_cmd_run)
    q = csub.add_parser("report", help="write the report of a results directory")
    q.add_argument("out", help="results directory of a campaign")
    q.add_argument("--dest", help="report folder (default: OUT/report)")
    q.add_argument("--json", action="store_true", help="print summary.json instead of the markdown")
    q.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a [report] limit, e.g. --set bank_limit_deg=10 (repeatable)")
    q.set_defaults(func=_cmd_report)


def whole(least: int):
    """argparse type: a whole number >= least."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = least - 1
        if value < least:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number >= {least}")
        return value
    return parse


def failed_runs(out: str | Path, runs: int) -> list[int]:
    """The runs 0..runs-1 whose stored (latest) record is a failure: an FMU or master error,
    or a worker that died. A run that flew to the time limit without touching down is a
    result (the report counts it), not a failure."""
    from .store import read_runs
    t = read_runs(out, columns=["run", "status"])
    if t is None:
        return []
    return [r for r, s in zip(t.column("run").to_pylist(), t.column("status").to_pylist())
            if r < runs and s != "ok"]


def _cmd_run(args) -> int:
    from .runner import Campaign
    from .spec import CampaignError, load
    try:
        spec = load(args.campaign)
        if args.runs is not None:
            spec.runs = args.runs
        campaign = Campaign(spec, args.ssp, args.out)
        stall = {} if args.stall_timeout is None else {"stall_timeout": float(args.stall_timeout)}
        stats = campaign.run(workers=args.workers, scheduler=args.scheduler, max_runs=args.max_runs,
                             retry_failed=args.retry_failed, progress=not args.no_progress, **stall)
    except CampaignError as exc:
        print(f"steepland campaign: {exc}", file=sys.stderr)
        return 2
    print(f"{stats['out']}: {stats['stored']}/{stats['runs']} runs stored "
          f"(this time {stats['ok']} ok, {stats['failed']} failed, {stats['landed']} landed, "
          f"{stats['wall_s']:.1f} s, {stats['landings_per_minute']:.1f} landings/min)")
    if stats["interrupted"]:
        print("interrupted: run the same command again to resume", file=sys.stderr)
        return 130
    if not args.no_report and stats["stored"]:
        from .report import make_report
        rep = make_report(campaign.out)
        print(f"report: {Path(rep['dest']) / 'report.md'}")
    failed = failed_runs(campaign.out, stats["runs"])
    if failed:   # exit 1: the campaign ran, but not every stored run flew
        shown = ", ".join(map(str, failed[:10])) + (", ..." if len(failed) > 10 else "")
        print(f"steepland campaign: {len(failed)} of {stats['stored']} stored runs failed (runs {shown}); "
              "their errors are in the report; --retry-failed runs them again", file=sys.stderr)
        return 1
    return 0


def _cmd_report(args) -> int:
    from .report import make_report
    from .spec import REPORT_KEYS, CampaignError, report_limits
    limits = {}
    for item in args.set:
        key, _, value = item.partition("=")
        if key not in REPORT_KEYS or not value:
            print(f"steepland campaign report: --set {item}: KEY=VALUE with KEY one of "
                  f"{', '.join(sorted(REPORT_KEYS))}", file=sys.stderr)
            return 2
        try:   # a number as TOML writes it: 10, 10.5, 1e3
            limits[key] = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            limits[key] = value
    try:
        limits = report_limits(limits, "--set")
        rep = make_report(args.out, args.dest, limits)
    except CampaignError as exc:
        print(f"steepland campaign report: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({k: v for k, v in rep.items() if k != "text"}, indent=1, default=float))
    else:
        print(rep["text"])
    return 0


def main(argv=None) -> int:  # python -m steepland.campaign.cli
    parser = argparse.ArgumentParser(prog="steepland")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
