"""ctypes declarations of the graspd C ABI (cpp/include/graspd/graspd.h).

Every function is declared with argtypes/restype; arrays go through numpy
``ndpointer`` so a wrong dtype or memory layout is refused instead of read as
garbage. ``call`` turns a failing status into :class:`GraspdError` carrying the
library's thread-local message.
"""

from __future__ import annotations

import ctypes
import os
import sys
from ctypes import POINTER, c_char_p, c_double, c_int, c_int64, c_uint64, c_void_p
from pathlib import Path

import numpy as np

#: The C ABI version this package was written against (GRASPD_VERSION_NUMBER).
ABI_VERSION = 800  # 0.8.0

STATUS_NAMES = {
    0: "OK",
    1: "INVALID_ARGUMENT",
    2: "IO",
    3: "PARSE",
    4: "INVALID_MODEL",
    5: "INVALID_MESH",
    6: "NON_FINITE",
    7: "OUT_OF_MEMORY",
    8: "INTERNAL",
    9: "CANCELLED",
}

#: graspd_geometry, graspd_joint_type, graspd_shape_type (graspd.h), by name.
GEOMETRY_VALUES = {"collision": 0, "visual": 1}
JOINT_TYPE_VALUES = {"fixed": 0, "revolute": 1, "continuous": 2, "prismatic": 3}
SHAPE_TYPE_VALUES = {"box": 0, "cylinder": 1, "sphere": 2, "mesh": 3}


class GraspdError(Exception):
    """An error reported by graspd (bad input, missing file, malformed URDF, ...).

    ``status`` is the library's status name (e.g. ``"IO"``), or ``"INVALID_ARGUMENT"``
    for errors found on the Python side (array shapes, types).
    """

    def __init__(self, message: str, status: str = "INVALID_ARGUMENT"):
        super().__init__(message)
        self.status = status


class GraspdWarning(UserWarning):
    """A result graspd returned but doubts (e.g. grasps that missed a synthesis constraint)."""


def _ndp(dtype, nullable: bool = False, writable: bool = False):
    flags = ["C_CONTIGUOUS"] + (["WRITEABLE"] if writable else [])
    base = np.ctypeslib.ndpointer(dtype=dtype, flags=flags)
    if not nullable:
        return base

    class _Nullable(base):  # type: ignore[misc, valid-type]
        @classmethod
        def from_param(cls, obj):
            if obj is None:
                return None
            return base.from_param(obj)

    return _Nullable


D_IN = _ndp(np.float64)
D_IN_OPT = _ndp(np.float64, nullable=True)
D_OUT = _ndp(np.float64, writable=True)
D_OUT_OPT = _ndp(np.float64, nullable=True, writable=True)
F_OUT = _ndp(np.float32, writable=True)
I32_IN = _ndp(np.int32)
I32_OUT_OPT = _ndp(np.int32, nullable=True, writable=True)


class SdfInfo(ctypes.Structure):
    _fields_ = [
        ("dims", c_int64 * 3),
        ("origin", c_double * 3),
        ("spacing", c_double),
        ("bbox_min", c_double * 3),
        ("bbox_max", c_double * 3),
        ("num_vertices", c_int64),
        ("num_faces", c_int64),
        ("unreliable_line_fraction", c_double),
        ("min_value", c_double),
        ("max_value", c_double),
    ]


class HandOptions(ctypes.Structure):
    _fields_ = [
        ("base_link", c_char_p),
        ("geometry", c_int),
        ("n_points", c_int64),
        ("seed", c_uint64),
        ("package_dirs", c_char_p),
        ("link_sdf_resolution", c_int64),
        ("extra_collision_pairs", c_char_p),
        ("remove_collision_pairs", c_char_p),
        ("self_collision_margin", c_double),
    ]


