"""meshcat scenes of a Pinocchio model: static HTML snapshots, animations, live loopback viewing.

The scene is drawn by Pinocchio's ``MeshcatVisualizer`` into a meshcat ``Visualizer``. For a
static HTML export no server is needed: :class:`RecordingWindow` stands in for meshcat's ZMQ
window and keeps the scene tree exactly as meshcat's server does, then writes the same
self-contained HTML (viewer JavaScript + msgpack scene commands) as the server's
``get_scene``. For live viewing, :func:`serve` connects to a server bound to 127.0.0.1
(:mod:`fesmsk.viz.meshcat_server`).

fesmsk models are Y-up; meshcat's world is Z-up, so the model root node is rotated by +90 deg
about X. The default camera looks at the sagittal plane from the subject's right (+Z).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fesmsk.io.atomic import atomic_write_text

ROOT = "fesmsk"
#: colour steps of animated lines (activation 0, 0.2, ..., 1)
LEVELS = 6
Y_UP_TO_Z_UP = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])


class RecordingWindow:
    """Offline replacement of ``meshcat.visualizer.ViewerWindow``: records, never connects."""

    web_url = None
    zmq_url = None

    def __init__(self):
        from meshcat.servers.tree import SceneTree
        self.tree = SceneTree()

    def send(self, command):
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        cmd = data["type"]
        path = [p for p in data["path"].split("/") if p]
        packed = umsgpack.packb(data)
        node = find_node(self.tree, path)
        if cmd == "set_transform":
            node.transform = packed
        elif cmd == "set_object":
            node.object = packed
            node.properties = []
        elif cmd == "set_property":
            node.properties.append(packed)
        elif cmd == "set_animation":
            node.animation = packed
        elif cmd == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                if path[-1] in parent:
                    del parent[path[-1]]
            else:
                self.tree = SceneTree()

    def get_scene(self) -> str:
        """Self-contained HTML of the recorded scene (as meshcat's server ``get_scene``)."""
        import os

        from meshcat.servers.tree import walk
        from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

        cmds = []
        for node in walk(self.tree):
            if node.object is not None:
                cmds.append(create_command(node.object))
            cmds.extend(create_command(p) for p in node.properties)
            if node.transform is not None:
                cmds.append(create_command(node.transform))
            if node.animation is not None:
                cmds.append(create_command(node.animation))
        with open(os.path.join(VIEWER_ROOT, "main.min.js"), encoding="utf-8") as fh:
            js = fh.read()
        return ("<!DOCTYPE html>\n<html><head><meta charset=utf-8><title>fesmsk</title></head>"
                "<body><div id=\"meshcat-pane\"></div>\n<script>" + js + "</script>\n<script>\n"
                "var viewer = new MeshCat.Viewer(document.getElementById(\"meshcat-pane\"));\n"
                + "".join(cmds) + "\n</script>\n<style>body {margin: 0;} #meshcat-pane "
                "{width: 100vw; height: 100vh; overflow: hidden;}</style>\n"
                "<script id=\"embedded-json\"></script></body></html>\n")


class Scene:
    """A Pinocchio model drawn in a meshcat visualizer (offline recording or live window)."""

    def __init__(self, model, visual_model, viewer=None, camera=None):
        import meshcat
        import pinocchio as pin
        from pinocchio.visualize import MeshcatVisualizer

        self.model, self.visual_model = model, visual_model
        self.window = None
        if viewer is None:
            self.window = RecordingWindow()
            viewer = meshcat.Visualizer(window=self.window)
        self.viewer = viewer
        self.viz = MeshcatVisualizer(model, pin.GeometryModel(), visual_model)
        self.viz.initViewer(viewer=viewer)
        self.viz.loadViewerModel(rootNodeName=ROOT)
        viewer["/Grid"].set_property("visible", False)
        viewer["/Axes"].set_property("visible", False)
        self.set_camera(**(camera or {}))

    def set_camera(self, target_m=(0.0, 0.0, 0.0), distance_m=2.6, elevation=0.1):
        """Look at ``target_m`` (model coordinates, Y up) from the subject's right side (+Z).

        meshcat's orbit controls look at the world origin, so the model root is shifted to
        put ``target_m`` there; the camera sits ``distance_m`` away on +Z_model, raised by
        ``elevation`` × distance.
        """
        T = Y_UP_TO_Z_UP.copy()
        T[:3, 3] = -(Y_UP_TO_Z_UP[:3, :3] @ np.asarray(target_m, dtype=float))
        self.viewer[ROOT].set_transform(T)
        # position in three.js's Y-up camera frame: +Z_model maps to +Z there
        self.viewer["/Cameras/default/rotated/<object>"].set_property(
            "position", [0.0, elevation * distance_m, distance_m])

    def display(self, q) -> None:
        """Show configuration ``q``."""
        self.viz.display(np.asarray(q, dtype=float))

    def animate(self, qs, fps: float = 30.0, repetitions: int = 1, lines=None) -> None:
        """Record the trajectory ``qs`` (n × nq) as a meshcat animation clip.

        meshcat animation tracks hold position, quaternion and scale separately (a scaled
        matrix would corrupt the quaternion), so the mesh scale goes into its own track.
        ``lines``: {name: (points (n, P, 3) model coordinates, levels (n,) in [0, 1])},
        polylines drawn as thin cylinders per segment whose pose, length and colour follow
        the frames (muscle paths coloured by activation, :func:`activation_colour`). meshcat
        animates transforms and visibility but not material colours, so each segment holds
        one cylinder per colour of a :data:`LEVELS`-step palette and the frame's level is
        the visible one.
        """
        import meshcat.animation
        import pinocchio as pin

        qs = np.asarray(qs, dtype=float)
        anim = meshcat.animation.Animation(default_framerate=fps)
        data, gdata = self.model.createData(), pin.GeometryData(self.visual_model)
        names = [self.viz.getViewerNodeName(g, pin.GeometryType.VISUAL)
                 for g in self.visual_model.geometryObjects]
        segs = self._add_lines(lines or {})
        for i, q in enumerate(qs):
            pin.forwardKinematics(self.model, data, q)
            pin.updateGeometryPlacements(self.model, data, self.visual_model, gdata)
            with anim.at_frame(self.viewer, i) as frame:
                for k, g in enumerate(self.visual_model.geometryObjects):
                    node = frame[names[k]]
                    node.set_transform(gdata.oMg[k].homogeneous)
                    node.set_property("scale", "vector3", [float(v) for v in g.meshScale])
                for path, p0, p1, level in segs:
                    T, length = _segment_pose(p0[i], p1[i])
                    frame[path].set_transform(T)
                    frame[path].set_property("scale", "vector3", [1.0, length, 1.0])
                    for k in range(LEVELS):
                        frame[f"{path}/c{k}"].set_property("visible", "boolean",
                                                           bool(level[i] == k))
        self.display(qs[0])
        for path, p0, p1, level in segs:
            T, length = _segment_pose(p0[0], p1[0])
            self.viewer[path].set_transform(T @ np.diag([1.0, length, 1.0, 1.0]))
            for k in range(LEVELS):
                self.viewer[f"{path}/c{k}"].set_property("visible", bool(level[0] == k))
        self.viewer.set_animation(anim, play=True, repetitions=repetitions)

    def _add_lines(self, lines: dict, radius_m: float = 0.012) -> list:
        """Create :data:`LEVELS` coloured unit cylinders per polyline segment under the root."""
        import meshcat.geometry as mg

        palette = activation_colour(np.linspace(0.0, 1.0, LEVELS))
        hexes = [int(255 * c[0]) << 16 | int(255 * c[1]) << 8 | int(255 * c[2]) for c in palette]
        segs = []
        for name, (pts, values) in lines.items():
            pts = np.asarray(pts, float)
            level = np.rint(np.clip(np.asarray(values, float), 0, 1) * (LEVELS - 1)).astype(int)
            for j in range(pts.shape[1] - 1):
                path = f"{ROOT}/lines/{name}/{j}"
                for k, hx in enumerate(hexes):
                    self.viewer[f"{path}/c{k}"].set_object(mg.Cylinder(1.0, radius_m),
                                                           mg.MeshLambertMaterial(color=hx))
                segs.append((path, pts[:, j], pts[:, j + 1], level))
        return segs

    def static_html(self) -> str:
        """Self-contained HTML of the current scene."""
        return self.viewer.static_html()

    def write_html(self, path: str | Path) -> Path:
        """Write :meth:`static_html` atomically."""
        return atomic_write_text(path, self.static_html())


def _segment_pose(p0, p1):
    """(4×4 transform, length) of a unit Y-axis cylinder spanning p0 → p1 (model frame)."""
    d = np.asarray(p1, float) - np.asarray(p0, float)
    length = float(np.linalg.norm(d))
    y = d / length if length > 1e-12 else np.array([0.0, 1.0, 0.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = 0.5 * (np.asarray(p0, float) + np.asarray(p1, float))
    return T, max(length, 1e-6)


def activation_colour(a):
    """RGB in [0, 1] of activations a ∈ [0, 1]: grey-blue (0) through orange to red (1)."""
    a = np.clip(np.asarray(a, float), 0.0, 1.0)[..., None]
    lo, mid, hi = np.array([0.45, 0.55, 0.75]), np.array([1.0, 0.6, 0.1]), np.array([0.85, 0.0, 0.0])
    return np.where(a < 0.5, lo + (mid - lo) * (2 * a), mid + (hi - mid) * (2 * a - 1))


def auto_camera(model, visual_model, q) -> dict:
    """Camera settings framing all visuals at ``q``: target at the centre of their origins."""
    import pinocchio as pin

    data, gdata = model.createData(), pin.GeometryData(visual_model)
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    pin.updateGeometryPlacements(model, data, visual_model, gdata)
    if not len(gdata.oMg):
        return {}
    pts = np.array([M.translation for M in gdata.oMg])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    extent = float(max(hi[0] - lo[0], hi[1] - lo[1], 0.5))
    return {"target_m": tuple(0.5 * (lo + hi) * [1, 1, 0]), "distance_m": 1.1 * extent + 0.3}


def _draw(model, visual_model, q, qs, fps, camera, viewer=None, lines=None) -> Scene:
    """Scene of ``q`` (default neutral) or an animation of ``qs``; camera per ``auto_camera``."""
    import pinocchio as pin

    q = pin.neutral(model) if q is None else q
    if camera is None:
        camera = auto_camera(model, visual_model, qs[0] if qs is not None else q)
    scene = Scene(model, visual_model, viewer=viewer, camera=camera)
    if qs is not None:
        scene.animate(qs, fps=fps, lines=lines)
    else:
        scene.display(q)
    return scene


class _CountingUUID:
    """Stands in for the ``uuid`` module inside ``meshcat.geometry`` during an export: the
    geometry and material ids become 1, 2, 3, ... instead of time-based ``uuid1`` values, so
    the same scene writes the same bytes (a rerun of ``fesmsk view --html`` is comparable)."""

    def __init__(self):
        import uuid  # noqa: PLC0415
        self._uuid, self._n = uuid, 0

    def uuid1(self, *_, **__):
        self._n += 1
        return self._uuid.UUID(int=self._n)

    def __getattr__(self, name):
        return getattr(self._uuid, name)


def export_html(model, visual_model, path, q=None, qs=None, fps: float = 30.0,
                camera=None, lines=None) -> Path:
    """Static HTML snapshot of ``q`` (default neutral), or an animation of ``qs`` (n × nq)
    with optional coloured ``lines`` (:meth:`Scene.animate`). Deterministic: the same scene
    gives the same file (:class:`_CountingUUID`).

    ``camera`` (keywords of :meth:`Scene.set_camera`) defaults to :func:`auto_camera`.
    """
    import meshcat.geometry as mg  # noqa: PLC0415
    saved, mg.uuid = mg.uuid, _CountingUUID()
    try:
        return _draw(model, visual_model, q, qs, fps, camera, lines=lines).write_html(path)
    finally:
        mg.uuid = saved


def serve(model, visual_model, q=None, qs=None, fps: float = 30.0, camera=None, lines=None):
    """Start a loopback server, draw the model, return (server, scene); caller stops server."""
    import meshcat

    from fesmsk.viz.meshcat_server import start_loopback_server

    server = start_loopback_server()
    try:
        viewer = meshcat.Visualizer(zmq_url=server.zmq_url)
        scene = _draw(model, visual_model, q, qs, fps, camera, viewer=viewer, lines=lines)
    except BaseException:
        server.stop()
        raise
    return server, scene
