"""graspd: differentiable contact-rich grasp synthesis for multi-fingered hands.

An implementation of Grasp'D (Turpin et al., ECCV 2022) on a C++17 core with
hand-written adjoints, loaded through a C ABI with ctypes.

    import graspd
    hand = graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf())
    obj = graspd.Object.from_mesh(graspd.assets.pybullet_data_path("objects/mug.obj"))
"""

from . import assets, depth
from . import grid_cache, stats
from .approach import Approach, ApproachOptions, approach_poses
from ._capi import GraspdError, GraspdWarning, lib as _lib, library_path
from .contact import PAPER_INITIAL_VELOCITIES, ContactParams, SimParams, contact_forces, contact_forces_adj, wrench, wrench_adj
from .evaluate import evaluate, evaluate_file, summarize, table_csv, table_markdown, top_k
from .export import export_dexgraspbench
from .grasps import Grasp, GraspFile, load_grasps, save_grasps
from .hand import Hand
from .mesh import ExactMesh
from .object import Object
from .render import render_grasp, render_meshes
from .plot import plot_history, plot_metrics
from .animate import animate_history
from .synth import DISTURBANCES, TERMS, GraspEnergy, HandFrame, InferredHand, SynthOptions, object_sim_params, synthesize

__version__ = _lib.graspd_version_string().decode()

__all__ = [
    "GraspdError",
    "GraspdWarning",
    "Hand",
    "Object",
    "ContactParams",
    "SimParams",
    "PAPER_INITIAL_VELOCITIES",
    "contact_forces",
    "contact_forces_adj",
    "wrench",
    "wrench_adj",
    "evaluate",
    "evaluate_file",
    "export_dexgraspbench",
    "summarize",
    "table_markdown",
    "table_csv",
    "top_k",
    "Grasp",
    "GraspFile",
    "load_grasps",
    "save_grasps",
    "ExactMesh",
    "render_grasp",
    "render_meshes",
    "plot_history",
    "plot_metrics",
    "animate_history",
    "synthesize",
    "Approach",
    "ApproachOptions",
    "approach_poses",
    "GraspEnergy",
    "HandFrame",
    "InferredHand",
    "SynthOptions",
    "DISTURBANCES",
    "TERMS",
    "object_sim_params",
    "set_num_threads",
    "get_num_threads",
    "assets",
    "depth",
    "grid_cache",
    "library_path",
    "view",
    "__version__",
]


def set_num_threads(n: int) -> None:
    """Default OpenMP threads of the library calls made from the calling Python thread only
    (0 = OpenMP default): kept per calling thread, so other threads keep theirs, and a new
    thread (a threading.Thread, a pool worker) starts from the OpenMP default, not from
    this value. synthesize takes its own per call (threads=)."""
    from ._capi import call

    call(_lib.graspd_set_num_threads, int(n))


def get_num_threads() -> int:
    """This thread's default thread count (the OpenMP default when none was set)."""
    return int(_lib.graspd_get_num_threads())


def view(grasps_or_file, hand=None, obj=None, **kw):
    """Open grasps in the 3-D web viewer (graspd.viewer.view, docs/viewer.md; needs the viewer
    extra, imported only when called): a grasp file, an evaluation's records.json, a dataset
    folder, or Grasps with hand= and obj=; port=, host=, block=."""
    from .viewer import view as _view

    return _view(grasps_or_file, hand, obj, **kw)


def __getattr__(name):
    # graspd.torch (PyTorch, the `torch` extra) is imported on first use: `import graspd` needs no torch.
    if name == "torch":
        import importlib

        return importlib.import_module(".torch", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
