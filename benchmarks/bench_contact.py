"""Contact forces and their gradient with respect to the hand configuration.

3,000 contact points on the Allegro right hand against the pybullet_data mug's SDF
(256 cells): one evaluation of the forces and of dL/d(base pose, q) for an incoming
force adjoint, per configuration, unbatched and batched, one thread and all cores; the
hand above the mug (all points outside the grid), then lowered around it.

The peer a user would pick instead is a PyTorch CPU stack: pytorch_kinematics FK +
grid_sample on the same SDF grid + autograd (the normal-force part only, which is
less work than graspd's forces with friction). It runs when torch and
pytorch_kinematics are installed (pip install torch pytorch-kinematics).

    python benchmarks/bench_contact.py [--repeats 200]
"""

import argparse
import os
import time
import warnings

import numpy as np

import graspd


def configs(hand, B, rng, height=0.2):
    base = np.tile([0.0, 0.02, height, 0.0, 1.0, 0.0, 0.0], (B, 1))
    base[:, :3] += rng.uniform(-0.01, 0.01, (B, 3))
    q = hand.lower + rng.uniform(0.2, 0.6, (B, hand.num_dofs)) * (hand.upper - hand.lower)
    return base, q


def time_graspd(hand, obj, B, threads, repeats, rng, height=0.2):
    graspd.set_num_threads(threads)
    params = graspd.ContactParams(r=0.05)
    base, q = configs(hand, B, rng, height)
    adj = rng.normal(size=(B, hand.num_points, 3))
    if B == 1:
        base, q, adj = base[0], q[0], adj[0]
    hand.contact_adj(obj, base, q, adj_forces=adj, params=params)  # warm-up
    t = time.perf_counter()
    for _ in range(repeats):
        hand.contact_adj(obj, base, q, adj_forces=adj, params=params)
    return (time.perf_counter() - t) / repeats / B


