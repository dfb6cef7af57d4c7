"""Building a SAPIEN scene from a `SceneSpec`: articulated fridges, tables, food and the Fetch robot."""

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sapien

from pigi_sapien.assets.catalog import CatalogEntry, entry_geometry, find_entry, load_model, resolve_root
from pigi_sapien.assets.convex import simulation_urdf
from pigi_sapien.assets.geometry import rigid_group
from pigi_sapien.assets.urdf import parse_urdf
from pigi_sapien.robot.fetch import fetch_files
from pigi_sapien.robot.model import FETCH
from pigi_sapien.world.render_setup import init_renderer
from pigi_sapien.world.spec import ObjectSpec, Pose, SceneSpec

log = logging.getLogger(__name__)
TIMESTEP = 1 / 240
# The physics every scene is stepped with: SAPIEN's defaults (shape contact offset, solver iterations, the
# default material's friction and restitution). PhysX keeps them process-wide and mani-skill sets its own
# when it builds an environment, so `planner_physics` sets them again before each scene is made; the
# environments (`envs.kitchen`) use the same values, so an executed plan steps the physics it was checked in.
CONTACT_OFFSET = 0.01  # metres
SOLVER_POSITION_ITERATIONS = 10
SOLVER_VELOCITY_ITERATIONS = 1
SLEEP_THRESHOLD = 0.005
MATERIAL = (0.3, 0.3, 0.1)  # static friction, dynamic friction, restitution


def planner_physics() -> None:
    sapien.physx.set_shape_config(contact_offset=CONTACT_OFFSET, rest_offset=0.0)
    sapien.physx.set_body_config(
        solver_position_iterations=SOLVER_POSITION_ITERATIONS,
        solver_velocity_iterations=SOLVER_VELOCITY_ITERATIONS,
        sleep_threshold=SLEEP_THRESHOLD,
    )
    sapien.physx.set_scene_config()  # SAPIEN's: gravity, bounce threshold, PCM, TGS, no CCD
    sapien.physx.set_default_material(*MATERIAL)


def to_sapien(pose: Pose) -> sapien.Pose:
    return sapien.Pose(p=list(pose.p), q=list(pose.q))


@dataclass
class BuiltScene:
    spec: SceneSpec
    scene: sapien.Scene
    robot: sapien.physx.PhysxArticulation
    articulations: dict[str, sapien.physx.PhysxArticulation] = field(default_factory=dict)
    actors: dict[str, sapien.Entity] = field(default_factory=dict)  # dynamic single bodies (food)
    segments: dict[str, list[sapien.Entity]] = field(default_factory=dict)  # object name -> its entities

    def segment_ids(self) -> dict[str, list[int]]:
        return {name: [e.per_scene_id for e in entities] for name, entities in self.segments.items()}


def _entry(obj: ObjectSpec) -> CatalogEntry:
    return find_entry(resolve_root(obj.model.root), obj.model.key)


def _load_articulation(
    scene: sapien.Scene, path: Path, scale: float, fixed: bool, own_id: int = 0
) -> sapien.physx.PhysxArticulation:
    loader = scene.create_urdf_loader()
    loader.fix_root_link = fixed
    loader.scale = scale
    if not path.with_suffix(".srdf").is_file():
        return loader.load(str(path))
    # The loader reads the SRDF beside the URDF into shared ignore bits (collision group 2), which PhysX
    # honours only between shapes of one id (group 3): give this articulation's links an id of their own,
    # or its bits would match those of other objects loaded with an SRDF (the robot's).
    (builder,), _, _ = loader.parse(str(path))
    for link in builder.link_builders:
        link.collision_groups[3] = own_id
    return builder.build()


def _build_rigid(scene: sapien.Scene, urdf_path: Path, scale: float, name: str) -> sapien.Entity:
    """A model without movable joints as one dynamic actor (its fixed links merged)."""
    urdf = parse_urdf(urdf_path)
    poses = urdf.link_poses()
    builder = scene.create_actor_builder()
    for link in urdf.links:
        t = poses[link.name]
        for kind, geometries in (("visual", link.visuals), ("collision", link.collisions)):
            for g in geometries:
                m = t @ g.origin.matrix()
                pose = sapien.Pose(p=m[:3, 3] * scale, q=_quat(m[:3, :3]))
                path = str(urdf_path.parent / g.filename)
                if kind == "visual":
                    builder.add_visual_from_file(path, pose=pose, scale=[scale * s for s in g.scale])
                else:
                    builder.add_convex_collision_from_file(path, pose=pose, scale=[scale] * 3, density=400)
    builder.set_name(name)
    return builder.build()


def _quat(r: np.ndarray) -> list[float]:
    from transforms3d.quaternions import mat2quat

    return [float(v) for v in mat2quat(r)]


def robot_qpos(spec: SceneSpec, joint_names: list[str]) -> np.ndarray:
    """The spec's robot configuration in the order of `joint_names` (joints the spec does not set at 0:
    the fingers shut, the head level)."""
    values = dict(zip(FETCH.group("base"), spec.robot.base, strict=True)) | dict(
        zip(FETCH.group("arm"), spec.robot.arm, strict=True)
    )
    values[FETCH.group("torso")[0]] = spec.robot.torso
    return np.array([values.get(n, 0.0) for n in joint_names])


