"""An independent check of a written solution, as a user would run one: it reads `spec.json`,
`plan.json` and `trajectory.json`, replays the trajectory in a fresh SAPIEN scene every 20 ms (SAPIEN's
own forward kinematics), and tests the robot against every scene body with FCL on the VISUAL triangle
meshes, not the planner's convex collision pieces. It shares no code with the planner's checks.

Reported: robot-scene contacts (the hand may touch only the door it pulls, between closing on its handle
and letting go;
held food may touch its supports only while lifted or lowered), the deepest finger penetration into
any food's visual mesh, the deepest self-contact between robot links that can meet (every pair neither one
joint apart nor rigidly joined, from SAPIEN's articulation, not the planner's SRDF), and joint position,
velocity and acceleration limits from finite differences of the stored samples.
"""

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sapien
import trimesh
from mplib.pymp.collision_detection import fcl

from pigi_sapien.execution.plan_folder import holds_of
from pigi_sapien.motion.timing import ACCELERATION, VELOCITY
from pigi_sapien.world.builder import build_scene
from pigi_sapien.world.sampler import object_geometry
from pigi_sapien.world.spec import SceneSpec

STEP = 0.02  # seconds between replayed configurations
HAND = ("wrist_roll_link", "gripper_link", "l_gripper_finger_link", "r_gripper_finger_link")
FINGERS = ("l_gripper_finger_link", "r_gripper_finger_link")
SELF_TOLERANCE = 0.001  # metres: self-contact deeper than this is reported (issue 32's bar)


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
    self_penetration: float = 0.0  # metres: the deepest one robot link reaches into another it can meet
    self_contacts: list[str] = field(default_factory=list)  # pairs deeper than SELF_TOLERANCE, with depth
    samples: int = 0


def _visual_mesh(entity: sapien.Entity) -> trimesh.Trimesh | None:
    body = entity.find_component_by_type(sapien.render.RenderBodyComponent)
    if body is None:
        return None
    meshes = []
    for shape in body.render_shapes:
        local = shape.local_pose.to_transformation_matrix()
        scale = _vertex_scale(shape)
        for part in shape.parts:
            v = np.asarray(part.vertices, dtype=float) * scale
            meshes.append(
                trimesh.Trimesh(v @ local[:3, :3].T + local[:3, 3], np.asarray(part.triangles), process=False)
            )
    return trimesh.util.concatenate(meshes) if meshes else None


def _vertex_scale(shape: sapien.render.RenderShape) -> np.ndarray:
    """What a render shape's part vertices are multiplied by to give metres in its frame: a mesh's or a
    plane's scale; SAPIEN's primitives keep a unit shape (a box's corners at +-1, a sphere of radius 1, a
    cylinder of radius and half length 1 along x) and their size apart; a capsule's vertices are in metres."""
    if isinstance(shape, sapien.render.RenderShapeBox):
        return np.asarray(shape.half_size, dtype=float)
    if isinstance(shape, sapien.render.RenderShapeSphere):
        return np.full(3, float(shape.radius))
    if isinstance(shape, sapien.render.RenderShapeCylinder):
        return np.array([shape.half_length, shape.radius, shape.radius], dtype=float)
    if isinstance(shape, sapien.render.RenderShapeCapsule):
        return np.ones(3)
    return np.asarray(shape.scale, dtype=float)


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


def _self_pairs(robot: sapien.physx.PhysxArticulation, bodies: list[_Body]) -> list[tuple[_Body, _Body]]:
    """Every pair of the robot's links that can meet, from SAPIEN's articulation and the visual meshes, not
    from the planner's SRDF: not one joint apart (a link and the nearest link with a visual mesh above it);
    not joined by fixed and sliding joints alone (rigid, or guided parts made to slide against each other:
    the torso in its housing, the bellows into the base, the two fingers); and not touching in every one of
    100 seeded random configurations (meshes that overlap by design)."""
    by_name = {link.name: link for link in robot.links}
    visual = {b.name for b in bodies}

    def chain(name: str) -> list[str]:  # the link and its ancestors, the link first
        out = [name]
        while (parent := by_name[out[-1]].get_parent()) is not None:
            out.append(parent.name)
        return out

    def geometric_parent(name: str) -> str | None:
        return next((n for n in chain(name)[1:] if n in visual), None)

    def guided(a: str, b: str) -> bool:  # only fixed and sliding joints between them
        up_a, up_b = chain(a), chain(b)
        common = next(n for n in up_a if n in up_b)
        path = up_a[: up_a.index(common)] + up_b[: up_b.index(common)]  # links whose joint lies between
        return all(by_name[n].joint.type in ("fixed", "prismatic") for n in path)

    candidates = [
        (a, b)
        for i, a in enumerate(bodies)
        for b in bodies[i + 1 :]
        if geometric_parent(a.name) != b.name and geometric_parent(b.name) != a.name and not guided(a.name, b.name)
    ]
    saved = robot.get_qpos()
    limits = np.array([j.get_limits()[0] for j in robot.active_joints])
    lower, upper = np.clip(limits[:, 0], -math.pi, math.pi), np.clip(limits[:, 1], -math.pi, math.pi)
    always = set(range(len(candidates)))
    rng = np.random.default_rng(0)
    for _ in range(100):
        robot.set_qpos(rng.uniform(lower, upper))
        placed = {b.name: _place(b) for b in bodies}
        always = {k for k in always if _touch(*_placed_pair(candidates[k], placed))}
        if not always:
            break
    robot.set_qpos(saved)
    return [pair for k, pair in enumerate(candidates) if k not in always]


