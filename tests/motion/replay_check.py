"""An independent check of a written solution, as a user would run one: it reads `spec.json`,
`plan.json` and `trajectory.json`, replays the trajectory in a fresh SAPIEN scene every 20 ms (SAPIEN's
own forward kinematics), and tests the robot against every scene body with FCL on the VISUAL triangle
meshes, not the planner's convex collision pieces. It shares no code with the planner's checks.

Reported: robot-scene contacts (the hand may touch only the door it pulls, between closing on its handle
and letting go;
held food may touch its supports only while lifted or lowered), the deepest finger penetration into
any food's visual mesh, and joint position, velocity and acceleration limits from finite differences
of the stored samples.
"""

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sapien
import trimesh
from mplib.pymp.collision_detection import fcl

from pigi_sapien.motion.timing import ACCELERATION, VELOCITY
from pigi_sapien.world.builder import build_scene
from pigi_sapien.world.sampler import object_geometry
from pigi_sapien.world.spec import SceneSpec

STEP = 0.02  # seconds between replayed configurations
HAND = ("wrist_roll_link", "gripper_link", "l_gripper_finger_link", "r_gripper_finger_link")
FINGERS = ("l_gripper_finger_link", "r_gripper_finger_link")


@dataclass
class _Body:
    name: str  # scene object ("fridge1:door1", "tomato1") or robot link
    entity: sapien.Entity
    obj: fcl.CollisionObject
    centre: np.ndarray  # bounding sphere, entity frame
    radius: float
    points: np.ndarray  # visual vertices plus surface samples, entity frame
    planes: tuple[np.ndarray, np.ndarray] | None = None  # convex hull's face normals and offsets (fingers)


@dataclass
class Report:
    contacts: list[str] = field(default_factory=list)
    finger_penetration: float = 0.0  # metres, into any food
    handle_penetration: float = 0.0  # metres, into the door being pulled (its handle)
    deepest: dict[str, float] = field(default_factory=dict)  # segment kind -> deepest finger penetration
    limit_violations: list[str] = field(default_factory=list)
    samples: int = 0


def _visual_mesh(entity: sapien.Entity) -> trimesh.Trimesh | None:
    body = entity.find_component_by_type(sapien.render.RenderBodyComponent)
    if body is None:
        return None
    meshes = []
    for shape in body.render_shapes:
        local = shape.local_pose.to_transformation_matrix()
        scale = np.asarray(shape.scale) if hasattr(shape, "scale") else np.ones(3)
        for part in shape.parts:
            v = np.asarray(part.vertices, dtype=float) * scale
            meshes.append(
                trimesh.Trimesh(v @ local[:3, :3].T + local[:3, 3], np.asarray(part.triangles), process=False)
            )
    return trimesh.util.concatenate(meshes) if meshes else None


def _body(name: str, entity: sapien.Entity) -> _Body | None:
    mesh = _visual_mesh(entity)
    if mesh is None or len(mesh.faces) == 0:
        return None
    model = fcl.BVHModel()
    model.beginModel()
    model.addSubModel(list(np.asarray(mesh.vertices, dtype=np.float64)), list(np.asarray(mesh.faces, dtype=np.int32)))
    model.endModel()
    centre = mesh.vertices.mean(axis=0)
    samples, _ = trimesh.sample.sample_surface(mesh, 800, seed=0)
    points = np.concatenate([mesh.vertices, samples])
    return _Body(
        name,
        entity,
        fcl.CollisionObject(model),
        centre,
        float(np.linalg.norm(mesh.vertices - centre, axis=1).max()),
        points,
    )


def _place(body: _Body) -> np.ndarray:
    pose = body.entity.pose
    body.obj.set_transformation(np.concatenate([pose.p, pose.q]))
    return pose.to_transformation_matrix()


def _touch(a: _Body, ma: np.ndarray, b: _Body, mb: np.ndarray) -> bool:
    ca, cb = ma[:3, :3] @ a.centre + ma[:3, 3], mb[:3, :3] @ b.centre + mb[:3, 3]
    if np.linalg.norm(ca - cb) > a.radius + b.radius:
        return False
    return bool(fcl.collide(a.obj, b.obj, fcl.CollisionRequest()).is_collision())


