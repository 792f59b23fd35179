"""`graspd_cli dataset run / status / summary / export` (run by the binary through graspd._commands;
docs/dataset.md, docs/cli.md#dataset)."""

from __future__ import annotations

import argparse
import sys
import warnings


def _run(argv) -> int:
    ap = argparse.ArgumentParser(prog="graspd_cli dataset run",
                                 description="Run (or resume) the grasp dataset of a spec into DIR (docs/dataset.md).")
    ap.add_argument("spec", metavar="SPEC.toml", help="the dataset spec")
    ap.add_argument("-o", "--out", required=True, metavar="DIR", help="the dataset folder (resumed when it exists)")
    ap.add_argument("-j", "--jobs", type=int, default=None, metavar="N",
                    help="worker processes of the local pool (default: the CPU count)")
    ap.add_argument("--retry-failed", action="store_true", help="run the units that failed before again")
    ap.add_argument("--quiet", action="store_true", help="no live bar: only warnings, failures and the final line")
    ap.add_argument("--scheduler", metavar="tcp://HOST:8786", default=None,
                    help="run the units on this Dask scheduler's workers (the dataset extra)")
    ap.add_argument("--cluster", metavar="local:N", default=None,
                    help="start a Dask LocalCluster of N worker processes and run the units there")
    args = ap.parse_args(argv)
    if args.jobs is not None and args.jobs < 1:
        ap.error(f"-j must be at least 1, got {args.jobs}")

    import graspd
    from graspd.dataset import run

    _warnings_to_stderr()
    try:
        s = run(args.spec, args.out, workers=args.jobs, retry_failed=args.retry_failed, quiet=args.quiet,
                scheduler=args.scheduler, cluster=args.cluster)
    except graspd.GraspdError as e:
        print(f"graspd_cli dataset run: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("graspd_cli dataset run: interrupted; run the same command again to resume", file=sys.stderr)
        return 130
    return 0 if s["failed"] == 0 else 3


def _status(argv) -> int:
    ap = argparse.ArgumentParser(prog="graspd_cli dataset status",
                                 description="Where a dataset folder stands: units done, failed and pending, "
                                             "grasps accepted, the failures with their errors.")
    ap.add_argument("dir", metavar="DIR")
    args = ap.parse_args(argv)

    import graspd
    from graspd.dataset import format_status, status

    try:
        print(format_status(status(args.dir), args.dir))
    except graspd.GraspdError as e:
        print(f"graspd_cli dataset status: {e}", file=sys.stderr)
        return 1
    return 0


def _warnings_to_stderr():
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"graspd_cli dataset: warning: {message}", file=sys.stderr, flush=True)

    warnings.showwarning = show


#: subcommand -> function(argv) -> exit status
SUBCOMMANDS = {
    "run": _run,
    "status": _status,
}
from ._dataset_report_cli import export_main, summary_main  # noqa: E402 - summary and export (own file)

SUBCOMMANDS.update(summary=summary_main, export=export_main)


def dataset_main(argv) -> int:
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in SUBCOMMANDS:
        out = sys.stdout if argv and argv[0] in ("-h", "--help") else sys.stderr
        if argv and argv[0] not in ("-h", "--help"):
            print(f"graspd_cli dataset: unknown subcommand {argv[0]!r}", file=out)
        print("usage: graspd_cli dataset {" + ",".join(SUBCOMMANDS) + "} ...  (docs/dataset.md)", file=out)
        return 0 if out is sys.stdout else 2
    return SUBCOMMANDS[argv[0]](argv[1:])
