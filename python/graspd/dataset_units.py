"""The work units of a dataset (docs/dataset.md#work-units): the objects a spec names (a folder,
a glob, a list file or paths; meshes or URDF objects), one unit per (object, scale), the seed of
every grasp from the dataset seed and the unit's identity, and the hand's resolved paths."""

from __future__ import annotations

import glob as _glob
import hashlib
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

from ._capi import GraspdError

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".dae", ".glb", ".gltf")
PYBULLET = "pybullet_data:"
ASSET = "asset:"
_ASSETS = ("allegro_right_hand",)


def pybullet_data_root() -> str:
    try:
        import pybullet_data
    except ModuleNotFoundError:
        raise GraspdError("a 'pybullet_data:' path needs the pybullet package (pip install pybullet)") from None
    return os.path.realpath(pybullet_data.getDataPath())


def resolve(p: str, base_dir: str) -> str:
    """An absolute path for a spec path (relative to base_dir, or with the pybullet_data: prefix)."""
    if p.startswith(PYBULLET):
        return os.path.join(pybullet_data_root(), p[len(PYBULLET):])
    p = os.path.expanduser(p)
    return os.path.normpath(p if os.path.isabs(p) else os.path.join(base_dir, p))


def object_id(abs_path: str, base_dir: str, prefixed: bool) -> str:
    """The object's identity: its path as the spec reaches it (never machine-dependent when the
    spec uses relative paths or the pybullet_data: prefix)."""
    if prefixed:
        return PYBULLET + Path(os.path.relpath(abs_path, pybullet_data_root())).as_posix()
    rel = os.path.relpath(abs_path, base_dir)
    return Path(abs_path).as_posix() if rel.startswith("..") else Path(rel).as_posix()


def _is_object_file(p: str) -> bool:
    return p.lower().endswith(MESH_SUFFIXES + (".urdf",))


def find_objects(objects: dict, base_dir: str) -> list:
    """[(object id, absolute path)] of the spec's objects, sorted by id, no duplicates."""
    if "paths" in objects:
        entries = [(p, resolve(p, base_dir), p.startswith(PYBULLET)) for p in objects["paths"]]
        for p, a, _ in entries:
            if not os.path.isfile(a):
                raise GraspdError(f"objects.paths: no such file {p!r} ({a})")
    elif "folder" in objects:
        folder = resolve(objects["folder"], base_dir)
        if not os.path.isdir(folder):
            raise GraspdError(f"objects.folder: no such folder {objects['folder']!r} ({folder})")
        entries = [(n, os.path.join(folder, n), objects["folder"].startswith(PYBULLET))
                   for n in sorted(os.listdir(folder)) if _is_object_file(n)
                   and os.path.isfile(os.path.join(folder, n))]
        if not entries:
            raise GraspdError(f"objects.folder: {folder} holds no mesh or URDF file ({', '.join(MESH_SUFFIXES)}, .urdf)")
    elif "glob" in objects:
        pat = resolve(objects["glob"], base_dir)
        entries = [(m, m, objects["glob"].startswith(PYBULLET)) for m in _glob.glob(pat, recursive=True)
                   if os.path.isfile(m)]
        if not entries:
            raise GraspdError(f"objects.glob: {objects['glob']!r} matches no file ({pat})")
    else:
        entries = _list_file(resolve(objects["list"], base_dir), objects["list"])
    out = {}
    for _, a, prefixed in entries:
        oid = object_id(os.path.normpath(a), base_dir, prefixed)
        out.setdefault(oid, os.path.normpath(a))
    return sorted(out.items())


def _list_file(path, as_written):
    try:
        lines = Path(path).read_text().splitlines()
    except OSError as e:
        raise GraspdError(f"objects.list: cannot read {as_written!r}: {e.strerror}") from None
    entries = []
    base = os.path.dirname(path)
    for n, line in enumerate(lines, 1):
        s = line.split("#", 1)[0].strip()
        if not s:
            continue
        a = resolve(s, base)
        if not os.path.isfile(a):
            raise GraspdError(f"{path}:{n}: no such file {s!r} ({a})")
        entries.append((s, a, s.startswith(PYBULLET)))
    if not entries:
        raise GraspdError(f"objects.list: {path} names no object")
    return entries


