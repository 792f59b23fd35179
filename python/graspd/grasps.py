"""Grasps and the grasp file format (docs/grasp_format.md)."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._capi import GraspdError

FORMAT = "graspd-grasps"
VERSION = 2
#: Versions load_grasps reads (version 1 files have no pre-grasp / squeeze poses).
READS_VERSIONS = (1, 2)


@dataclass
class Grasp:
    """A hand configuration in the object frame (the mesh's coordinates times scale).

    base_position (3) [m] and base_quaternion_xyzw (4): pose of the hand's root link;
    joint_positions: {joint name: value [rad or m]} (missing joints take the middle of
    their range, or 0 for a joint with an unbounded side: Hand.neutral).
    pregrasp_joint_positions, squeeze_joint_positions: the same for the poses a position-
    controlled hand closes through, pre-grasp -> grasp -> squeeze (docs/grasp_format.md; None
    when the file has none: graspd.approach.approach_poses computes them).
    """

    base_position: list
    base_quaternion_xyzw: list
    joint_positions: dict = field(default_factory=dict)
    id: str | None = None
    object: dict | None = None  # optional per-grasp object {"mesh", "scale"}
    extra: dict = field(default_factory=dict)  # any other fields, kept on round trips
    pregrasp_joint_positions: dict | None = None
    squeeze_joint_positions: dict | None = None

    @classmethod
    def from_dict(cls, d, where="grasp"):
        if not isinstance(d, dict):
            raise GraspdError(f"{where}: expected an object, got {type(d).__name__}")
        for key in ("base_position", "base_quaternion_xyzw"):
            if key not in d:
                raise GraspdError(f"{where}: missing field '{key}'")
        pos = _floats(d["base_position"], 3, f"{where}.base_position")
        quat = _floats(d["base_quaternion_xyzw"], 4, f"{where}.base_quaternion_xyzw")
        if not any(quat):
            raise GraspdError(f"{where}.base_quaternion_xyzw is zero")
        jp = _joint_dict(d.get("joint_positions", {}), f"{where}.joint_positions")
        pre, sq = (_joint_dict(d[k], f"{where}.{k}") if d.get(k) is not None else None
                   for k in ("pregrasp_joint_positions", "squeeze_joint_positions"))
        known = {"base_position", "base_quaternion_xyzw", "joint_positions", "id", "object",
                 "pregrasp_joint_positions", "squeeze_joint_positions"}
        return cls(pos, quat, jp, d.get("id"), d.get("object"), {k: v for k, v in d.items() if k not in known},
                   pre, sq)

    def to_dict(self):
        d = dict(base_position=list(map(float, self.base_position)),
                 base_quaternion_xyzw=list(map(float, self.base_quaternion_xyzw)),
                 joint_positions={k: float(v) for k, v in self.joint_positions.items()})
        if self.id is not None:
            d["id"] = self.id
        for k in ("pregrasp_joint_positions", "squeeze_joint_positions"):
            if getattr(self, k) is not None:
                d[k] = {n: float(v) for n, v in getattr(self, k).items()}
        if self.object is not None:
            d["object"] = self.object
        d.update(self.extra)
        return d

    def base_pose(self):
        return np.array(list(self.base_position) + list(self.base_quaternion_xyzw), dtype=np.float64)

    @classmethod
    def from_config(cls, hand, base_pose, q, **kw):
        """A Grasp from a base pose (7) and q (values of hand.joint_names)."""
        b = np.asarray(base_pose, dtype=np.float64)
        return cls(b[:3].tolist(), b[3:].tolist(), {n: float(v) for n, v in zip(hand.joint_names, q)}, **kw)


def _joint_dict(joints, where):
    """{joint name: finite float} from a file's joint dictionary, or a GraspdError naming the field."""
    if not isinstance(joints, dict):
        raise GraspdError(f"{where}: expected {{joint name: value}}")
    jp = {}
    for k, v in joints.items():
        try:
            fv = float(v)
        except (TypeError, ValueError):
            raise GraspdError(f"{where}['{k}'] is not a number: {v!r}") from None
        if not math.isfinite(fv):
            raise GraspdError(f"{where}['{k}'] is not finite", "NON_FINITE")
        jp[str(k)] = fv
    return jp


def _floats(x, n, where):
    try:
        a = [float(v) for v in x]
    except (TypeError, ValueError):
        raise GraspdError(f"{where}: expected {n} numbers, got {x!r}") from None
    if len(a) != n:
        raise GraspdError(f"{where}: expected {n} numbers, got {len(a)}")
    if not all(math.isfinite(v) for v in a):
        raise GraspdError(f"{where} holds a value that is not finite: {a}", "NON_FINITE")
    return a


def non_finite_field(x, where=""):
    """The first non-finite number in a JSON-like value (dicts, lists, numbers), named by its
    path as the C++ writer names it ("grasps[3].losses.grasp is not finite (nan)"), or None."""
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return None
    if isinstance(x, (float, np.floating)):
        return None if math.isfinite(x) else f"{where} is not finite ({float(x)})"
    if isinstance(x, dict):
        for k, v in x.items():
            bad = non_finite_field(v, f"{where}.{k}" if where else str(k))
            if bad:
                return bad
    elif isinstance(x, (list, tuple, np.ndarray)):
        for i, v in enumerate(x):
            bad = non_finite_field(v, f"{where}[{i}]")
            if bad:
                return bad
    return None


@dataclass
class GraspFile:
    """A grasp file: the hand, the object and the grasps (paths resolved to absolute)."""

    hand: dict
    object: dict
    grasps: list
    path: str | None = None
    extra: dict = field(default_factory=dict)


def _resolve(p, base):
    if p is None:
        return None
    p = os.path.expanduser(str(p))
    return p if os.path.isabs(p) or base is None else os.path.normpath(os.path.join(base, p))


def load_grasps(path) -> GraspFile:
    """Read a grasp file; relative paths are relative to the file's folder."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise GraspdError(f"cannot read grasp file '{path}': {e.strerror}", "IO") from None
    try:
        d = json.loads(text)
    except json.JSONDecodeError as e:
        raise GraspdError(f"{path}:{e.lineno}: not valid JSON: {e.msg}", "PARSE") from None
    if not isinstance(d, dict):
        raise GraspdError(f"{path}: the top level must be an object", "PARSE")
    bad = non_finite_field(d)  # Python's json reads NaN, Infinity and 1e999
    if bad:
        raise GraspdError(f"{path}: {bad}", "NON_FINITE")
    version = d.get("version", 1)
    if version not in READS_VERSIONS:
        raise GraspdError(f"{path}: grasp file version {version!r}; this graspd reads versions "
                          f"{', '.join(map(str, READS_VERSIONS))}", "PARSE")
    base = str(path.resolve().parent)
    for key in ("hand", "object", "grasps"):
        if key not in d:
            raise GraspdError(f"{path}: missing top-level field '{key}'", "PARSE")
    hand = _hand_entry(d["hand"], str(path))
    hand["urdf"] = _resolve(hand["urdf"], base)
    hand.setdefault("base_link", None)
    hand.setdefault("geometry", "collision")
    if "package_dirs" in hand:
        hand["package_dirs"] = [_resolve(p, base) for p in hand["package_dirs"]]
    obj = _object_spec(d["object"], base, str(path))
    if not isinstance(d["grasps"], list):
        raise GraspdError(f"{path}: 'grasps' must be a list", "PARSE")
    grasps = []
    for i, g in enumerate(d["grasps"]):
        gr = Grasp.from_dict(g, f"{path}: grasps[{i}]")
        if gr.object is not None:
            gr.object = _object_spec(gr.object, base, f"{path}: grasps[{i}]")
        if gr.id is None:
            gr.id = str(i)
        grasps.append(gr)
    extra = {k: v for k, v in d.items() if k not in ("hand", "object", "grasps")}
    return GraspFile(hand, obj, grasps, str(path), extra)


def _hand_entry(h, where):
    """The file's "hand" entry, its types checked (the paths resolved by the caller)."""
    if not isinstance(h, dict) or "urdf" not in h:
        raise GraspdError(f"{where}: hand must be an object with 'urdf'", "PARSE")
    if not isinstance(h["urdf"], str) or not h["urdf"]:
        raise GraspdError(f"{where}: hand.urdf must be a path (a non-empty string)", "PARSE")
    for key in ("base_link", "geometry"):
        if h.get(key) is not None and not isinstance(h[key], str):
            raise GraspdError(f"{where}: hand.{key} must be a string", "PARSE")
    if "package_dirs" in h and not (isinstance(h["package_dirs"], list)
                                    and all(isinstance(p, str) for p in h["package_dirs"])):
        raise GraspdError(f"{where}: hand.package_dirs must be a list of paths (strings)", "PARSE")
    return dict(h)


def _object_spec(o, base, where):
    if not isinstance(o, dict) or "mesh" not in o:
        raise GraspdError(f"{where}: object needs 'mesh'", "PARSE")
    if not isinstance(o["mesh"], str) or not o["mesh"]:
        raise GraspdError(f"{where}: object.mesh must be a path (a non-empty string)", "PARSE")
    scale = o.get("scale", 1.0)
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not math.isfinite(scale) or scale <= 0:
        raise GraspdError(f"{where}: object scale must be a positive number, got {scale!r}", "PARSE")
    scale = float(scale)
    out = dict(o)
    out["mesh"] = _resolve(o["mesh"], base)
    out["scale"] = scale
    out.setdefault("name", Path(out["mesh"]).stem)
    return out


def save_grasps(path, hand, object: dict, grasps, **extra):
    """Write a grasp file. hand: a graspd.Hand loaded with Hand.from_urdf (its file_entry():
    urdf, base_link, geometry, package_dirs, self-collision pair edits and margin) or such a
    dict, at least {urdf}; object: {mesh, scale}; extra:
    more top-level fields. Refuses (GraspdError "NON_FINITE", nothing written) a NaN or inf
    anywhere, naming the field."""
    if hasattr(hand, "file_entry"):  # a graspd.Hand (not imported here: hand.py loads the library)
        hand = hand.file_entry()
    d = dict(format=FORMAT, version=VERSION, hand=dict(hand), object=dict(object),
             grasps=[g.to_dict() if isinstance(g, Grasp) else Grasp.from_dict(g).to_dict() for g in grasps])
    d.update(extra)
    bad = non_finite_field(d)
    if bad:
        raise GraspdError(f"refusing to write '{path}': {bad}", "NON_FINITE")
    # repr of a float is its shortest round-trip form: load_grasps reads the same values back.
    Path(path).write_text(json.dumps(d, indent=2, allow_nan=False) + "\n")