def time_torch(hand, obj, B, threads, repeats, rng):
    import pytorch_kinematics as pk
    import torch

    torch.set_num_threads(threads)
    dtype = torch.float64
    chain = pk.build_chain_from_urdf(open(hand.urdf, "rb").read()).to(dtype=dtype)
    names = chain.get_joint_parameter_names()
    order = [hand.joint_names.index(n) for n in names]
    vals = torch.tensor(obj.values, dtype=dtype)[None, None]  # (1, 1, nz, ny, nx)
    lo = torch.tensor(obj.origin, dtype=dtype)
    hi = lo + obj.spacing * (torch.tensor(obj.dims, dtype=dtype) - 1)
    pts = torch.tensor(hand.contact_points, dtype=dtype)
    links = [hand.link_names[i] for i in hand.contact_links]
    groups = {}
    for i, ln in enumerate(links):
        groups.setdefault(ln, []).append(i)
    base_np, q_np = configs(hand, B, rng)
    w = torch.tensor(rng.normal(size=(B, hand.num_points, 3)), dtype=dtype)

    def quat_to_matrix(qt):
        qt = qt / qt.norm(dim=-1, keepdim=True)
        x, y, z, ww = qt.unbind(-1)
        return torch.stack([
            1 - 2 * (y * y + z * z), 2 * (x * y - z * ww), 2 * (x * z + y * ww),
            2 * (x * y + z * ww), 1 - 2 * (x * x + z * z), 2 * (y * z - x * ww),
            2 * (x * z - y * ww), 2 * (y * z + x * ww), 1 - 2 * (x * x + y * y)], -1).reshape(*qt.shape[:-1], 3, 3)

    def step():
        base = torch.tensor(base_np, dtype=dtype, requires_grad=True)
        q = torch.tensor(q_np[:, order], dtype=dtype, requires_grad=True)
        fk = chain.forward_kinematics(q)
        Rb, pb = quat_to_matrix(base[:, 3:]), base[:, :3]
        world = torch.empty(B, hand.num_points, 3, dtype=dtype)
        parts = []
        for ln, idx in groups.items():
            T = fk[ln].get_matrix()  # (B, 4, 4) in the root frame
            local = pts[idx] @ T[:, :3, :3].transpose(1, 2) + T[:, None, :3, 3]
            parts.append((idx, local @ Rb.transpose(1, 2) + pb[:, None]))
        world = torch.cat([p for _, p in parts], 1)
        perm = torch.tensor(np.concatenate([i for i, _ in parts]))
        x = world[:, torch.argsort(perm)]
        xc = torch.maximum(torch.minimum(x, hi), lo)
        g = 2 * (xc - lo) / (hi - lo) - 1  # grid_sample wants (x, y, z) in [-1, 1]
        phi = torch.nn.functional.grid_sample(vals.expand(B, -1, -1, -1, -1), g[:, :, None, None, :],
                                              mode="bilinear", align_corners=True)[:, 0, :, 0, 0]
        phi = phi + (x - xc).norm(dim=-1)
        n = torch.autograd.grad(phi.sum(), x, create_graph=True)[0]
        n = n / n.norm(dim=-1, keepdim=True).clamp_min(1e-12)
        f = 1e6 * torch.clamp(phi - 0.05, max=0.0)[..., None] * n
        (f * w).sum().backward()
        return base.grad, q.grad

    step()
    t = time.perf_counter()
    for _ in range(repeats):
        step()
    return (time.perf_counter() - t) / repeats / B


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    hand = graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf(), n_points=3000)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = graspd.Object.from_mesh(graspd.assets.pybullet_data_path("objects/mug.obj"), resolution=256)
    cores = os.cpu_count()
    try:
        import pytorch_kinematics  # noqa: F401
        import torch  # noqa: F401

        have_torch = True
    except ImportError:
        have_torch = False
    print(f"Allegro hand, {hand.num_points} contact points, mug SDF {obj.dims}, {cores} cores\n")
    print("| case | graspd forces+friction+adjoint [us/config] | PyTorch normal force+autograd [us/config] | speed-up |")
    print("|---|---|---|---|")
    for B, threads, label in [(1, 1, "unbatched, 1 thread"), (16, 1, "batch of 16, 1 thread"),
                              (64, 1, "batch of 64, 1 thread"), (64, cores, f"batch of 64, {cores} threads")]:
        reps = max(5, args.repeats // B)
        tg = time_graspd(hand, obj, B, threads, reps, rng) * 1e6
        if have_torch and B <= 16:
            tt = time_torch(hand, obj, B, threads, max(3, reps // 10), rng) * 1e6
            print(f"| {label} | {tg:.1f} | {tt:.1f} | {tt / tg:.0f}x |")
        else:
            note = "n/a (pip install torch pytorch-kinematics)" if not have_torch else "-"
            print(f"| {label} | {tg:.1f} | {note} | |")
    # The same hand lowered 10 cm, around the mug: most points inside the grid, where the
    # samples read the grid in 3-D (memory-bound on this machine class).
    base, q = configs(hand, 1, rng, 0.1)
    P = hand.link_poses(base[0], q[0])
    pts = np.array([P[hand.link_names[l]][:3, :3] @ p + P[hand.link_names[l]][:3, 3]
                    for p, l in zip(hand.contact_points, hand.contact_links)])
    lo = np.asarray(obj.origin)
    hi = lo + obj.spacing * (np.asarray(obj.dims) - 1)
    inside = np.all((pts >= lo) & (pts <= hi), axis=1).mean()
    touching = (obj.sdf(pts)[0] < 0.05).mean()
    print(f"\nThe hand lowered 10 cm, around the mug ({inside:.0%} of the points inside the grid, "
          f"{touching:.0%} within r = 5 cm of the surface):\n")
    print("| case | graspd forces+friction+adjoint [us/config] |")
    print("|---|---|")
    for B, threads, label in [(16, 1, "batch of 16, 1 thread"), (64, cores, f"batch of 64, {cores} threads")]:
        tg = time_graspd(hand, obj, B, threads, max(5, args.repeats // B), rng, 0.1) * 1e6
        print(f"| {label} | {tg:.1f} |")
    graspd.set_num_threads(0)


if __name__ == "__main__":
    main()