def robot_links(robot: sapien.physx.PhysxArticulation) -> dict[str, sapien.physx.PhysxArticulationLinkComponent]:
    """The robot's links by their URDF names (mani-skill prefixes every link's name with its sub-scene and
    the robot's name: the prefix all the names share is dropped)."""
    names = [link.name for link in robot.links]
    prefix = names[0]
    for name in names[1:]:
        while not name.startswith(prefix):
            prefix = prefix[:-1]
    prefix = prefix[: prefix.rfind("_") + 1]  # whole words only
    return {link.name[len(prefix) :]: link for link in robot.links}


def load_robot(scene: sapien.Scene, spec: SceneSpec) -> sapien.physx.PhysxArticulation:
    loader = scene.create_urdf_loader()
    loader.fix_root_link = True
    robot = loader.load(str(fetch_files(prepare=False).urdf))
    robot.set_name("fetch")
    q = robot_qpos(spec, [j.name for j in robot.active_joints])
    robot.set_qpos(q)
    for joint, target in zip(robot.active_joints, q, strict=True):
        joint.set_drive_properties(stiffness=1e5, damping=1e4)
        joint.set_drive_target(target)
    return robot


@dataclass(frozen=True)
class DoorDrive:
    """How a door's hinge is driven. The planner's scenes hold each door at its angle with a stiff drive
    (`HELD`: doors stay exactly where they are left); an executed plan's doors swing free and only
    damping and friction keep them where the hand leaves them (`FREE`)."""

    stiffness: float
    damping: float
    # PhysX's joint friction coefficient; None keeps the model's (a PartNet-Mobility URDF may give one). PhysX
    # scales it by the load on the joint, so on a heavy door even 0.05 holds against a hand's pull: free
    # doors have none, and damping alone stops them.
    friction: float | None = None


HELD = DoorDrive(stiffness=200.0, damping=20.0)
FREE = DoorDrive(stiffness=0.0, damping=2.0, friction=0.0)


def add_lights(scene: sapien.Scene) -> None:
    """The lights every scene is rendered under (those of the pictures the models were trained on)."""
    scene.set_ambient_light([0.45, 0.45, 0.45])
    scene.add_directional_light([0.3, 0.6, -1.0], [0.9, 0.9, 0.9], shadow=False)
    scene.add_point_light([0, -1.5, 2.5], [1.2, 1.2, 1.2])


def build_scene(spec: SceneSpec) -> BuiltScene:
    """Create the scene (no stepping); `physics.settle` checks it."""
    init_renderer()
    planner_physics()
    scene = sapien.Scene()
    scene.set_timestep(TIMESTEP)
    scene.add_ground(0.0)
    add_lights(scene)
    built = BuiltScene(spec, scene, load_robot(scene, spec))
    add_objects(built, HELD)
    return built


def add_objects(built: BuiltScene, doors: DoorDrive) -> None:
    """Load the spec's fridges, tables and food into `built.scene` at their poses, doors at their angles."""
    spec, scene = built.spec, built.scene
    for index, obj in enumerate(spec.objects):
        entry = _entry(obj)
        geometry = entry_geometry(entry)
        model = load_model(entry.path)
        urdf_path = simulation_urdf(
            model, geometry.body_links, geometry.scale, dict(geometry.door_normals), geometry.seams
        )
        movable = any(j.movable for j in model.urdf.joints)
        if obj.kind == "food" or (not movable and obj.kind not in ("table", "fridge")):
            actor = _build_rigid(scene, urdf_path, geometry.scale, obj.name)
            actor.set_pose(to_sapien(obj.pose))
            built.actors[obj.name] = actor
            built.segments[obj.name] = [actor]
            continue
        art = _load_articulation(scene, urdf_path, geometry.scale, fixed=True, own_id=1 + index)
        art.set_name(obj.name)
        art.set_root_pose(to_sapien(obj.pose))
        built.articulations[obj.name] = art
        links = {link.name: link for link in art.links}
        door_links: set[str] = set()
        if obj.kind == "fridge":
            values = dict(obj.doors)
            qpos = np.zeros(len(art.active_joints))
            for door in geometry.doors:
                group = rigid_group(model, door.link)
                door_links |= set(group)
                built.segments[f"{obj.name}:{door.name}"] = [links[g].entity for g in group]
                index = [j.name for j in art.active_joints].index(door.joint)
                qpos[index] = values.get(door.name, door.closed)
            art.set_qpos(qpos)
            for joint, target in zip(art.active_joints, qpos, strict=True):
                joint.set_drive_properties(stiffness=doors.stiffness, damping=doors.damping)
                joint.set_drive_target(target)
                if doors.friction is not None:
                    joint.set_friction(doors.friction)
        built.segments[obj.name] = [link.entity for name, link in links.items() if name not in door_links]
