"""The 3D scene of both sites as Foxglove's well-known schemas, built from decoded LCM messages.

Frames: W (the operator's room) with P (the platform, PLATFORM_STATE), torso (TRACKING_OPERATOR),
handle_left/right (HAPTIC_<S>_STATE) and arm_base_left/right (each arm's mounting in P); W_remote
(the remote room W', placed in W by `remote_offset`, identity by default: the sites are mapped
one to one) with remote_base, remote_hand_left/right (REMOTE_STATE). Entities (SceneUpdate): the
rooms, the platform's and the remote base's footprints, each arm's workspace (r_min, r_opt, r_max
rings about its base), the box (REMOTE_STATE's object), the operator's walked path and the
platform's trail. This is the one place that knows fields by name; the channels themselves are
decoded generically (lcm_json).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from foxglove import messages as fm

SIDES = ("left", "right")


@dataclass
class SceneGeometry:
    """Sizes for drawing [m]; defaults are the shipped configuration's."""
    room_min: tuple[float, float, float] = (-2.5, -2.5, 0.0)
    room_max: tuple[float, float, float] = (2.5, 2.5, 2.0)
    platform_size: tuple[float, float] = (0.9, 0.7)        # along x_P, y_P
    remote_base_size: tuple[float, float] = (0.6, 0.6)     # along x_B, y_B
    box_size: tuple[float, float, float] = (0.3, 0.2, 0.2)
    workspace_r_min: float = 0.10
    workspace_r_max: float = 0.69
    remote_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)   # W' origin in W
    path_step_m: float = 0.05                                     # path decimation


def obj_bounds(path: str) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    """Axis-aligned bounds (min, max) of the vertices of a Wavefront OBJ file, or None."""
    lo = [math.inf] * 3
    hi = [-math.inf] * 3
    try:
        with open(path, encoding="utf-8") as f:
            for line in f:
                if line.startswith("v "):
                    xyz = [float(t) for t in line.split()[1:4]]
                    lo = [min(a, b) for a, b in zip(lo, xyz)]
                    hi = [max(a, b) for a, b in zip(hi, xyz)]
    except (OSError, ValueError):
        return None
    return (tuple(lo), tuple(hi)) if math.isfinite(lo[0]) else None


def geometry_from_scene(scene_dir: str) -> SceneGeometry:
    """SceneGeometry with the room and the box measured from the scene's meshes
    (meshes/walls.obj, meshes/box.obj) where they exist."""
    g = SceneGeometry()
    walls = obj_bounds(os.path.join(scene_dir, "meshes", "walls.obj"))
    if walls:
        g.room_min, g.room_max = walls
    box = obj_bounds(os.path.join(scene_dir, "meshes", "box.obj"))
    if box:
        g.box_size = tuple(h - l for l, h in zip(*box))
    return g


Quat = tuple[float, float, float, float]   # x, y, z, w
Pose = tuple[tuple[float, float, float], Quat]
_IDENTITY: Quat = (0.0, 0.0, 0.0, 1.0)


def _yaw_quat(psi: float) -> Quat:
    return (0.0, 0.0, math.sin(psi / 2), math.cos(psi / 2))


def _wxyz(q) -> Quat:
    """LCM's (w, x, y, z) as a normalised (x, y, z, w); identity when degenerate."""
    n = math.sqrt(sum(c * c for c in q)) if all(math.isfinite(c) for c in q) else 0.0
    if n < 1e-9:
        return _IDENTITY
    return (q[1] / n, q[2] / n, q[3] / n, q[0] / n)


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _ts(t_ns: int) -> fm.Timestamp:
    return fm.Timestamp(sec=t_ns // 1_000_000_000, nsec=t_ns % 1_000_000_000)


def _color(r: float, g: float, b: float, a: float = 1.0) -> fm.Color:
    return fm.Color(r=r, g=g, b=b, a=a)


def _pose(x=0.0, y=0.0, z=0.0, q: Quat = _IDENTITY) -> Pose:
    return ((x, y, z), q)


def _quat_msg(q: Quat) -> fm.Quaternion:
    return fm.Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])


