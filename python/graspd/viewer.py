"""The 3-D web viewer of grasps (viser; docs/viewer.md): the object, the posed hand, the contact
forces, the grasps with their metrics to step through, and the optimisation history of a grasp
on a slider. `graspd.view` and `graspd_cli view` start it; it needs the viewer extra (`pip
install 'graspd[viewer]'`), imported only here."""

from __future__ import annotations

import threading
import time
import warnings

import numpy as np

from ._capi import GraspdError
from .view_data import SORTS, collect, contact_view, history, sort_items
from .view_panels import details_text, force_colors, step_text

HAND_RGB = (60, 110, 230)  #: the hand's colour (the screenshot test looks for it)
OBJECT_RGB = (240, 150, 60)
OBJECT_OPACITY = 0.55  #: the object is see-through, so contacts inside show
ALL_UNITS = "all units"


def _viser():
    try:
        import viser
    except ImportError:
        raise GraspdError("the viewer needs viser: pip install 'graspd[viewer]' (or pip install viser)") from None
    return viser


class _Resources:
    """Hands (with contact points) and objects (SDF grids) loaded once per spec."""

    def __init__(self, n_points, resolution):
        self.n_points, self.resolution = int(n_points), int(resolution)
        self.hands, self.objects = {}, {}

    def hand(self, h):
        from .approach import hand_with_points
        from .evaluate import _hand_kwargs
        from .hand import Hand

        key = id(h) if isinstance(h, Hand) else repr(sorted(h.items())) if isinstance(h, dict) else str(h)
        if key not in self.hands:
            if isinstance(h, Hand):
                hp = hand_with_points(h)
                if hp is None:
                    raise GraspdError("this graspd.Hand has no contact points and no URDF to reload it with: load it "
                                      "with Hand.from_urdf(..., n_points=3000) to see contact forces")
            elif isinstance(h, dict):
                hp = Hand.from_urdf(**dict(_hand_kwargs(h), n_points=self.n_points))
            else:
                hp = Hand.from_urdf(str(h), n_points=self.n_points)
            self.hands[key] = (hp, [hp.link_mesh(i) for i in range(hp.num_links)])
        return self.hands[key]

    def object(self, o):
        from .object import Object

        key = id(o) if not isinstance(o, (dict, str)) else repr(sorted(o.items())) if isinstance(o, dict) else o
        if key not in self.objects:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a mesh with holes: the grid's signs come from the other rays
                if isinstance(o, Object):
                    obj = o
                elif isinstance(o, dict):
                    obj = Object.from_mesh(o["mesh"], scale=float(o.get("scale", 1.0)), resolution=self.resolution)
                else:
                    obj = Object.from_mesh(o, resolution=self.resolution)
            v, f = obj.mesh_arrays()
            self.objects[key] = (obj, v, f)
        return self.objects[key]