def _penetration(finger: _Body, mf: np.ndarray, food: _Body, mfood: np.ndarray) -> float:
    """How deep the food's visual surface reaches into the finger's (convex) visual hull, metres."""
    if finger.planes is None:
        hull = trimesh.Trimesh(finger.points).convex_hull
        finger.planes = (hull.face_normals, np.einsum("ij,ij->i", hull.face_normals, hull.triangles[:, 0]))
    normals, offsets = finger.planes
    world = food.points @ mfood[:3, :3].T + mfood[:3, 3]
    centre = mf[:3, :3] @ finger.centre + mf[:3, 3]
    near = np.linalg.norm(world - centre, axis=1) <= finger.radius
    if not near.any():
        return 0.0
    local = (world[near] - mf[:3, 3]) @ mf[:3, :3]
    depth = offsets[None, :] - local @ normals.T  # >= 0 on the inner side of every face
    inside = depth.min(axis=1)
    return float(max(0.0, inside.max()))


def _parse_values(plan: dict) -> tuple[dict[str, sapien.Pose], dict[str, sapien.Pose]]:  # type: ignore[type-arg]
    """Grasps (in the food's frame) and placements of each food, from plan.json's bound values."""
    grasps, places = {}, {}
    for action in plan["actions"]:
        name, rest = action.split("(", 1)
        if ";" not in rest:
            continue  # move(q0, q1*): no objects
        objects, values = rest.rstrip(")").split(";")
        food = objects.split(",")[0].strip()
        symbols = [v.strip() for v in values.split(",")]
        if name == "pick":
            g = plan["values"][symbols[2]]
            grasps[food] = sapien.Pose(g[:3], g[3:7])
        if name == "place" and symbols[0] in plan["values"]:
            p = plan["values"][symbols[0]]
            places[food] = sapien.Pose(p[:3], p[3:7])
    return grasps, places


def check_solution(folder: Path) -> Report:
    spec = SceneSpec.from_json((folder / "spec.json").read_text())
    plan = json.loads((folder / "plan.json").read_text())
    trajectory = json.loads((folder / "trajectory.json").read_text())
    built = build_scene(spec)
    robot = built.robot
    names = trajectory["joint_names"]
    order = [names.index(j.name) for j in robot.active_joints]
    limits = np.array([j.get_limits()[0] for j in robot.active_joints])
    links = {link.name: link for link in robot.links}
    robot_bodies = [b for b in (_body(n, link.entity) for n, link in links.items()) if b is not None]
    scene_bodies = [b for n, ents in built.segments.items() for e in ents if (b := _body(n, e)) is not None]
    foods = {b.name: b for b in scene_bodies if b.name in built.actors}
    gripper = links["gripper_link"]
    grasps, places = _parse_values(plan)
    report = Report()
    segments = trajectory["segments"]
    pulls = {i for i, s in enumerate(segments) if s.get("door")}
    held_before: str | None = None
    for index, segment in enumerate(segments):
        times = np.asarray(segment["times"], dtype=float)
        positions = np.asarray(segment["positions"], dtype=float)
        report.limit_violations += _limits(segment["kind"], times, positions, names, limits[np.argsort(order)])
        # The hand may touch the door it pulls while it closes on the handle, pulls and lets go; not while
        # it approaches or retreats with the fingers open. It presses a door it pushes on from the end of the
        # approach to the start of the retreat.
        near = {index - 1, index, index + 1} & pulls
        if segment["kind"] in ("close", "pull", "release"):
            near_pull = near
        elif segment["kind"] in ("approach", "push", "retreat"):
            near_pull = {i for i in near if segments[i]["kind"] == "push"}
        else:
            near_pull = set()
        pulled = {segments[i]["door"][0] + ":" + _door_name(built, segments[i]["door"]) for i in near_pull}
        held = segment["held"]
        # Let go: the food stays between the opening fingers, then rests where it settled (plan.json).
        if held_before and not held and segment["kind"] != "release" and held_before in places:
            built.actors[held_before].set_pose(places[held_before])
            held_before = None
        held_before = held or held_before
        ts = np.r_[np.arange(0.0, times[-1], STEP), times[-1]] if times[-1] > 0 else np.zeros(1)
        for t in ts:
            q = np.array([np.interp(t, times, positions[:, k]) for k in range(positions.shape[1])])
            robot.set_qpos(q[order])
            if segment.get("door_angles"):
                fridge, joint = segment["door"][0], segment["door"][1]
                art = built.articulations[fridge]
                qd = art.get_qpos()
                qd[[j.name for j in art.active_joints].index(joint)] = float(
                    np.interp(t, times, segment["door_angles"])
                )
                art.set_qpos(qd)
            if held:
                built.actors[held].set_pose(gripper.entity_pose * grasps[held].inv())
            report.samples += 1
            _check_sample(report, segment["kind"], held, pulled, robot_bodies, scene_bodies, foods)
    return report


