"""Entry point `graspd_cli` of the Python package: runs the bundled C++ binary."""

import os
import sys
from pathlib import Path


def main():
    exe = Path(__file__).resolve().parent / "graspd_cli"
    if not exe.exists():
        sys.stderr.write(f"graspd_cli: the bundled binary is missing ({exe}); reinstall graspd\n")
        return 1
    os.execv(str(exe), [str(exe)] + sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
