"""One grasp's optimisation as an animation (docs/plots.md): the hand of each history record,
rendered by graspd.render, beside the loss terms with a marker at the record's step. GIF through
matplotlib's Pillow writer; MP4 through its ffmpeg writer, where an ffmpeg is on the PATH."""

from __future__ import annotations

import os

import numpy as np

from ._capi import GraspdError
from .plot import _figure, history_of


def animate_history(grasp, hand, object_mesh, path, *, frames=30, size=(360, 300), views=1, fps=6, quality=0.5,
                    terms=("task", "phys", "grasp", "limit")):
    """Write an animation of `grasp`'s synthesis history to path (.gif, or .mp4 with ffmpeg).

    hand: the graspd.Hand the grasp was synthesised with; object_mesh: a trimesh.Trimesh, an
    ExactMesh or a mesh path (scale 1). frames: at most this many history records (evenly
    spread, the last always) and then the final grasp; size, views, quality: graspd.render's.
    terms: loss terms drawn beside the pictures (those the history has). Returns the number of
    frames written."""
    from .evaluate import _as_mesh
    from .render import grasp_meshes, render_meshes

    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in (".gif", ".mp4"):
        raise GraspdError(f"{path}: the animation is written as .gif or .mp4")
    fig, axes = _figure(2, ncols=2, panel=(4.2, 3.6))
    from matplotlib import animation

    if ext == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise GraspdError(f"{path}: an MP4 needs ffmpeg on the PATH (apt-get install ffmpeg), and there is none; "
                          f"write a .gif instead")
    h = history_of(grasp)
    steps, base, joints = h["step"], h["base_pose"], h["joint_positions"]
    if joints.shape[1] != hand.num_dofs:
        raise GraspdError(f"the history records {joints.shape[1]} joints, the hand has {hand.num_dofs}: "
                          f"not the hand it was synthesised with")
    if int(frames) < 1:
        raise GraspdError(f"frames must be at least 1, got {frames}")
    pick = np.unique(np.linspace(0, len(steps) - 1, min(int(frames), len(steps))).round().astype(int))
    poses = [(base[i], joints[i], f"step {int(steps[i])}") for i in pick]
    poses.append((grasp.base_pose(), hand.q_from_dict(grasp.joint_positions), "final grasp"))
    mesh, _ = _as_mesh(object_mesh, 1.0)
    frame = _framing(hand, mesh, [poses[0][:2], poses[-1][:2]])

    ax_img, ax_loss = axes
    ax_img.axis("off")
    names = [t for t in terms if t in h["terms"] and np.any(h["terms"][t] != 0)]
    for k, t in enumerate(names):
        ax_loss.plot(steps, h["terms"][t], color=f"C{k}", lw=1.2, label=t)
    if names and all(np.all(h["terms"][t] > 0) for t in names):
        ax_loss.set_yscale("log")
    ax_loss.set_xlabel("step", fontsize=8)
    ax_loss.set_title("loss terms", fontsize=9)
    ax_loss.tick_params(labelsize=7)
    ax_loss.grid(alpha=0.3)
    if names:
        ax_loss.legend(fontsize=7)
    marker = ax_loss.axvline(steps[0], color="k", lw=1.0)
    image = None
    writer = animation.PillowWriter(fps=fps) if ext == ".gif" else animation.FFMpegWriter(fps=fps)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with writer.saving(fig, os.fspath(path), dpi=90):
        for b, q, label in poses:
            rgb = render_meshes(grasp_meshes(hand, mesh, b, q), None, size, views=views, frame=frame,
                                quality=quality)
            if image is None:
                image = ax_img.imshow(rgb)
            else:
                image.set_data(rgb)
            ax_img.set_title(f"grasp {grasp.id}, {label}" if grasp.id is not None else label, fontsize=9)
            x = steps[-1] if label == "final grasp" else float(label.split()[1])
            marker.set_xdata([x, x])
            writer.grab_frame()
    return len(poses)


def _framing(hand, mesh, configs):
    """(centre (3), radius) [m] holding the object and the hand at each (base, q)."""
    pts = [np.asarray(mesh.vertices)] + [np.asarray(hand.mesh(b, q).vertices) for b, q in configs]
    p = np.concatenate(pts)
    lo, hi = p.min(0), p.max(0)
    return 0.5 * (lo + hi), float(np.linalg.norm(hi - lo)) / 2