def urdf_mesh(path: str):
    """(mesh path, uniform scale) of a URDF object: its first link's collision mesh (else its
    visual mesh). GraspdError naming the file for anything else."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise GraspdError(f"{path}: cannot read the URDF object: {e}") from None
    for kind in ("collision", "visual"):
        for link in root.iter("link"):
            for el in link.findall(kind):
                mesh = el.find("geometry/mesh")
                if mesh is None:
                    continue
                fn = mesh.get("filename")
                if not fn:
                    raise GraspdError(f"{path}: link {link.get('name')!r}: {kind} mesh without a filename")
                if fn.startswith("package://"):
                    raise GraspdError(f"{path}: {fn}: package:// meshes are not supported for dataset objects")
                origin = el.find("origin")
                if origin is not None:
                    vals = (origin.get("xyz", "0 0 0") + " " + origin.get("rpy", "0 0 0")).split()
                    if any(_float(v, path, "origin") != 0.0 for v in vals):
                        raise GraspdError(f"{path}: link {link.get('name')!r}: the {kind} origin is not the "
                                          f"identity; a dataset object's frame is its mesh's")
                sc = [_float(v, path, "mesh scale") for v in mesh.get("scale", "1 1 1").split()]
                if len(sc) != 3 or not (sc[0] == sc[1] == sc[2]) or sc[0] <= 0:
                    raise GraspdError(f"{path}: link {link.get('name')!r}: mesh scale {mesh.get('scale')!r} is not "
                                      f"one positive number thrice (a uniform scale)")
                fn = fn[len("file://"):] if fn.startswith("file://") else fn
                mp = os.path.normpath(os.path.join(os.path.dirname(path), fn))
                return mp, sc[0]
    raise GraspdError(f"{path}: the URDF object has no mesh geometry (collision or visual)")


def _float(v, path, what):
    try:
        return float(v)
    except ValueError:
        raise GraspdError(f"{path}: {what}: {v!r} is not a number") from None


def sha256_file(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def grasp_seed(dataset_seed: int, unit_key: str, k: int) -> int:
    """The seed of grasp k of a unit: 53 bits of sha256 of the dataset seed, the unit key and k."""
    d = hashlib.sha256(f"graspd-dataset\0{int(dataset_seed)}\0{unit_key}\0{int(k)}".encode()).digest()
    return int.from_bytes(d[:8], "big") >> 11


def unit_key(oid: str, scale: float) -> str:
    return f"{oid}@{float(scale)!r}"


def _shard_name(oid: str, scale: float, key: str) -> str:
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", Path(oid.split(":", 1)[-1]).stem)[:40] or "object"
    return f"shards/{stem}-s{float(scale)!r}-{hashlib.sha256(key.encode()).hexdigest()[:10]}.json"


def plan_units(spec) -> list:
    """The unit list of a spec (a list of dicts, docs/dataset.md#manifestjson), in plan order:
    objects by id, then scales in spec order."""
    d = spec.data
    units = []
    for oid, path in find_objects(d["objects"], spec.dir):
        mesh, mscale, err = path, 1.0, None
        if path.lower().endswith(".urdf"):
            try:
                mesh, mscale = urdf_mesh(path)
            except GraspdError as e:
                mesh, err = None, str(e)
        h = None
        if mesh is not None:
            try:
                h = sha256_file(mesh)
            except OSError as e:
                err = f"cannot read the mesh '{mesh}': {e.strerror}"
        for s in d["objects"]["scales"]:
            key = unit_key(oid, s)
            units.append(dict(key=key, object=oid, source=path, mesh=mesh, mesh_sha256=h, scale=float(s),
                              mesh_scale=float(mscale) * float(s),
                              seeds=[grasp_seed(d["seed"], key, k) for k in range(d["grasps"])],
                              shard=_shard_name(oid, s, key), error=err))
    return units


def resolve_hand(spec) -> dict:
    """The hand of the spec with absolute paths (manifest 'hand'), checked to exist."""
    from . import assets

    h = spec.data["hand"]
    u = h["urdf"]
    if u.startswith(ASSET):
        name = u[len(ASSET):]
        if name not in _ASSETS:
            raise GraspdError(f"hand.urdf: unknown asset {name!r}; known: {', '.join(_ASSETS)}")
        urdf = assets.allegro_right_hand_urdf()
    else:
        urdf = resolve(u, spec.dir)
    if not os.path.isfile(urdf):
        raise GraspdError(f"hand.urdf: no such file {u!r} ({urdf})")
    hs = resolve(h["hand_spec"], spec.dir) if h["hand_spec"] else assets.hand_spec_for(urdf)
    if hs is not None and not os.path.isfile(hs):
        raise GraspdError(f"hand.hand_spec: no such file {h['hand_spec']!r} ({hs})")
    return dict(urdf=urdf, urdf_sha256=sha256_file(urdf), base_link=h["base_link"], geometry=h["geometry"],
                n_points=h["n_points"], hand_spec=hs,
                package_dirs=[resolve(p, spec.dir) for p in h["package_dirs"]])