def _placed_pair(
    pair: tuple[_Body, _Body], placed: dict[str, np.ndarray]
) -> tuple[_Body, np.ndarray, _Body, np.ndarray]:
    return pair[0], placed[pair[0].name], pair[1], placed[pair[1].name]


def _hull_depth(a: _Body, ma: np.ndarray, b: _Body, mb: np.ndarray) -> float:
    """How deep b's visual surface reaches into a's convex visual hull, metres (0 when it does not)."""
    if a.planes is None:
        hull = trimesh.Trimesh(a.points).convex_hull
        a.planes = (hull.face_normals, np.einsum("ij,ij->i", hull.face_normals, hull.triangles[:, 0]))
    normals, offsets = a.planes
    world = b.points @ mb[:3, :3].T + mb[:3, 3]
    centre = ma[:3, :3] @ a.centre + ma[:3, 3]
    near = np.linalg.norm(world - centre, axis=1) <= a.radius
    if not near.any():
        return 0.0
    local = (world[near] - ma[:3, 3]) @ ma[:3, :3]
    depth = offsets[None, :] - local @ normals.T  # >= 0 on the inner side of every face
    return float(max(0.0, depth.min(axis=1).max()))


def _check_self(report: Report, kind: str, bodies: list[_Body], pairs: list[tuple[_Body, _Body]]) -> None:
    """Robot link against robot link, for the pairs that can meet and whose visual meshes touch: the deeper
    of each one's surface in the other's convex hull (a hull can overstate the depth into a hollow link)."""
    placed = {b.name: _place(b) for b in bodies}
    for a, b in pairs:
        ma, mb = placed[a.name], placed[b.name]
        if not _touch(a, ma, b, mb):
            continue
        depth = max(_hull_depth(a, ma, b, mb), _hull_depth(b, mb, a, ma))
        report.self_penetration = max(report.self_penetration, depth)
        if depth > SELF_TOLERANCE:
            report.self_contacts.append(f"{kind}: {a.name} {1000 * depth:.1f} mm into {b.name}")


def _place(body: _Body) -> np.ndarray:
    pose = body.entity.pose
    body.obj.set_transformation(np.concatenate([pose.p, pose.q]))
    return pose.to_transformation_matrix()


def _touch(a: _Body, ma: np.ndarray, b: _Body, mb: np.ndarray) -> bool:
    ca, cb = ma[:3, :3] @ a.centre + ma[:3, 3], mb[:3, :3] @ b.centre + mb[:3, 3]
    if np.linalg.norm(ca - cb) > a.radius + b.radius:
        return False
    return bool(fcl.collide(a.obj, b.obj, fcl.CollisionRequest()).is_collision())


Poses = dict[str, list[sapien.Pose]]


def _parse_values(plan: dict) -> tuple[Poses, dict[str, list[sapien.Pose | None]]]:  # type: ignore[type-arg]
    """Grasps (in the food's frame) and placements of each food in the plan's order (a food picked twice is
    held by two grasps), from plan.json's bound values (`execution.plan_folder.holds_of`)."""
    grasps: Poses = {}
    places: dict[str, list[sapien.Pose | None]] = {}
    for hold in holds_of(tuple(plan["actions"]), plan["values"]):
        grasps.setdefault(hold.food, []).append(hold.grasp)
        places.setdefault(hold.food, []).append(hold.placement)  # None: the food stays as let go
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
    self_pairs = _self_pairs(robot, robot_bodies)
    gripper = links["gripper_link"]
    grasps, places = _parse_values(plan)
    report = Report()
    segments = trajectory["segments"]
    pulls = {i for i, s in enumerate(segments) if s.get("door")}
    held_before: str | None = None
    grasp = sapien.Pose()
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
        if held_before and not held and segment["kind"] != "release":
            placed = places[held_before].pop(0) if places.get(held_before) else None
            if placed is not None:
                built.actors[held_before].set_pose(placed)
            held_before = None
        if held and held != held_before:
            grasp = grasps[held].pop(0)  # a new hold: the next pick's grasp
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
                built.actors[held].set_pose(gripper.entity_pose * grasp.inv())
            report.samples += 1
            _check_sample(report, segment["kind"], held, pulled, robot_bodies, scene_bodies, foods)
            _check_self(report, segment["kind"], robot_bodies, self_pairs)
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
                    depth = _hull_depth(rb, mr, sb, ms)
                    report.handle_penetration = max(report.handle_penetration, depth)
                    report.deepest[kind] = max(report.deepest.get(kind, 0.0), depth)
                continue  # the hand on the handle of the door it pulls
            if _touch(rb, mr, sb, ms):
                report.contacts.append(f"{kind}: {rb.name} touches {sb.name}")
    for rb, mr in placed_robot:
        for food, body in foods.items():
            mf = body.entity.pose.to_transformation_matrix()
            if rb.name in FINGERS:
                depth = _hull_depth(rb, mr, body, mf)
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
