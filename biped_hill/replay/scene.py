"""The Meshcat scene of a replay: links through Pinocchio's visualizer, ground, muscles, ground reaction, COM path.

meshcat is optional (``pip install biped_hill[replay]``) and imported on use.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..errors import BipedHillError
from ..model import Robot, load_robot
from .frames import FPS, GRF_SCALE, LEVELS, VIEW_AHEAD, VIEW_HEIGHT, level_colour, replay_frames, tension_levels

CAMERA_DISTANCE = 2.0  # m, from the side


def _meshcat():
    try:
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat
            import meshcat.animation
            import meshcat.geometry
    except ImportError as exc:  # pragma: no cover - exercised only without meshcat
        raise BipedHillError("replay needs meshcat: pip install 'biped_hill[replay]' (or pip install meshcat)") from exc
    return meshcat


def _hex(rgb) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) + (g << 8) + b


def _segment_transform(a, b):
    """Homogeneous transform putting a unit y-axis cylinder between a and b (x-z points); and its length."""
    a3, b3 = np.array([a[0], 0.0, a[1]]), np.array([b[0], 0.0, b[1]])
    d = b3 - a3
    length = float(np.linalg.norm(d))
    e2 = d / length if length > 0 else np.array([0.0, 0.0, 1.0])
    e3 = np.array([0.0, 1.0, 0.0])
    e1 = np.cross(e2, e3)
    T = np.eye(4)
    T[:3, :3] = np.stack([e1, e2, e3], axis=1)
    T[:3, 3] = 0.5 * (a3 + b3)
    return T, length


def _pinocchio_visualizer(robot: Robot, visual_model, node):
    """pinocchio.visualize.MeshcatVisualizer drawing ``visual_model`` under the meshcat ``node``."""
    import warnings

    from pinocchio.visualize import MeshcatVisualizer

    viz = MeshcatVisualizer(robot.model, None, visual_model)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        viz.initViewer(viewer=node)
        viz.loadViewerModel(rootNodeName="pinocchio")
    return viz


def _scaled(T: np.ndarray, scale) -> np.ndarray:
    """A placement with a mesh scale applied (as Pinocchio's visualizer does)."""
    from pinocchio.visualize.meshcat_visualizer import applyScalingOnHomegeneousTransform

    return applyScalingOnHomegeneousTransform(T, scale)


def build_scene(vis, result, robot: Robot | None = None, steps: int = 1, speed: float = 1.0, loop: bool = True):
    """Load the scene into a meshcat Visualizer and set its animation. Returns ReplayFrames."""
    mc = _meshcat()
    robot = robot or load_robot()
    frames = replay_frames(result, robot, steps, speed)
    viz = _static_scene(vis, mc.geometry, frames, robot)
    scale = float(np.max(np.abs(frames.tension))) if frames.tension.size else 1.0
    levels = tension_levels(frames.tension, scale)
    anim = mc.animation.Animation(default_framerate=FPS)
    for f in range(len(frames.t)):
        with anim.at_frame(vis, f) as frame:
            _set_frame(frame["world"], frames, f, robot, viz, levels)
    vis.set_animation(anim, play=True, repetitions=10_000 if loop else 1)
    return frames


def _static_scene(vis, g, frames, robot: Robot):
    """Background, camera, ground, the robot's visuals, one segment per muscle and colour level,
    the ground-reaction arrow and the planned COM path. Returns Pinocchio's visualizer."""
    vis.delete()
    vis["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
    vis["/Background"].set_property("bottom_color", [0.93, 0.95, 1.0])
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    # Meshcat's orbit camera looks at the world origin: keep it on the side (-y), level with
    # the origin, and move the world instead, so that the hip stays in view
    vis["/Cameras/default"].set_transform(np.eye(4))
    vis["/Cameras/default/rotated/<object>"].set_property("position", [0.0, 0.0, CAMERA_DISTANCE])
    world = vis["world"]
    x_end = float(frames.q[-1, 0]) + 1.5
    world["ground"].set_object(g.Box([x_end + 3.0, 1.0, 0.02]), g.MeshLambertMaterial(color=0x8B6B4A))
    world["ground"].set_transform(pin.SE3(np.eye(3), np.array([(x_end - 1.5) / 2, 0.0, -0.011])).homogeneous)
    # the robot's visuals (primitives or meshes) through Pinocchio's own Meshcat loader
    viz = _pinocchio_visualizer(robot, robot.visuals(), world["robot"])
    # muscles: one pre-coloured segment per colour level, exactly one visible per frame
    for i in range(frames.muscle_ends.shape[1]):
        for lv in range(2 * LEVELS):
            node = world["muscles"][f"muscle_{i + 1}"][f"level_{lv}"]
            node.set_object(g.Cylinder(1.0, 0.012), g.MeshLambertMaterial(color=_hex(level_colour(lv))))
    # ground reaction arrow: shaft and head
    world["grf"]["shaft"].set_object(g.Cylinder(1.0, 0.01), g.MeshLambertMaterial(color=0x2E8B57))
    world["grf"]["head"].set_object(
        g.Cylinder(0.06, radiusTop=0.0, radiusBottom=0.03), g.MeshLambertMaterial(color=0x2E8B57)
    )
    # planned centre-of-mass path (slightly in front of the robot so that it is not hidden)
    pts = np.stack([frames.com_path[:, 0], np.full(len(frames.com_path), -0.05), frames.com_path[:, 1]])
    world["com_path"].set_object(
        g.Line(g.PointsGeometry(pts.astype(np.float32)), g.LineBasicMaterial(color=0x000000, linewidth=2))
    )
    return viz


def _set_frame(w, frames, f: int, robot: Robot, viz, levels: np.ndarray) -> None:
    """Frame f of the animation under the animation node ``w`` of the world."""
    gmodel, gdata = viz.visual_model, viz.visual_data
    pin.updateGeometryPlacements(robot.model, robot.data, gmodel, gdata, frames.q[f])
    view = np.eye(4)
    view[:3, 3] = [-frames.q[f, 0] - VIEW_AHEAD, 0.0, -VIEW_HEIGHT]
    w.set_transform(view)
    for obj, placement in zip(gmodel.geometryObjects, gdata.oMg, strict=True):
        name = viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)
        w["robot"][name].set_transform(_scaled(placement.homogeneous, obj.meshScale))
    for i in range(frames.muscle_ends.shape[1]):
        T, length = _segment_transform(*frames.muscle_ends[f, i])
        for lv in range(2 * LEVELS):
            node = w["muscles"][f"muscle_{i + 1}"][f"level_{lv}"]
            node.set_transform(T)
            node.set_property("scale", "vector3", [1.0, max(length, 1e-6), 1.0])
            node.set_property("visible", "boolean", bool(levels[f, i] == lv))
    force = frames.grf[f]
    on = bool(frames.stance[f] and np.hypot(*force) > 1e-6)
    tip = frames.toe[f] + force * GRF_SCALE
    T, length = _segment_transform(frames.toe[f], tip if on else frames.toe[f] + np.array([0.0, 1e-3]))
    w["grf"]["shaft"].set_transform(T)
    w["grf"]["shaft"].set_property("scale", "vector3", [1.0, max(length, 1e-6), 1.0])
    w["grf"]["shaft"].set_property("visible", "boolean", on)
    H = T.copy()
    H[:3, 3] = np.array([tip[0], 0.0, tip[1]]) + 0.03 * H[:3, 1]
    w["grf"]["head"].set_transform(H)
    w["grf"]["head"].set_property("visible", "boolean", on)