def _pose_msg(pose: Pose) -> fm.Pose:
    (x, y, z), q = pose
    return fm.Pose(position=fm.Vector3(x=x, y=y, z=z), orientation=_quat_msg(q))


def _ring(radius: float, color: fm.Color, n: int = 48) -> fm.LinePrimitive:
    pts = [fm.Point3(x=radius * math.cos(2 * math.pi * i / n), y=radius * math.sin(2 * math.pi * i / n),
                     z=0.0) for i in range(n + 1)]
    return fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineStrip, pose=_pose_msg(_pose()), thickness=0.01,
                            scale_invariant=False, points=pts, color=color)


def _polyline(points: list[tuple[float, float]], z: float, color: fm.Color) -> fm.LinePrimitive:
    return fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineStrip, pose=_pose_msg(_pose()), thickness=0.02,
                            scale_invariant=False,
                            points=[fm.Point3(x=x, y=y, z=z) for x, y in points], color=color)


def _cube(pose: Pose, size: tuple[float, float, float], color: fm.Color) -> fm.CubePrimitive:
    return fm.CubePrimitive(pose=_pose_msg(pose), size=fm.Vector3(x=size[0], y=size[1], z=size[2]), color=color)


@dataclass
class _Trail:
    step: float
    points: list[tuple[float, float]] = field(default_factory=list)

    def add(self, x: float, y: float) -> None:
        if not _finite(x, y):
            return
        if not self.points or math.hypot(x - self.points[-1][0], y - self.points[-1][1]) >= self.step:
            self.points.append((x, y))