class Viewer:
    """A running viewer: `url`, `server` (the viser.ViserServer), `items` (the grasps, in file
    order), `show(index, step=None)`, `screenshot(path)`, `stop()`."""

    def __init__(self, items, host="127.0.0.1", port=8080, n_points=3000, resolution=256, sort="file order"):
        viser = _viser()
        self.items = items
        self._res = _Resources(n_points, resolution)
        self._lock = threading.RLock()
        self._hand_key = self._obj_key = None
        self._shown = []
        self._links = []
        self._current = None
        self._playing = False
        self.server = viser.ViserServer(host=host, port=port, label="graspd", verbose=False)
        self.server.scene.set_up_direction("+z")
        # Plain lights, no shadow maps and no environment map: shadows hide contacts more than
        # they help, and the environment map's prefiltering takes half the start-up in software
        # WebGL (headless Chromium's SwiftShader: graspd_cli view --screenshot, the tests).
        self.server.scene.configure_default_lights(cast_shadow=False)
        self.server.scene.configure_environment_map(None)
        self.server.scene.add_light_hemisphere("/sky", sky_color=(255, 255, 255), ground_color=(110, 110, 120),
                                               intensity=1.6)
        self.url = f"http://{host}:{self.server.get_port()}"
        self._build_gui(sort)
        self._refresh_list()

    # ---- GUI -------------------------------------------------------------------------------
    def _build_gui(self, sort):
        gui = self.server.gui
        have = {k for it in self.items for k, v in (it.record or {}).items() if v is not None}
        sorts = [s for s, k in SORTS.items() if k is None or k[0] in have]
        if sort not in sorts:
            raise GraspdError(f"cannot sort by {sort!r}: the grasps carry no such metric; available: {sorts}")
        with gui.add_folder("Grasps"):
            units = sorted({it.unit for it in self.items if it.unit is not None},
                           key=[it.unit for it in self.items].index)
            self._unit = gui.add_dropdown("unit", [ALL_UNITS] + units, visible=bool(units))
            self._accepted = gui.add_checkbox("accepted only", False,
                                              visible=any("accepted" in (it.record or {}) for it in self.items))
            self._sort = gui.add_dropdown("sort by", sorts, initial_value=sort)
            self._grasp = gui.add_dropdown("grasp", ["-"])
            self._prevnext = gui.add_button_group("step through", ("previous", "next"))
            self._details = gui.add_markdown("")
        with gui.add_folder("Optimisation"):
            self._step = gui.add_slider("history", 0, 1, 1, 1, disabled=True)
            self._play = gui.add_button("play")
            self._step_md = gui.add_markdown("no history: synthesise with history_every / --history-every")
        with gui.add_folder("Show"):
            self._show_obj = gui.add_checkbox("object", True)
            self._show_pts = gui.add_checkbox("contact points", True)
            self._show_arrows = gui.add_checkbox("force arrows", True)
            self._hand_opacity = gui.add_slider("hand opacity", 0.1, 1.0, 0.05, 1.0)
        for h in (self._unit, self._accepted, self._sort):
            h.on_update(lambda _e: self._refresh_list())
        self._grasp.on_update(lambda _e: self._on_grasp())
        self._prevnext.on_click(lambda e: self._advance(1 if e.target.value == "next" else -1))
        self._step.on_update(lambda _e: self._on_step())
        self._play.on_click(lambda _e: self._toggle_play())
        self._show_obj.on_update(lambda _e: self._redraw())
        self._show_pts.on_update(lambda _e: self._redraw())
        self._show_arrows.on_update(lambda _e: self._redraw())
        self._hand_opacity.on_update(lambda _e: self._set_opacity())

    def _visible_items(self):
        its = [it for it in self.items if self._unit.value == ALL_UNITS or it.unit == self._unit.value]
        if self._accepted.value:
            its = [it for it in its if (it.record or {}).get("accepted")]
        return sort_items(its, self._sort.value)

    def _refresh_list(self):
        with self._lock:
            self._shown = self._visible_items()
            labels = [f"{k + 1}. {it.label()}" for k, it in enumerate(self._shown)] or ["(no grasps)"]
            self._grasp.options = labels
            if self._grasp.value != labels[0]:
                self._grasp.value = labels[0]  # shows it, through _on_grasp
            else:
                self._on_grasp()

    def _advance(self, d):
        opts = list(self._grasp.options)
        self._grasp.value = opts[(opts.index(self._grasp.value) + d) % len(opts)]

    def _on_grasp(self):
        opts = list(self._grasp.options)
        if not self._shown or self._grasp.value not in opts:
            return
        with self._lock:
            self._show(self.items.index(self._shown[opts.index(self._grasp.value)]))

    def _on_step(self):
        with self._lock:
            if self._current is not None:
                self._draw(int(self._step.value))

    def _toggle_play(self):
        if self._playing:
            self._playing = False
            return
        if self._current is None or self._current[1] is None:
            return
        self._playing = True
        self._play.label = "pause"

        def run():
            H = len(self._current[1].step)
            k = 0 if int(self._step.value) >= H else int(self._step.value)
            while self._playing and k <= H:
                self._step.value = k
                k += 1
                time.sleep(0.08)
            self._playing = False
            self._play.label = "play"

        threading.Thread(target=run, daemon=True).start()

    # ---- scene -----------------------------------------------------------------------------
    def show(self, index, step=None):
        """Show self.items[index] (selecting it in the grasp list when it is listed): its final
        pose, or history row `step` (0-based; None or len(history): the final grasp)."""
        with self._lock:
            it = self.items[index]
            if it in self._shown:
                label = list(self._grasp.options)[self._shown.index(it)]
                if self._grasp.value != label:
                    self._grasp.value = label  # shows it, through _on_grasp
            if self._current is None or self._current[0] is not it:
                self._show(index)
            H = 0 if self._current[1] is None else len(self._current[1].step)
            k = H if step is None else int(step)
            if not 0 <= k <= H:
                raise GraspdError(f"grasp {it.grasp.id}: step {k} is not one of its {H} recorded steps (0..{H})")
            if int(self._step.value) != k:
                self._step.value = k  # draws, through _on_step

    def find(self, grasp_id):
        """Index in self.items of the grasp with this id (GraspdError when none has it)."""
        ids = [str(it.grasp.id) for it in self.items]
        if str(grasp_id) not in ids:
            raise GraspdError(f"no grasp with id {grasp_id!r}; the ids are {ids[:20]}{' ...' if len(ids) > 20 else ''}")
        return ids.index(str(grasp_id))

    def _show(self, index):
        it = self.items[index]
        hand, links = self._res.hand(it.hand)
        obj, ov, of = self._res.object(it.obj)
        self._set_hand(hand, links)
        self._set_object(it, ov, of)
        hist = history(it.grasp, hand.num_dofs)
        self._current = (it, hist, hand, obj)
        self._details.content = details_text(it)
        H = 0 if hist is None else len(hist.step)
        self._step.disabled = H == 0
        self._step.max = max(H, 1)
        if int(self._step.value) != H:
            self._step.value = H  # draws, through _on_step
        else:
            self._draw(H)

    def _set_hand(self, hand, links):
        if self._hand_key is hand:
            return
        for h in self._links:
            if h is not None:
                h.remove()
        self._links = []
        for i, (v, f) in enumerate(links):
            if len(f):
                a = float(self._hand_opacity.value)
                self._links.append(self.server.scene.add_mesh_simple(
                    f"/hand/{i}", v, f, color=HAND_RGB, opacity=None if a >= 1 else a, cast_shadow=False,
                    receive_shadow=False))
            else:
                self._links.append(None)
        self._hand_key = hand

    def _set_object(self, it, v, f):
        key = id(v)
        if self._obj_key == key:
            return
        self._obj_key = key
        self._current_mesh = v
        if len(f) == 0:
            raise GraspdError(f"object of grasp {it.grasp.id}: a grid loaded from a file has no mesh to show")
        self._obj_handle = self.server.scene.add_mesh_simple("/object", v, f, color=OBJECT_RGB,
                                                              opacity=OBJECT_OPACITY, side="double",
                                                              cast_shadow=False, receive_shadow=False)
        self._aim_camera = True

    def _camera(self, v, T, links):
        """Aim the camera at the object and hand, looking across the direction the hand comes
        from (so neither hides the other), a little from above."""
        lo, hi = v.min(0), v.max(0)
        c = 0.5 * (lo + hi)
        self._scale = float(np.linalg.norm(hi - lo)) / 2
        hv = np.concatenate([lv @ T[i, :3, :3].T + T[i, :3, 3] for i, (lv, lf) in enumerate(links) if len(lf)])
        a = hv.mean(0) - c
        a = a / max(np.linalg.norm(a), 1e-9)
        side = np.cross(a, [0.0, 0.0, 1.0])
        side = side / np.linalg.norm(side) if np.linalg.norm(side) > 1e-6 else np.array([1.0, 0.0, 0.0])
        d = side + 0.35 * a + np.array([0.0, 0.0, 0.5])
        d /= np.linalg.norm(d)
        pts = np.concatenate([v, hv])
        c = 0.5 * (pts.min(0) + pts.max(0))
        rad = float(np.max(np.linalg.norm(pts - c, axis=1)))
        # Shift the view right by a fifth of its width, so the scene sits left of the panel.
        right = np.cross(-d, [0.0, 0.0, 1.0])
        right = right / np.linalg.norm(right) if np.linalg.norm(right) > 1e-6 else np.array([1.0, 0.0, 0.0])
        target = c + 0.45 * rad * right
        cam = self.server.initial_camera
        cam.position = tuple(target + d * 2.3 * rad)
        cam.look_at = tuple(target)
        cam.up = (0.0, 0.0, 1.0)
        for client in self.server.get_clients().values():
            client.camera.position, client.camera.look_at = cam.position, cam.look_at

    def _set_opacity(self):
        a = float(self._hand_opacity.value)
        for h in self._links:
            if h is not None:
                h.opacity = None if a >= 1 else a

    def _redraw(self):
        if self._current is not None:
            with self._lock:
                self._draw(int(self._step.value))

    def _draw(self, k):
        from viser import transforms as tf

        it, hist, hand, obj = self._current
        H = 0 if hist is None else len(hist.step)
        if H and k < H:
            base, q = hist.base[k], hist.q[k]
            r = 0.0 if hist.r is None else float(hist.r[k])
            self._step_md.content = step_text(hist, k, it)
        else:
            base, q, r = it.grasp.base_pose(), hand.q_from_dict(it.grasp.joint_positions), 0.0
            self._step_md.content = (f"final grasp (r = 0); {H} recorded steps: move the slider or press play"
                                     if H else "no history: synthesise with history_every / --history-every")
        T = hand.link_poses_batch(base, q)
        if self._aim_camera:
            self._camera(self._current_mesh, T, self._res.hand(it.hand)[1])
            self._aim_camera = False
        for i, h in enumerate(self._links):
            if h is not None:
                h.position = T[i, :3, 3]
                h.wxyz = tf.SO3.from_matrix(T[i, :3, :3]).wxyz
        self._obj_handle.visible = bool(self._show_obj.value)
        pts, f, fn = contact_view(hand, obj, base, q, r)
        scene = self.server.scene
        if len(pts) and self._show_pts.value:
            scene.add_point_cloud("/contacts", pts.astype(np.float32), force_colors(fn),
                                  point_size=0.04 * self._scale, point_shape="circle")
        else:
            scene.add_point_cloud("/contacts", np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint8))
        if len(pts) and self._show_arrows.value:
            fmax = float(np.linalg.norm(f, axis=1).max())
            tip = pts + f / fmax * 0.35 * self._scale
            scene.add_arrows("/forces", np.stack([pts, tip], axis=1), force_colors(fn),
                             shaft_radius=0.004 * self._scale, head_radius=0.01 * self._scale,
                             head_length=0.025 * self._scale)
        else:
            scene.add_arrows("/forces", np.zeros((0, 2, 3)), np.zeros((0, 3), np.uint8))
        fmax_n = float(fn.max()) if len(fn) else 0.0
        self._details.content = details_text(it) + (f"\n\n**contacts** {len(pts)} points, normal force up to "
                                                f"{fmax_n:.3g} N (blue: least, red: most), r = {r * 1e3:.3g} mm")

    # ---- lifetime --------------------------------------------------------------------------
    def screenshot(self, path, size=(1280, 800), timeout=60.0):
        """A PNG of the viewer as headless Chromium sees it (graspd._chromium.screenshot)."""
        from ._chromium import screenshot

        return screenshot(self.url, path, size=size, timeout=timeout)

    def stop(self):
        self._playing = False
        self.server.stop()


