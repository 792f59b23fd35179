"""Hand-posed Allegro grasps of the pybullet_data mug, written as a grasp file and evaluated.

The grasps are posed by a simple rule, not optimised: the palm faces the mug's axis from a
given side and height, the hand moves in until the palm touches, then each finger closes
(all its flexion joints together, thumb opposed) until it touches the mug. They are the
yardstick's test input until synthesis exists.

    python examples/allegro_grasps.py [--out out/allegro_mug]
"""

import argparse
import os
import time
import warnings

import numpy as np

import graspd

FINGERS = {"index": [1, 2, 3], "middle": [5, 6, 7], "ring": [9, 10, 11], "thumb": [13, 14, 15]}
FINGER_LINKS = {"index": ("link_1.0", "link_2.0", "link_3.0", "link_3.0_tip"),
                "middle": ("link_5.0", "link_6.0", "link_7.0", "link_7.0_tip"),
                "ring": ("link_9.0", "link_10.0", "link_11.0", "link_11.0_tip"),
                "thumb": ("link_13.0", "link_14.0", "link_15.0", "link_15.0_tip")}


def palm_rotation(approach, up):
    """Palm frame: x (palm normal) along approach, y along `up`; fingers (z) complete it."""
    x = approach / np.linalg.norm(approach)
    y = up - x * (up @ x)
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    return np.column_stack([x, y, z])


def quat_xyzw(R):
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_quat()


def pose_grasp(hand, obj, centre, approach, up, touch=-0.0005):
    R = palm_rotation(approach, up)
    q = hand.lower.copy()
    q[[0, 4, 8]] = 0.0
    q[12] = hand.upper[12]  # thumb opposed
    links = hand.contact_links
    names = np.array(hand.link_names)
    # Palm point (front face centre) on the line through the mug axis, then move in.
    palm_front = np.array([0.011, 0.0, -0.03])
    base_pos = centre - R @ palm_front - 0.08 * R[:, 0]

    def phi_of(pos, q):
        p = hand.points_world(np.r_[pos, quat_xyzw(R)], q)
        return obj.sdf(p)[0]

    for _ in range(200):
        if phi_of(base_pos, q)[names[links] == "palm_link"].min() < touch:
            break
        base_pos = base_pos + 0.001 * R[:, 0]
    for finger, joints in FINGERS.items():
        sel = np.isin(names[links], FINGER_LINKS[finger])
        for step in range(100):
            if phi_of(base_pos, q)[sel].min() < touch:
                break
            nxt = q.copy()
            nxt[joints] = np.minimum(hand.upper[joints], q[joints] + 0.03)
            if np.all(nxt == q):
                break
            q = nxt
    return np.r_[base_pos, quat_xyzw(R)], q


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="out/allegro_mug")
    ap.add_argument("--workers", type=int, default=0)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    urdf = graspd.assets.allegro_right_hand_urdf()
    mesh = graspd.assets.pybullet_data_path("objects/mug.obj")
    hand = graspd.Hand.from_urdf(urdf, n_points=3000)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = graspd.Object.from_mesh(mesh, resolution=128)
    axis_xy = np.array([0.0, 0.0])
    grasps = []
    t0 = time.perf_counter()
    for k, (az, height, up) in enumerate([(180, 0.05, (0, 0, 1)), (180, 0.05, (0, 0, -1)), (0, 0.05, (0, 0, 1)),
                                          (-60, 0.04, (0, 0, 1)), (-120, 0.06, (0, 0, 1)), (90, 0.03, (0, 0, 1))]):
        a = np.radians(az)
        approach = -np.array([np.cos(a), np.sin(a), 0.0])  # towards the axis
        centre = np.array([axis_xy[0], axis_xy[1], height])
        base, q = pose_grasp(hand, obj, centre, approach, np.array(up, dtype=float))
        grasps.append(graspd.Grasp.from_config(hand, base, q, id=f"side{az:+d}_h{int(height * 100)}_up{up[2]:+d}"))
    print(f"posed {len(grasps)} grasps in {time.perf_counter() - t0:.1f} s")
    path = os.path.join(args.out, "grasps.json")
    graspd.save_grasps(path, {"urdf": urdf, "base_link": None, "geometry": "collision"},
                       {"mesh": mesh, "scale": 1.0}, grasps)
    print(f"wrote {path}")
    from graspd._cli import eval_main

    return eval_main([path, "-o", args.out, "-j", str(args.workers), "--render", "1"])


if __name__ == "__main__":
    raise SystemExit(main())
