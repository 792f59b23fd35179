"""Grid files with a checksum (docs/sdf.md#file-format) and graspd.grid_cache.cached_object."""

import multiprocessing as mp
import struct
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspd
from graspd.grid_cache import cached_object, entry_path
from grid_file import crc32c, sections, without_mesh

DATA = Path(__file__).parent / "data"


@pytest.fixture()
def box_file(tmp_path):
    path = tmp_path / "box.obj"
    trimesh.creation.box(extents=[0.04, 0.03, 0.02]).export(path)
    return path


def _refused(path):
    try:
        graspd.Object.load(path)
    except graspd.GraspdError as e:
        msg = str(e)
        return e.status == "PARSE" and str(path) in msg and ("corrupt" in msg or "version 1" in msg)
    return False


def test_saved_file_holds_mesh_and_checksum(tmp_path, box_file):
    obj = graspd.Object.from_mesh(box_file, resolution=16)
    obj.save(tmp_path / "g.sdf")
    b, version, n, nv, nf, stored = sections(tmp_path / "g.sdf")
    assert version == graspd.object.GRID_FILE_VERSION == 2
    assert n == np.prod(obj.dims) and stored == crc32c(b[:-4])  # an independent CRC-32C agrees
    v, f = obj.mesh_arrays()
    assert (nv, nf) == (len(v), len(f)) and len(b) == 144 + 4 * n + 16 + 24 * nv + 12 * nf + 4
    loaded = graspd.Object.load(tmp_path / "g.sdf")
    lv, lf = loaded.mesh_arrays()
    assert np.array_equal(lv, v) and np.array_equal(lf, f)
    assert np.array_equal(loaded.values, obj.values)
    assert graspd.Object.load(without_mesh(tmp_path / "g.sdf", tmp_path / "bare.sdf")).mesh is None


def test_damaged_files_are_refused(tmp_path, box_file):
    """Each of 300 random single-byte changes and 100 truncations: GraspdError (PARSE) naming the file."""
    graspd.Object.from_mesh(box_file, resolution=16).save(tmp_path / "g.sdf")
    good = (tmp_path / "g.sdf").read_bytes()
    rng = np.random.default_rng(15)
    bad = tmp_path / "bad.sdf"
    flips = cuts = 0
    for _ in range(300):
        b = bytearray(good)
        pos = int(rng.integers(len(b)))
        b[pos] ^= int(rng.integers(1, 256))
        bad.write_bytes(bytes(b))
        flips += _refused(bad)
    for n in rng.integers(0, len(good), 100):
        bad.write_bytes(good[:int(n)])
        cuts += _refused(bad)
    assert (flips, cuts) == (300, 100)
    bad.write_bytes(good + b"\0")
    assert _refused(bad)
    bad.write_bytes(good)
    assert graspd.Object.load(bad).dims  # the intact bytes load


def test_version_1_files_are_refused_with_how_to_rebuild(tmp_path, box_file):
    graspd.Object.from_mesh(box_file, resolution=16).save(tmp_path / "g.sdf")
    b, _, n, _, _, _ = sections(tmp_path / "g.sdf")
    v1 = tmp_path / "v1.sdf"
    v1.write_bytes(b[:8] + struct.pack("<I", 1) + b[12:144 + 4 * n])  # version 1: header and values only
    with pytest.raises(graspd.GraspdError, match="version 1.*rebuild it from its mesh") as e:
        graspd.Object.load(v1)
    assert e.value.status == "PARSE" and str(v1) in str(e.value)


@pytest.fixture()
def count_builds(monkeypatch):
    calls = []
    orig = graspd.Object.from_mesh

    def from_mesh(*a, **k):
        calls.append(a)
        return orig(*a, **k)

    monkeypatch.setattr(graspd.Object, "from_mesh", staticmethod(from_mesh))
    return calls


