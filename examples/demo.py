"""The main job on the bundled default: the Allegro right hand over the pybullet_data mug.

Loads the hand from its URDF (example-robot-data), builds the mug's SDF grid, sets the
hand palm-down over the mug with the fingers half closed, and prints the contact
forces, the net wrench on the mug and the gradient of a wrench objective with respect
to the hand configuration, with the time each step took.
"""

import time

import numpy as np

import graspd


def main():
    t0 = time.perf_counter()
    hand = graspd.Hand.from_urdf(graspd.assets.allegro_right_hand_urdf(), n_points=3000)
    t1 = time.perf_counter()
    print(f"hand   {hand}  ({t1 - t0:.2f} s)")
    mesh = graspd.assets.pybullet_data_path("objects/mug.obj")
    obj = graspd.Object.from_mesh(mesh, resolution=256)
    t2 = time.perf_counter()
    print(f"object {mesh}\n       {obj}  ({t2 - t1:.2f} s)")

    # Palm facing down (-z) over the mug's opening, fingers half closed.
    base = np.array([0.0, 0.02, 0.27, 0.0, 1.0, 0.0, 0.0])
    q = hand.lower + 0.45 * (hand.upper - hand.lower)
    phi, _ = obj.sdf(hand.points_world(base, q))
    d_min = float(phi.min())
    print(f"\nclosest hand point is {100 * d_min:.2f} cm from the mug")

    # 1. The paper's initial smoothing radius (appendix A.2): d_min - 1 cm. Nothing
    #    touches, yet the leaky gradient of the total normal force is not zero.
    params = graspd.ContactParams(r=d_min - 0.01)
    res = hand.contact(obj, base, q, params=params)
    _, grad = obj.sdf(hand.points_world(base, q), r=params.r)
    adj_f = -grad / np.linalg.norm(grad, axis=1, keepdims=True)  # L = sum |f_n|
    t3 = time.perf_counter()
    adj_base, adj_q, _ = hand.contact_adj(obj, base, q, adj_forces=adj_f, params=params)
    t4 = time.perf_counter()
    print(f"r = {params.r:.4f} m: {(res['phi'] < 0).sum()} points penetrate, "
          f"|net force| = {np.linalg.norm(res['wrench'][:3]):.3g} N")
    print("leaky dL/d(base position), L = sum of normal force magnitudes: "
          + np.array2string(adj_base[:3], precision=1))
    step = 0.01 * adj_base[:3] / np.linalg.norm(adj_base[:3])
    moved = base.copy()
    moved[:3] += step
    phi2, _ = obj.sdf(hand.points_world(moved, q))
    print(f"a 1 cm step up that gradient brings the closest point to {100 * phi2.min():.2f} cm")
    print(f"forces + adjoint for {hand.num_points} points: {1e3 * (t4 - t3):.2f} ms "
          f"(one call through Python, {graspd.get_num_threads()} threads)")

    # 2. In contact: the r = d_min + 2 mm level set, the mug moving down at 10 cm/s.
    params = graspd.ContactParams(r=d_min + 0.002)
    twist = [0, 0, -0.1, 0, 0, 0]
    res = hand.contact(obj, base, q, twist=twist, params=params)
    print(f"\nr = {params.r:.4f} m: {(res['phi'] < 0).sum()} points penetrate")
    print("net wrench on the mug: force [N] " + np.array2string(res["wrench"][:3], precision=1)
          + "  torque [N m] " + np.array2string(res["wrench"][3:], precision=2))
    adj_base, adj_q, _ = hand.contact_adj(obj, base, q, adj_wrench=res["wrench"], twist=twist, params=params)
    print("d(|w|^2/2)/dq [per rad]:")
    for name, g in zip(hand.joint_names, adj_q):
        print(f"  {name:12s} {g: .4e}")
    sc = hand.self_collision(base, q)
    print(f"self-collision energy at this pose: {sc:.3g} N^2 over {len(hand.collision_pairs)} link pairs")


if __name__ == "__main__":
    main()
