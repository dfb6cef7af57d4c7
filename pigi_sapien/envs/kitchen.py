"""A kitchen task as a ManiSkill3 environment: the scene built from the same `SceneSpec` the planner uses.

`env.reset(seed=s)` samples the scene that `pigi render TASK --seed s` and `pigi plan TASK --seed s` use
(`realise`: the same layout, resampled until it settles) and `env.reset(options={"spec": spec})` rebuilds a
recorded one (a `SceneSpec`, its JSON text, or the path of a `spec.json`, e.g. a committed test problem's or
a `pigi plan` output's). The robot is mani-skill's Fetch (`agent.PlanFetch`); the fridges, tables and food
are loaded by the project's builder (`world.builder.add_objects`) into the environment's SAPIEN scene and
registered with mani-skill as actors and articulations, so state, segmentation and `get_state_dict` see
them. Doors swing free on their hinges (`builder.FREE`): a door moves when the hand pulls its handle.

`evaluate()` reports success from the simulator's state (`world.goal_state`): the goal literal holds.
Observations: mani-skill's (`obs_mode="state"`: the robot's joints, the gripper's pose, the goal food's
pose and the goal region's centre; `"rgb+segmentation"` adds the project's camera, whose segmentation ids
`segment_ids()` maps to object names).
"""

import gzip
import json
import math
from functools import lru_cache
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import sapien
import torch
from mani_skill.agents.robots.fetch import FETCH_WHEELS_COLLISION_BIT
from mani_skill.envs.sapien_env import BaseEnv
from mani_skill.sensors.camera import CameraConfig
from mani_skill.utils.structs import Actor, Articulation, Pose
from mani_skill.utils.structs.types import DefaultMaterialsConfig, SceneConfig, SimConfig

from pigi_sapien.config.registry import TASK_SETS
from pigi_sapien.config.task import load_task
from pigi_sapien.world.builder import (
    CONTACT_OFFSET,
    FREE,
    MATERIAL,
    SLEEP_THRESHOLD,
    SOLVER_POSITION_ITERATIONS,
    SOLVER_VELOCITY_ITERATIONS,
    BuiltScene,
    add_lights,
    add_objects,
    robot_qpos,
    to_sapien,
)
from pigi_sapien.world.camera import look_at
from pigi_sapien.world.goal_state import GoalState, goal_state
from pigi_sapien.world.realise import realise
from pigi_sapien.world.render_setup import configure_vulkan, render_device
from pigi_sapien.world.sampler import object_geometry
from pigi_sapien.world.spec import SceneSpec

SIM_FREQ = 240  # Hz: the planner's physics checks step at 1/240 s too
CONTROL_FREQ = 60  # Hz: a planned trajectory's targets are given at this rate (`execution`)


@lru_cache(maxsize=32)
def _sampled_spec(task: str, seed: int) -> str:
    """The settled spec of `task`'s seed, as `pigi render` samples it (JSON: immutable, cheap to cache)."""
    return realise(load_task(TASK_SETS[task].config), seed).spec.to_json()


def read_spec(value: object) -> SceneSpec:
    """A spec given to `reset(options={"spec": ...})`: a SceneSpec, its JSON text or dict, or a file
    (`spec.json`, or a dataset problem's `spec.json.gz`)."""
    if isinstance(value, SceneSpec):
        return value
    if isinstance(value, dict):
        return SceneSpec.from_json(json.dumps(value))
    if isinstance(value, Path) or (isinstance(value, str) and not value.lstrip().startswith("{")):
        path = Path(value)
        if not path.is_file():
            raise ValueError(f"options['spec']: no spec file at {path}")
        raw = path.read_bytes()
        value = (gzip.decompress(raw) if path.suffix == ".gz" else raw).decode()
    if isinstance(value, str):
        try:
            return SceneSpec.from_json(value)
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise ValueError(f"options['spec']: not a scene spec ({exc})") from None
    raise ValueError(f"options['spec'] must be a SceneSpec, its JSON or a spec.json path, not {type(value).__name__}")


