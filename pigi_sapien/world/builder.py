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
from pigi_sapien.robot.fetch import ARM_JOINTS, BASE_JOINTS, fetch_files
from pigi_sapien.world.render_setup import init_renderer
from pigi_sapien.world.spec import ObjectSpec, Pose, SceneSpec

log = logging.getLogger(__name__)
TIMESTEP = 1 / 240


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


def load_robot(scene: sapien.Scene, spec: SceneSpec) -> sapien.physx.PhysxArticulation:
    loader = scene.create_urdf_loader()
    loader.fix_root_link = True
    robot = loader.load(str(fetch_files(prepare=False).urdf))
    robot.set_name("fetch")
    names = [j.name for j in robot.active_joints]
    q = np.zeros(len(names))
    values = dict(zip(BASE_JOINTS, spec.robot.base, strict=True)) | dict(zip(ARM_JOINTS, spec.robot.arm, strict=True))
    values["torso_lift_joint"] = spec.robot.torso
    for i, n in enumerate(names):
        q[i] = values.get(n, 0.0)
    robot.set_qpos(q)
    for joint, target in zip(robot.active_joints, q, strict=True):
        joint.set_drive_properties(stiffness=1e5, damping=1e4)
        joint.set_drive_target(target)
    return robot


def build_scene(spec: SceneSpec) -> BuiltScene:
    """Create the scene (no stepping); `physics.settle` checks it."""
    init_renderer()
    scene = sapien.Scene()
    scene.set_timestep(TIMESTEP)
    scene.add_ground(0.0)
    scene.set_ambient_light([0.45, 0.45, 0.45])
    scene.add_directional_light([0.3, 0.6, -1.0], [0.9, 0.9, 0.9], shadow=False)
    scene.add_point_light([0, -1.5, 2.5], [1.2, 1.2, 1.2])
    built = BuiltScene(spec, scene, load_robot(scene, spec))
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
                # Doors stay where they are left: a stiff drive holds the sampled angle.
                joint.set_drive_properties(stiffness=200.0, damping=20.0)
                joint.set_drive_target(target)
        built.segments[obj.name] = [link.entity for name, link in links.items() if name not in door_links]
    return built
