"""The graspd_cli commands the Python package implements: `eval` (PyBullet, SciPy), `fuse`
(image files), `export` (MuJoCo) and `plot` (matplotlib). The binary's command table (cpp/cli/graspd_cli.cpp) lists them and runs

    PYTHON -m graspd._commands NAME ARGS...

with the interpreter that owns the package (docs/cli.md); this is not a front door of its own."""

from __future__ import annotations

import importlib
import sys

#: command -> "module:function" (imported only when run)
COMMANDS = {
    "eval": "graspd._eval_cli:eval_main",
    "fuse": "graspd._fuse_cli:fuse_main",
    "export": "graspd._export_cli:export_main",
    "view": "graspd._view_cli:view_main",
    "plot": "graspd._plot_cli:plot_main",
    "dataset": "graspd._dataset_cli:dataset_main",
}


def run(argv) -> int:
    if not argv or argv[0] not in COMMANDS:
        name = argv[0] if argv else ""
        print(f"graspd._commands: {name!r} is not a command of the Python package (it has: "
              f"{', '.join(COMMANDS)}); run graspd_cli --help", file=sys.stderr)
        return 2
    module, func = COMMANDS[argv[0]].split(":")
    return getattr(importlib.import_module(module), func)(argv[1:])


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