class KitchenEnv(BaseEnv):  # type: ignore[misc]
    SUPPORTED_ROBOTS: ClassVar[list[str]] = ["pigi_fetch"]
    SUPPORTED_REWARD_MODES: ClassVar[list[str]] = ["sparse", "none"]

    def __init__(self, *args: Any, task: str, robot_uids: str = "pigi_fetch", **kwargs: Any) -> None:
        if task not in TASK_SETS:
            raise ValueError(f"unknown task {task!r}")
        configure_vulkan()
        self.task = task
        self.spec: SceneSpec | None = None
        self.built: BuiltScene | None = None
        self._loaded: tuple[object, ...] | None = None  # the objects the scene was built with
        kwargs.setdefault("render_backend", "gpu" if Path("/proc/driver/nvidia").exists() else "cpu")
        super().__init__(*args, robot_uids=robot_uids, **kwargs)

    # -- scene ------------------------------------------------------------------------------------------------

    _render_device: sapien.Device | None

    def _setup_scene(self) -> None:
        if self._render_device is not None:  # the device the project's own scenes render on (`realise`)
            self._render_device = render_device()
        super()._setup_scene()

    @property
    def _default_sim_config(self) -> SimConfig:
        # The planner's physics (`builder.planner_physics`), not mani-skill's defaults (a 2 cm contact offset,
        # 15 solver iterations, no restitution): the plan is executed in the physics it was checked in, and
        # the scenes `realise` samples in this process settle as they do in `pigi render`'s.
        scene = SceneConfig(
            contact_offset=CONTACT_OFFSET,
            solver_position_iterations=SOLVER_POSITION_ITERATIONS,
            solver_velocity_iterations=SOLVER_VELOCITY_ITERATIONS,
            sleep_threshold=SLEEP_THRESHOLD,
        )
        materials = DefaultMaterialsConfig(*MATERIAL)
        return SimConfig(
            sim_freq=SIM_FREQ, control_freq=CONTROL_FREQ, scene_config=scene, default_materials_config=materials
        )

    def reset(self, seed: int | list[int] | None = None, options: dict[str, Any] | None = None) -> Any:
        options = dict(options or {})
        given = options.pop("spec", None)
        if given is not None:
            spec = read_spec(given)
            if spec.task not in TASK_SETS or TASK_SETS[spec.task].base != TASK_SETS[self.task].base:
                raise ValueError(f"options['spec'] is a {spec.task!r} scene, not one of {self.task!r}'s task")
        else:
            if seed is None:  # as mani-skill does: the episode's seed drawn from the main generator
                seed = int(self._main_rng.randint(2**31))
            first = seed[0] if isinstance(seed, list) else seed
            spec = SceneSpec.from_json(_sampled_spec(self.task, int(first)))
        self.spec = spec
        identity = tuple((o.name, o.kind, o.model) for o in spec.objects)
        if identity != self._loaded:  # other models: a new SAPIEN scene (mani-skill's reconfiguration)
            options["reconfigure"] = True
        return super().reset(seed=seed, options=options)

    def _load_agent(self, options: dict[str, Any]) -> None:
        super()._load_agent(options, sapien.Pose())

    def _load_scene(self, options: dict[str, Any]) -> None:
        assert self.spec is not None
        sub = self.scene.sub_scenes[0]
        ground = sub.add_ground(0.0)
        # As mani-skill's scenes do: the wheels (fixed links; the base moves by its root joints) never touch
        # the floor, or they would drag on it.
        for shape in ground.find_component_by_type(sapien.physx.PhysxRigidStaticComponent).collision_shapes:
            groups = shape.get_collision_groups()
            groups[2] |= 1 << FETCH_WHEELS_COLLISION_BIT
            shape.set_collision_groups(groups)
        self.built = BuiltScene(self.spec, sub, self.agent.robot._objs[0])
        add_objects(self.built, FREE)
        idxs = torch.zeros(1, dtype=torch.int32)
        for name, entity in self.built.actors.items():
            entity.name = f"scene-0_{name}"  # mani-skill's naming: the sub-scene, then the object
            actor = Actor.create_from_entities([entity], self.scene, idxs, shared_name=name)
            actor.initial_pose = Pose.create(entity.pose)
            self.scene.actors[name] = actor
            self.scene.add_to_state_dict_registry(actor)
        for name, art in self.built.articulations.items():
            art.name = f"scene-0_{name}"
            for link in art.links:
                link.name = f"scene-0-{name}_{link.name}"
                if link.joint is not None:
                    link.joint.name = f"scene-0-{name}_{link.joint.name}"
            wrapped = Articulation.create_from_physx_articulations([art], self.scene, idxs)
            wrapped.initial_pose = Pose.create(art.root_pose)
            self.scene.articulations[name] = wrapped
            self.scene.add_to_state_dict_registry(wrapped)
        self._loaded = tuple((o.name, o.kind, o.model) for o in self.spec.objects)

    def _load_lighting(self, options: dict[str, Any]) -> None:
        add_lights(self.scene.sub_scenes[0])

    def _initialize_episode(self, env_idx: torch.Tensor, options: dict[str, Any]) -> None:
        """Everything where the spec puts it, at rest: the robot, the food, every door."""
        assert self.spec is not None and self.built is not None
        self.built.spec = self.spec  # the same objects; the goal and poses may differ
        robot = self.agent.robot
        names = [j.name for j in robot.get_active_joints()]
        robot.set_qpos(torch.tensor(robot_qpos(self.spec, names), dtype=torch.float32)[None])
        robot.set_qvel(torch.zeros(1, len(names)))
        for obj in self.spec.objects:
            if obj.name in self.built.actors:
                actor = self.scene.actors[obj.name]
                actor.set_pose(Pose.create(to_sapien(obj.pose)))
                actor.set_linear_velocity(torch.zeros(1, 3))
                actor.set_angular_velocity(torch.zeros(1, 3))
            elif obj.kind == "fridge":
                art = self.scene.articulations[obj.name]
                angles = dict(obj.doors)
                q = art.get_qpos()[0].clone()
                for door in object_geometry(obj).doors:
                    index = [j.name for j in art.get_active_joints()].index(door.joint)
                    q[index] = angles.get(door.name, door.closed)
                art.set_qpos(q[None])
                art.set_qvel(torch.zeros_like(q)[None])

    # -- sensors ----------------------------------------------------------------------------------------------

    def _camera(self, uid: str, scale: int = 1) -> CameraConfig:
        assert self.spec is not None
        c = self.spec.camera
        pose = look_at(np.array(c.eye), np.array(c.target))
        return CameraConfig(
            uid, pose, c.width * scale, c.height * scale, math.radians(c.fovy_deg), 0.05, 20.0, shader_pack="minimal"
        )

    @property
    def _default_sensor_configs(self) -> list[CameraConfig]:
        return [self._camera("scene")]

    @property
    def _default_human_render_camera_configs(self) -> CameraConfig:
        return self._camera("render")

    def segment_ids(self) -> dict[str, list[int]]:
        """Object name (a door: "fridge1:door1") -> the segmentation ids of its parts."""
        assert self.built is not None
        return self.built.segment_ids()

    # -- task -------------------------------------------------------------------------------------------------

    def goal_state(self) -> GoalState:
        assert self.built is not None and self.spec is not None
        return goal_state(self.built, self.spec.goal)

    def evaluate(self) -> dict[str, torch.Tensor]:
        holds = self.goal_state().holds
        return {"success": torch.tensor([holds]), "fail": torch.tensor([False])}

    def _get_obs_extra(self, info: dict[str, Any]) -> dict[str, torch.Tensor]:
        assert self.spec is not None
        food = self.scene.actors[self.spec.goal.object]
        return {
            "tcp_pose": self.agent.tcp.pose.raw_pose,
            "goal_food_pose": food.pose.raw_pose,
            "goal_region": torch.tensor(self._region_centre(), dtype=torch.float32)[None],
        }

    def _region_centre(self) -> np.ndarray:
        """The goal region's centre in the world (the gripper's when the goal is to hold the food)."""
        assert self.spec is not None
        goal = self.spec.goal
        if goal.target is None:
            return np.asarray(self.agent.tcp.pose.p[0])
        owner, _, region = goal.target.partition(":")
        obj = self.spec.object(owner)
        geometry = object_geometry(obj)
        if region:
            local = next(s for s in geometry.spaces if s.name == region).box.center
        else:
            top = geometry.surfaces[0]
            local = np.array([(top.lo[0] + top.hi[0]) / 2, (top.lo[1] + top.hi[1]) / 2, top.z])
        return np.asarray((to_sapien(obj.pose) * sapien.Pose(local)).p)

    def compute_dense_reward(self, obs: Any, action: torch.Tensor, info: dict[str, Any]) -> torch.Tensor:
        raise NotImplementedError("the kitchen tasks have sparse rewards only (success from evaluate())")