class JointInfo(ctypes.Structure):
    _fields_ = [
        ("name", c_char_p),
        ("type", c_int),
        ("child_link", c_int64),
        ("parent_link", c_int64),
        ("dof", c_int64),
        ("multiplier", c_double),
        ("offset", c_double),
        ("is_mimic", c_int),
        ("axis", c_double * 3),
        ("lower", c_double),
        ("upper", c_double),
    ]


class LinkShapeC(ctypes.Structure):
    _fields_ = [("type", c_int), ("size", c_double * 3), ("radius", c_double), ("length", c_double),
                ("scale", c_double * 3), ("pose", c_double * 16), ("face_begin", c_int64), ("face_end", c_int64),
                ("vertex_begin", c_int64), ("vertex_end", c_int64)]


class ContactParamsC(ctypes.Structure):
    _fields_ = [("k_n", c_double), ("k_f", c_double), ("mu", c_double), ("alpha", c_double), ("r", c_double)]


class MassPropertiesC(ctypes.Structure):
    _fields_ = [("volume", c_double), ("mass", c_double), ("com", c_double * 3), ("inertia", c_double * 9)]


class SimParamsC(ctypes.Structure):
    _fields_ = [("dt", c_double), ("mass", c_double), ("com", c_double * 3), ("inertia", c_double * 9),
                ("gravity", c_double * 3), ("length", c_double)]


class HandFrameC(ctypes.Structure):
    _fields_ = [("palm_link", c_int64), ("center", c_double * 3), ("normal", c_double * 3), ("finger", c_double * 3)]


class EnergySetupC(ctypes.Structure):
    _fields_ = [("contact", ContactParamsC), ("sim", SimParamsC), ("num_sims", c_int64),
                ("initial", POINTER(c_double)), ("relaxed", c_int)]


class ApproachOptionsC(ctypes.Structure):
    _fields_ = [("open_min", c_double), ("open_step", c_double), ("clearance", c_double), ("squeeze", c_double),
                ("squeeze_travel", c_double)]


class SynthOptionsC(ctypes.Structure):
    _fields_ = [("steps", c_int64), ("c2f_fraction", c_double), ("c2f_margin", c_double), ("coarse_to_fine", c_int),
                ("lr_pose", c_double), ("lr_force", c_double), ("lr_multiplier", c_double), ("c_task", c_double),
                ("c_limit", c_double), ("damping", c_double), ("w_range", c_double), ("w_inter", c_double),
                ("approach_distance", c_double), ("history_every", c_int64),
                ("project_limits", c_int), ("threads", c_int), ("candidates", c_int64),
                ("candidate_fraction", c_double), ("object_points", c_int64), ("object_margin", c_double),
                ("finalists", c_int64)]


PROGRESS_FN = ctypes.CFUNCTYPE(c_int, c_int64, c_int64, c_void_p)
F_IN = _ndp(np.float32)
F_OUT_OPT = _ndp(np.float32, nullable=True, writable=True)
U64_IN = _ndp(np.uint64)
U8_IN_OPT = _ndp(np.uint8, nullable=True)