def view(grasps_or_file, hand=None, obj=None, *, port=8080, host="127.0.0.1", block=True, n_points=3000,
         resolution=256, sort="file order", grasp=None, step=None):
    """Open grasps in the 3-D web viewer (docs/viewer.md) and return the Viewer.

    grasps_or_file: a grasp file, an evaluation's records.json (or its folder), a dataset folder,
    a list of those paths, or Grasps (a Grasp, a list, grasp-file dicts) with hand (graspd.Hand,
    URDF path) and obj (graspd.Object, trimesh.Trimesh, mesh path) in the grasps' frame.
    port: 0 picks a free one (a busy port: the next free); host: "0.0.0.0" serves other machines.
    block: serve until Ctrl-C (then stop); False returns at once with the server running.
    n_points: contact points of hands loaded from files; resolution: cells of the objects' SDF
    grids along the longest axis (the contact forces: synthesis's defaults); sort: the initial
    order (a key of graspd.view_data.SORTS: "file order", "SD", "hold", "IV", "epsilon"); grasp:
    the id of the grasp shown first (default: the first listed); step: show it at that recorded
    history step (0-based; default: the final grasp)."""
    items = collect(grasps_or_file, hand, obj)
    v = Viewer(items, host=host, port=port, n_points=n_points, resolution=resolution, sort=sort)
    if grasp is not None or step is not None:
        try:
            v.show(v.find(grasp) if grasp is not None else v.items.index(v._shown[0]), step)
        except BaseException:
            v.stop()
            raise
    if not block:
        return v
    print(f"graspd viewer: {len(items)} grasps at {v.url} (Ctrl-C stops it)", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        v.stop()
    return v