def test_hit_and_misses(tmp_path, box_file, count_builds):
    cache = tmp_path / "cache"
    a = cached_object(box_file, resolution=16, cache_dir=cache)
    b = cached_object(box_file, resolution=16, cache_dir=cache)
    assert len(count_builds) == 1  # the second came from the file
    fresh = graspd.Object.from_mesh(box_file, resolution=16)  # (the count's second call)
    for o in (a, b):
        assert o.source == fresh.source == str(box_file) and o.scale == fresh.scale == 1.0
        assert o.dims == fresh.dims and np.array_equal(o.values, fresh.values)
        assert all(np.array_equal(x, y) for x, y in zip(o.mesh_arrays(), fresh.mesh_arrays()))
        assert o.spacing == fresh.spacing and np.array_equal(o.origin, fresh.origin)
    assert sorted(p.name for p in cache.glob("*.sdf")) == [entry_path(box_file, resolution=16, cache_dir=cache).name]
    # Misses: another scale, resolution, padding, and the same name with other bytes.
    c = cached_object(box_file, scale=2.0, resolution=16, cache_dir=cache)
    assert c.scale == 2.0 and np.allclose(c.bbox_max, 2 * fresh.bbox_max)
    cached_object(box_file, resolution=20, cache_dir=cache)
    cached_object(box_file, resolution=16, padding=0.02, cache_dir=cache)
    assert len(count_builds) == 1 + 1 + 3 and len(list(cache.glob("*.sdf"))) == 4
    trimesh.creation.box(extents=[0.05, 0.03, 0.02]).export(box_file)
    d = cached_object(box_file, resolution=16, cache_dir=cache)
    assert len(count_builds) == 6 and len(list(cache.glob("*.sdf"))) == 5
    assert np.allclose(d.bbox_max, [0.025, 0.015, 0.01])
    assert not list(cache.glob("*.tmp"))


def test_default_folder_is_graspd_cache(tmp_path, box_file, monkeypatch):
    monkeypatch.setenv("GRASPD_CACHE", str(tmp_path / "root"))
    cached_object(box_file, resolution=16)
    assert len(list((tmp_path / "root" / "grids").glob("*.sdf"))) == 1


@pytest.mark.parametrize("damage", ["flip", "truncate"])
def test_damaged_entry_is_rebuilt_with_a_warning(tmp_path, box_file, damage, count_builds):
    cache = tmp_path / "cache"
    cached_object(box_file, resolution=16, cache_dir=cache)
    entry = entry_path(box_file, resolution=16, cache_dir=cache)
    b = bytearray(entry.read_bytes())
    if damage == "flip":
        b[len(b) // 3] ^= 0x10  # a grid value
    else:
        del b[-100:]
    entry.write_bytes(bytes(b))
    with pytest.warns(graspd.GraspdWarning, match=f"cached grid '{entry}'.*rebuilt.*corrupt"):
        o = cached_object(box_file, resolution=16, cache_dir=cache)
    assert len(count_builds) == 2
    assert np.array_equal(o.values, graspd.Object.from_mesh(box_file, resolution=16).values)
    assert graspd.Object.load(entry).dims == o.dims  # the entry is good again


def _build(args):
    barrier, mesh, cache = args
    barrier.wait()
    o = cached_object(mesh, resolution=24, cache_dir=cache)
    return o.values.tobytes()


def test_concurrent_builders_make_one_valid_entry(tmp_path, box_file):
    cache = tmp_path / "cache"
    ctx = mp.get_context("spawn")
    n = 4
    with ctx.Manager() as m:
        barrier = m.Barrier(n)
        with ctx.Pool(n) as pool:
            got = pool.map(_build, [(barrier, str(box_file), str(cache))] * n)
    fresh = graspd.Object.from_mesh(box_file, resolution=24).values.tobytes()
    assert all(g == fresh for g in got)
    assert [p.name for p in cache.glob("*.sdf")] == [entry_path(box_file, resolution=24, cache_dir=cache).name]
    assert not list(cache.glob("*.tmp")) and not list(cache.glob(".*.tmp"))
    assert graspd.Object.load(next(cache.glob("*.sdf"))).values.tobytes() == fresh


@pytest.mark.filterwarnings("ignore:task constraint missed:graspd.GraspdWarning")  # 15 steps
def test_synthesis_from_cached_equals_fresh(tmp_path):
    """The same grasps, bit for bit, and the same grasp records, from a fresh and a cached object."""
    mesh = tmp_path / "ball.obj"
    trimesh.creation.icosphere(2, 0.03).export(mesh)
    hand = graspd.Hand.from_urdf(str(DATA / "three_finger_hand.urdf"), n_points=200)
    fresh = graspd.Object.from_mesh(mesh, resolution=24)
    cached_object(mesh, resolution=24, cache_dir=tmp_path / "c")  # builds
    cached = cached_object(mesh, resolution=24, cache_dir=tmp_path / "c")  # loads
    kw = dict(num=2, steps=15, seed=4, threads=1, progress=False)
    a, b = graspd.synthesize(hand, fresh, **kw), graspd.synthesize(hand, cached, **kw)
    for x, y in zip(a, b):
        dx, dy = x.to_dict(), y.to_dict()
        for d in (dx, dy):
            d["synthesis"].pop("wall_s_batch")
        assert dx == dy and dx["object"] == {"mesh": str(mesh.resolve()), "scale": 1.0}