_P = c_void_p  # opaque handles
_SIGNATURES = {
    "graspd_last_error": (c_char_p, []),
    "graspd_version": (c_int, []),
    "graspd_version_string": (c_char_p, []),
    "graspd_set_num_threads": (c_int, [c_int]),
    "graspd_get_num_threads": (c_int, []),
    # sdf
    "graspd_sdf_create_from_arrays": (c_int, [D_IN, c_int64, I32_IN, c_int64, c_int64, c_double, POINTER(_P)]),
    "graspd_sdf_create_from_file": (c_int, [c_char_p, c_double, c_int64, c_double, POINTER(_P)]),
    "graspd_sdf_load": (c_int, [c_char_p, POINTER(_P)]),
    "graspd_sdf_save": (c_int, [_P, c_char_p]),
    "graspd_sdf_destroy": (None, [_P]),
    "graspd_sdf_get_info": (c_int, [_P, POINTER(SdfInfo)]),
    "graspd_sdf_get_mesh": (c_int, [_P, D_OUT_OPT, POINTER(c_int64), I32_OUT_OPT, POINTER(c_int64)]),
    "graspd_sdf_get_values": (c_int, [_P, F_OUT, c_int64]),
    "graspd_sdf_query": (c_int, [_P, D_IN, c_int64, c_double, D_OUT, D_OUT_OPT]),
    "graspd_sdf_query_adj": (c_int, [_P, D_IN, c_int64, c_double, D_OUT, D_IN, D_IN_OPT]),
    # hand
    "graspd_hand_options_default": (None, [POINTER(HandOptions)]),
    "graspd_hand_create_from_urdf": (c_int, [c_char_p, POINTER(HandOptions), POINTER(_P)]),
    "graspd_hand_create_from_urdf_string": (c_int, [c_char_p, c_char_p, POINTER(HandOptions), POINTER(_P)]),
    "graspd_hand_destroy": (None, [_P]),
    "graspd_hand_get_sizes": (c_int, [_P, POINTER(c_int64), POINTER(c_int64), POINTER(c_int64), POINTER(c_int64)]),
    "graspd_hand_name": (c_char_p, [_P]),
    "graspd_hand_link_name": (c_char_p, [_P, c_int64]),
    "graspd_hand_link_parent": (c_int, [_P, c_int64, POINTER(c_int64)]),
    "graspd_hand_dof_name": (c_char_p, [_P, c_int64]),
    "graspd_hand_dof_limits": (c_int, [_P, D_OUT_OPT, c_int64, D_OUT_OPT, c_int64]),
    "graspd_hand_neutral": (c_int, [_P, D_OUT_OPT, c_int64]),
    "graspd_hand_joint_info": (c_int, [_P, c_int64, POINTER(JointInfo)]),
    "graspd_hand_contact_points": (c_int, [_P, D_OUT_OPT, c_int64, D_OUT_OPT, c_int64, I32_OUT_OPT, c_int64]),
    "graspd_hand_link_mesh": (c_int, [_P, c_int64, D_OUT_OPT, POINTER(c_int64), I32_OUT_OPT, POINTER(c_int64)]),
    "graspd_hand_link_shapes": (c_int, [_P, c_int64, POINTER(LinkShapeC), POINTER(c_int64)]),
    "graspd_hand_link_poses": (c_int, [_P, c_int64, D_IN, D_IN_OPT, D_OUT, c_int64]),
    "graspd_hand_link_poses_adj": (c_int, [_P, c_int64, D_IN, D_IN_OPT, D_OUT, D_OUT_OPT, D_IN]),
    "graspd_hand_points_world": (c_int, [_P, c_int64, D_IN, D_IN_OPT, D_OUT, c_int64, D_OUT_OPT, c_int64]),
    "graspd_hand_points_world_adj": (c_int, [_P, c_int64, D_IN, D_IN_OPT, D_OUT, D_OUT_OPT, D_IN, D_IN_OPT]),
    # contact
    "graspd_contact_params_default": (None, [POINTER(ContactParamsC)]),
    "graspd_contact_forces": (c_int, [_P, POINTER(ContactParamsC), D_IN, D_IN_OPT, c_int64, D_OUT, D_OUT_OPT]),
    "graspd_contact_forces_adj": (
        c_int,
        [_P, POINTER(ContactParamsC), D_IN, D_IN_OPT, c_int64, D_OUT_OPT, D_OUT_OPT, D_IN],
    ),
    "graspd_wrench": (c_int, [D_IN, D_IN, c_int64, D_IN_OPT, D_OUT]),
    "graspd_wrench_adj": (c_int, [D_IN, D_IN, c_int64, D_IN_OPT, D_OUT_OPT, D_OUT_OPT, D_IN]),
    "graspd_hand_contact": (
        c_int,
        [_P, _P, POINTER(ContactParamsC), c_int64, D_IN, D_IN_OPT, D_IN_OPT, D_OUT_OPT, c_int64, D_OUT_OPT, D_OUT_OPT,
         c_int64],
    ),
    "graspd_hand_contact_adj": (
        c_int,
        [_P, _P, POINTER(ContactParamsC), c_int64, D_IN, D_IN_OPT, D_IN_OPT, D_OUT, D_OUT_OPT, D_IN_OPT, D_IN_OPT,
         D_OUT_OPT, c_int64],
    ),
    "graspd_hand_self_collision": (c_int, [_P, c_double, c_int64, D_IN, D_IN_OPT, D_OUT]),
    "graspd_hand_self_collision_adj": (c_int, [_P, c_double, c_int64, D_IN, D_IN_OPT, D_OUT, D_OUT_OPT, D_IN]),
    "graspd_mesh_create": (c_int, [D_IN, c_int64, I32_IN, c_int64, POINTER(_P)]),
    "graspd_mesh_create_from_file": (c_int, [c_char_p, c_double, POINTER(_P)]),
    "graspd_mesh_destroy": (None, [_P]),
    "graspd_mesh_get": (c_int, [_P, D_OUT_OPT, POINTER(c_int64), I32_OUT_OPT, POINTER(c_int64)]),
    "graspd_mesh_signed_distance": (c_int, [_P, D_IN, c_int64, D_OUT, D_OUT_OPT, D_OUT_OPT, I32_OUT_OPT]),
    "graspd_mesh_closest": (c_int, [_P, D_IN, c_int64, D_OUT, D_OUT_OPT, D_OUT_OPT, I32_OUT_OPT]),
    "graspd_mesh_winding_number": (c_int, [_P, D_IN, c_int64, D_OUT]),
    "graspd_sdf_mass_properties": (c_int, [_P, c_double, POINTER(MassPropertiesC)]),
    "graspd_sim_params_default": (None, [POINTER(SimParamsC)]),
    "graspd_sim_params_of_object": (c_int, [_P, c_double, POINTER(SimParamsC), POINTER(c_int)]),
    "graspd_grasp_metric": (
        c_int, [_P, _P, POINTER(ContactParamsC), POINTER(SimParamsC), c_int64, D_IN, c_int64, D_IN, D_IN_OPT, D_OUT,
                D_OUT_OPT]),
    "graspd_grasp_metric_adj": (
        c_int, [_P, _P, POINTER(ContactParamsC), POINTER(SimParamsC), c_int64, D_IN, c_int64, D_IN, D_IN_OPT, D_OUT,
                D_OUT_OPT, D_IN]),
    "graspd_hand_collision_pairs": (c_int, [_P, POINTER(c_int64), I32_OUT_OPT, c_int64]),
    "graspd_hand_self_collision_link_pairs": (c_int, [_P, POINTER(c_int64), I32_OUT_OPT, c_int64]),
    # objects from depth
    "graspd_sdf_create_from_depth": (
        c_int, [F_IN, U8_IN_OPT, c_int64, c_int64, c_int64, D_IN, D_IN, D_IN, c_int64, c_double, D_IN_OPT, c_int,
                c_int64, c_double, POINTER(_P)]),
    "graspd_sdf_create_from_points": (
        c_int, [D_IN, D_IN, c_int64, D_IN, c_int64, c_double, D_IN_OPT, c_int64, c_double, POINTER(_P)]),
    "graspd_mesh_render_depth": (c_int, [_P, c_int64, c_int64, D_IN, D_IN, F_OUT, F_OUT_OPT]),
    "graspd_depth_fuse_field": (
        c_int, [F_IN, U8_IN_OPT, c_int64, c_int64, c_int64, D_IN, D_IN, D_IN, c_int64, c_double, D_IN_OPT, c_int,
                POINTER(c_int64 * 3), POINTER(c_double * 3), POINTER(c_double), F_OUT_OPT, c_int64]),
    # synthesis
    "graspd_hand_frame_default": (c_int, [_P, POINTER(HandFrameC), D_OUT_OPT, c_int64]),
    "graspd_hand_frame_from_spec": (c_int, [_P, c_char_p, POINTER(HandFrameC), D_OUT_OPT, c_int64]),
    "graspd_hand_inferred": (c_int, [_P, I32_OUT_OPT, c_int64, I32_OUT_OPT, c_int64, D_OUT_OPT, c_int64,
                                     POINTER(c_double), POINTER(ctypes.c_int32)]),
    "graspd_approach_options_default": (None, [POINTER(ApproachOptionsC)]),
    "graspd_grasp_approach": (c_int, [_P, _P, POINTER(ApproachOptionsC), c_int64, D_IN, D_IN, D_OUT, c_int64,
                                      D_OUT, c_int64, D_OUT_OPT, D_OUT_OPT]),
    "graspd_term_name": (c_char_p, [c_int]),
    "graspd_disturbance_name": (c_char_p, [c_int64]),
    "graspd_disturbances": (c_int, [c_char_p, c_double, D_OUT_OPT, POINTER(c_int64)]),
    "graspd_energy_num_params": (c_int, [_P, POINTER(EnergySetupC), POINTER(c_int64)]),
    "graspd_energy_scales": (c_int, [POINTER(EnergySetupC), POINTER(c_double), POINTER(c_double)]),
    "graspd_energy": (c_int, [_P, _P, POINTER(EnergySetupC), c_int64, D_IN, D_IN_OPT, c_int, D_OUT, D_OUT_OPT]),
    "graspd_synth_options_default": (None, [POINTER(SynthOptionsC)]),
    "graspd_synth_candidate_seed": (c_uint64, [c_uint64, c_int64]),
    "graspd_synth_initial": (c_int, [_P, _P, POINTER(HandFrameC), D_IN_OPT, c_double, c_int64, U64_IN, D_OUT,
                                     c_int64]),
    "graspd_synthesize": (
        c_int, [_P, _P, POINTER(HandFrameC), D_IN_OPT, POINTER(EnergySetupC), POINTER(SynthOptionsC), c_int64, U64_IN,
                D_OUT, c_int64, D_OUT, D_OUT_OPT, D_OUT_OPT, c_int64, PROGRESS_FN, c_void_p]),
}