def _door_name(built, door: list) -> str:  # type: ignore[no-untyped-def,type-arg]
    """The door ("door1") of a pull segment's fridge whose joint the pull moves, from the model's geometry."""
    fridge, joint = door[0], door[1]
    return next(d.name for d in object_geometry(built.spec.object(fridge)).doors if d.joint == joint)


def _check_sample(report, kind, held, pulled, robot_bodies, scene_bodies, foods) -> None:  # type: ignore[no-untyped-def]
    placed_robot = [(b, _place(b)) for b in robot_bodies]
    placed_scene = [(b, _place(b)) for b in scene_bodies]
    for rb, mr in placed_robot:
        for sb, ms in placed_scene:
            if sb.name in foods:
                continue  # food is measured by penetration below
            if rb.name in HAND and sb.name in pulled:
                if rb.name in FINGERS:  # the fingers close on the handle: how deep do they go?
                    depth = _penetration(rb, mr, sb, ms)
                    report.handle_penetration = max(report.handle_penetration, depth)
                    report.deepest[kind] = max(report.deepest.get(kind, 0.0), depth)
                continue  # the hand on the handle of the door it pulls
            if _touch(rb, mr, sb, ms):
                report.contacts.append(f"{kind}: {rb.name} touches {sb.name}")
    for rb, mr in placed_robot:
        for food, body in foods.items():
            mf = body.entity.pose.to_transformation_matrix()
            if rb.name in FINGERS:
                depth = _penetration(rb, mr, body, mf)
                report.finger_penetration = max(report.finger_penetration, depth)
                report.deepest[kind] = max(report.deepest.get(kind, 0.0), depth)
            elif _touch(rb, mr, body, mf):
                report.contacts.append(f"{kind}: {rb.name} touches {food}")
    if held and kind not in ("lift", "lower"):
        hb = foods[held]
        mh = hb.entity.pose.to_transformation_matrix()
        for sb, ms in placed_scene:
            if sb.name != held and _touch(hb, mh, sb, ms):
                report.contacts.append(f"{kind}: held {held} touches {sb.name}")


def _limits(kind: str, times: np.ndarray, positions: np.ndarray, names: list[str], limits: np.ndarray) -> list[str]:
    out = []
    for k, name in enumerate(names):
        lo, hi = limits[k]
        if math.isfinite(lo) and (positions[:, k].min() < lo - 1e-4 or positions[:, k].max() > hi + 1e-4):
            out.append(f"{kind}: {name} outside [{lo:.4f}, {hi:.4f}]")
    keep = np.r_[True, np.diff(times) > 1e-9]  # stored times are rounded: drop repeats
    times, positions = times[keep], positions[keep]
    if len(times) > 2:
        dt = np.diff(times)
        v = np.diff(positions, axis=0) / dt[:, None]  # a mean velocity: some instant had it
        # Second differences of evenly spaced samples equal the acceleration at some instant (for motions
        # whose acceleration is continuous); unevenly spaced triples prove nothing and are skipped.
        even = np.abs(dt[1:] - dt[:-1]) < 1e-3
        a = (positions[2:] - 2 * positions[1:-1] + positions[:-2])[even] / (dt[:-1][even] ** 2)[:, None]
        for k, name in enumerate(names):
            if np.abs(v[:, k]).max() > VELOCITY[k] * 1.01 + 1e-6:
                out.append(f"{kind}: {name} velocity {np.abs(v[:, k]).max():.3f} > {VELOCITY[k]}")
            if len(a) and np.abs(a[:, k]).max() > ACCELERATION[k] * 1.02 + 1e-3:
                out.append(f"{kind}: {name} acceleration {np.abs(a[:, k]).max():.3f} > {ACCELERATION[k]}")
    return out