class Scene:
    """Keeps the latest pose of every frame and emits the scene at most `rate_hz` (message time)."""

    TF_TOPIC = "/tf"
    SCENE_TOPIC = "/scene"

    def __init__(self, geometry: SceneGeometry | None = None, rate_hz: float = 30.0,
                 entities_period_s: float = 1.0) -> None:
        self.g = geometry or SceneGeometry()
        self.period_ns = int(1e9 / rate_hz) if rate_hz > 0 else 0
        self.entities_period_ns = int(entities_period_s * 1e9)
        self.frames: dict[str, tuple[str, Pose]] = {}
        self.arm_r_opt = {s: 0.0 for s in SIDES}
        self.box_pose: Pose | None = None
        self.path = _Trail(self.g.path_step_m)
        self.trail = _Trail(self.g.path_step_m)
        self.next_tf_ns = 0
        self.next_entities_ns = 0
        self.changed = False

    # --- inputs (by LCM type name; fields by the .lcm contract) ---------------------------------
    def update(self, type_name: str, m) -> bool:
        """Takes one decoded message; returns True when it is an input of the scene."""
        handler = getattr(self, "_on_" + type_name.rsplit(".", 1)[-1], None)
        if handler is None:
            return False
        handler(m)
        self.changed = True
        return True

    def wants(self, type_name: str) -> bool:
        return hasattr(self, "_on_" + type_name.rsplit(".", 1)[-1])

    def _on_platform_state_t(self, m) -> None:
        if _finite(m.x, m.y, m.psi):
            self.frames["P"] = ("W", _pose(m.x, m.y, 0.0, _yaw_quat(m.psi)))
            self.trail.add(m.x, m.y)

    def _on_tracking_operator_t(self, m) -> None:
        if _finite(*m.p_WT):
            self.frames["torso"] = ("W", _pose(*m.p_WT, _wxyz(m.quat_WT)))
            self.path.add(m.p_WT[0], m.p_WT[1])

    def _on_haptic_state_t(self, m) -> None:
        if m.side not in (0, 1):
            return
        s = SIDES[m.side]
        if _finite(*m.p_WE_W):
            self.frames[f"handle_{s}"] = ("W", _pose(*m.p_WE_W, _wxyz(m.quat_WE)))
        if _finite(*m.p_PN_P):
            self.frames[f"arm_base_{s}"] = ("P", _pose(*m.p_PN_P))
        if math.isfinite(m.r_opt) and m.r_opt > 0:
            self.arm_r_opt[s] = m.r_opt

    def _on_remote_state_t(self, m) -> None:
        if _finite(m.base_x, m.base_y, m.base_psi):
            self.frames["remote_base"] = ("W_remote", _pose(m.base_x, m.base_y, 0.0,
                                                            _yaw_quat(m.base_psi)))
        for s, p in (("left", m.p_WH_left), ("right", m.p_WH_right)):
            if _finite(*p):
                self.frames[f"remote_hand_{s}"] = ("W_remote", _pose(*p))
        for o in m.objects[: max(0, m.num_objects)]:
            if o.name == "box" and _finite(*o.p):
                self.box_pose = _pose(*o.p, _wxyz(o.quat))

    # --- outputs ---------------------------------------------------------------------------------
    def due(self, t_ns: int) -> tuple[fm.FrameTransforms | None, fm.SceneUpdate | None]:
        """The transforms (at most rate_hz) and the entities (each entities_period_s, and whenever
        the transforms go out for the first time) due at message time t_ns."""
        tf = update = None
        if self.changed and t_ns >= self.next_tf_ns:
            tf = self.transforms(t_ns)
            self.next_tf_ns = t_ns + self.period_ns
            self.changed = False
            if t_ns >= self.next_entities_ns:
                update = self.entities(t_ns)
                self.next_entities_ns = t_ns + self.entities_period_ns
        return tf, update

    def transforms(self, t_ns: int) -> fm.FrameTransforms:
        ts = _ts(t_ns)
        ox, oy, oz = self.g.remote_offset
        out = [fm.FrameTransform(timestamp=ts, parent_frame_id="W", child_frame_id="W_remote",
                                 translation=fm.Vector3(x=ox, y=oy, z=oz),
                                 rotation=_quat_msg(_IDENTITY))]
        for child, (parent, ((x, y, z), q)) in sorted(self.frames.items()):
            out.append(fm.FrameTransform(timestamp=ts, parent_frame_id=parent, child_frame_id=child,
                                         translation=fm.Vector3(x=x, y=y, z=z),
                                         rotation=_quat_msg(q)))
        return fm.FrameTransforms(transforms=out)

    def _entity(self, ts, frame: str, eid: str, **primitives) -> fm.SceneEntity:
        return fm.SceneEntity(timestamp=ts, frame_id=frame, id=eid, frame_locked=True, **primitives)

    def entities(self, t_ns: int) -> fm.SceneUpdate:
        g, ts = self.g, _ts(t_ns)
        lo, hi = g.room_min, g.room_max
        outline = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1]), (lo[0], lo[1])]
        grey, blue, orange = _color(0.6, 0.6, 0.6), _color(0.2, 0.4, 0.9, 0.5), _color(0.95, 0.55, 0.1, 0.5)
        e = [
            self._entity(ts, "W", "room", lines=[_polyline(outline, 0.0, grey)]),
            self._entity(ts, "W_remote", "remote_room", lines=[_polyline(outline, 0.0, grey)]),
            self._entity(ts, "P", "platform_footprint",
                         cubes=[_cube(_pose(z=0.01), (*g.platform_size, 0.02), blue)]),
            self._entity(ts, "remote_base", "remote_base_footprint",
                         cubes=[_cube(_pose(z=0.01), (*g.remote_base_size, 0.02), orange)]),
            self._entity(ts, "W", "operator_path", lines=[_polyline(self.path.points, 0.005,
                                                                    _color(0.1, 0.7, 0.2))]),
            self._entity(ts, "W", "platform_trail", lines=[_polyline(self.trail.points, 0.005,
                                                                     _color(0.2, 0.4, 0.9))]),
        ]
        for s in SIDES:
            rings = [_ring(g.workspace_r_min, _color(0.8, 0.2, 0.2, 0.7)),
                     _ring(g.workspace_r_max, _color(0.8, 0.2, 0.2, 0.7))]
            if self.arm_r_opt[s] > 0:
                rings.append(_ring(self.arm_r_opt[s], _color(0.1, 0.7, 0.2, 0.9)))
            e.append(self._entity(ts, f"arm_base_{s}", f"workspace_{s}", lines=rings))
        if self.box_pose is not None:
            e.append(self._entity(ts, "W_remote", "box",
                                  cubes=[_cube(self.box_pose, g.box_size, _color(0.7, 0.5, 0.3, 0.9))]))
        return fm.SceneUpdate(entities=e)
