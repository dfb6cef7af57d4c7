"""The refinement context: the SAPIEN scene, its planning mirror, and the robot's current state,
with snapshots so SAMPLE-PLAN can backtrack."""

from dataclasses import dataclass, field

import numpy as np
import sapien

from pigi_sapien.motion.collision_world import CollisionWorld
from pigi_sapien.motion.threads import single_threaded_blas
from pigi_sapien.world.builder import BuiltScene


@dataclass
class Held:
    food: str
    grasp_in_object: sapien.Pose


@dataclass
class Snapshot:
    actor_poses: dict[str, sapien.Pose]
    qpos: dict[str, np.ndarray]
    q: np.ndarray
    held: Held | None


@dataclass
class Context:
    built: BuiltScene
    world: CollisionWorld
    q: np.ndarray  # robot configuration, mplib order
    rng: np.random.Generator
    held: Held | None = None
    samples: int = 0  # samples drawn so far (the budget counts them)
    log: list[str] = field(default_factory=list)
    seed: int = 0  # SAMPLE-PLAN seeds each binding from this and where in which skeleton it is
    bind_seconds: dict[str, float] = field(default_factory=dict)  # binding time by action name (profiling)
    # The binders' robot-independent pre-checks (a shut compartment, the hand alone, the body at a sampled
    # base, a grasp's fit at the next place) before any IK; SAMPLE-PLAN sets it from `Budget.prechecks`.
    prechecks: bool = True

    @staticmethod
    def create(built: BuiltScene, seed: int) -> "Context":
        single_threaded_blas()
        world = CollisionWorld(built)
        q = world.from_sapien(built.robot.get_qpos())
        return Context(built, world, q, np.random.default_rng(seed), seed=seed)

    def snapshot(self) -> Snapshot:
        return Snapshot(
            {n: a.pose for n, a in self.built.actors.items()},
            {n: a.get_qpos().copy() for n, a in self.built.articulations.items()},
            self.q.copy(),
            self.held,
        )

    def restore(self, snap: Snapshot) -> None:
        for name, pose in snap.actor_poses.items():
            # Only the held food is kinematic (it follows the gripper); everything else obeys physics.
            body = self.built.actors[name].find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
            body.set_kinematic(snap.held is not None and snap.held.food == name)
            self.set_actor_pose(name, pose)
        for name, q in snap.qpos.items():
            self.set_articulation(name, q)
        self.q = snap.q.copy()
        if self.world.held is not None:
            self.world.detach()
        self.held = snap.held
        if snap.held is not None:
            self.world.attach(snap.held.food, snap.held.grasp_in_object)
        self.world.sync()

    def set_actor_pose(self, name: str, pose: sapien.Pose) -> None:
        actor = self.built.actors[name]
        actor.set_pose(pose)
        body = actor.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
        if not body.kinematic:
            body.set_linear_velocity([0.0, 0.0, 0.0])
            body.set_angular_velocity([0.0, 0.0, 0.0])

    def set_articulation(self, name: str, q: np.ndarray) -> None:
        art = self.built.articulations[name]
        art.set_qpos(q)
        art.set_qvel(np.zeros(len(q)))
        for joint, target in zip(art.active_joints, q, strict=True):
            joint.set_drive_target(float(target))

    def set_robot(self, q: np.ndarray) -> None:
        """Move the simulated robot (kinematically, drives holding the new configuration)."""
        qs = self.world.to_sapien(q)
        self.built.robot.set_qpos(qs)
        self.built.robot.set_qvel(np.zeros(len(qs)))
        for joint, target in zip(self.built.robot.active_joints, qs, strict=True):
            joint.set_drive_target(float(target))