def _library_candidates():
    env = os.environ.get("GRASPD_LIBRARY")
    if env:
        yield Path(env)
    here = Path(__file__).resolve().parent
    names = ["libgraspd.so", "libgraspd.dylib", "graspd.dll"]
    for n in names:
        yield here / n
    for n in sorted(here.glob("libgraspd.so.*")):
        yield n


def _load():
    tried = []
    for cand in _library_candidates():
        tried.append(str(cand))
        if cand.exists():
            lib = ctypes.CDLL(str(cand))
            break
    else:
        raise ImportError(
            "graspd: the compiled library was not found (looked at: "
            + ", ".join(tried)
            + "). Install the package with 'pip install .' or set GRASPD_LIBRARY."
        )
    for name, (restype, argtypes) in _SIGNATURES.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes
    version = lib.graspd_version()
    if version != ABI_VERSION:
        raise ImportError(
            f"graspd: library {lib.graspd_version_string().decode()} ({cand}) has ABI version {version}, "
            f"this Python package expects {ABI_VERSION}"
        )
    return lib, cand


lib, library_path = _load()


def call(fn, *args):
    """Call a C function returning graspd_status; raise GraspdError on failure."""
    status = fn(*args)
    if status != 0:
        msg = lib.graspd_last_error().decode("utf-8", "replace")
        raise GraspdError(msg, STATUS_NAMES.get(status, str(status)))


def capacity(a):
    """The capacity argument of an output buffer (graspd.h): its element count, 0 for None."""
    return 0 if a is None else int(a.size)


def encode(s):
    if s is None:
        return None
    return os.fsencode(s) if isinstance(s, (str, os.PathLike)) else bytes(s)


if sys.byteorder != "little":  # grid files and arrays are little-endian
    raise ImportError("graspd supports little-endian machines only")
