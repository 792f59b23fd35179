"""Locations of real hands and objects shipped by installed packages.

The Allegro hand comes from the ``example-robot-data`` wheel, objects from
``pybullet_data``. Nothing is downloaded.
"""

from __future__ import annotations

import os
import site
import sys
from pathlib import Path

from ._capi import GraspdError


def _site_dirs():
    dirs = list(site.getsitepackages()) if hasattr(site, "getsitepackages") else []
    user = site.getusersitepackages() if hasattr(site, "getusersitepackages") else None
    if user:
        dirs.append(user)
    dirs += [p for p in sys.path if p.endswith("site-packages")]
    seen = []
    for d in dirs:
        if d not in seen:
            seen.append(d)
    return seen


def example_robot_data_share() -> Path | None:
    """The ``share`` folder holding ``example-robot-data`` (resolves its package:// URIs)."""
    for d in _site_dirs():
        share = Path(d) / "cmeel.prefix" / "share"
        if (share / "example-robot-data").is_dir():
            return share
    prefix_share = Path(sys.prefix) / "share"
    if (prefix_share / "example-robot-data").is_dir():
        return prefix_share
    return None


def default_package_dirs() -> list[str]:
    """Package folders searched for package:// URIs in addition to ROS_PACKAGE_PATH."""
    out = []
    share = example_robot_data_share()
    if share is not None:
        out.append(str(share))
    return out


def allegro_right_hand_urdf() -> str:
    """Path of the Allegro right hand URDF from the example-robot-data package."""
    share = example_robot_data_share()
    if share is None:
        raise GraspdError("the example-robot-data package is not installed (pip install example-robot-data)", "IO")
    p = share / "example-robot-data" / "robots" / "allegro_hand_description" / "urdf" / "allegro_right_hand.urdf"
    if not p.is_file():
        raise GraspdError(f"Allegro URDF not found at {p}", "IO")
    return str(p)


def pybullet_data_path(name: str) -> str:
    """Path of a file inside pybullet_data, e.g. 'objects/mug.obj'."""
    try:
        import pybullet_data
    except ImportError:
        raise GraspdError("pybullet is not installed (pip install pybullet)", "IO") from None
    p = Path(pybullet_data.getDataPath()) / name
    if not p.exists():
        raise GraspdError(f"{name} is not part of pybullet_data ({p})", "IO")
    return os.fspath(p)


def allegro_right_hand_spec() -> str:
    """The hand-spec file (palm frame and open pose) shipped for allegro_right_hand_urdf()."""
    return str(Path(__file__).resolve().parent / "hands" / "allegro_right_hand.xml")


def hand_spec_for(urdf_path) -> str | None:
    """The shipped hand-spec for a URDF graspd knows (by file name), else None."""
    if Path(str(urdf_path)).name == "allegro_right_hand.urdf":
        return allegro_right_hand_spec()
    return None
