"""The Python package's front door, `graspd_cli` (the console script) and `python -m graspd`:
it starts the bundled C++ binary, which holds the one table of commands (docs/cli.md). The
binary hands the commands the Python package implements (graspd._commands) back to this
interpreter, which it learns from GRASPD_PYTHON."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ._eval_cli import eval_main  # noqa: F401  (examples/ run `graspd_cli eval` in-process with it)


def binary_path() -> Path:
    """The graspd_cli binary bundled with the package."""
    return Path(__file__).resolve().parent / "graspd_cli"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    exe = binary_path()
    if not exe.exists():
        sys.stderr.write(f"graspd_cli: the bundled binary is missing ({exe}); reinstall graspd\n")
        return 1
    env = dict(os.environ, GRASPD_PYTHON=sys.executable)
    os.execve(str(exe), [str(exe)] + argv, env)


if __name__ == "__main__":
    sys.exit(main())
