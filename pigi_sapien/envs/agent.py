"""The robot in the ManiSkill3 environments: mani-skill's own Fetch agent with one more control mode.

`PlanFetch` is `mani_skill.agents.robots.fetch.Fetch` (its URDF, materials, sensors, keyframes and every
control mode it ships) plus `EXECUTION_MODE`, the mode a planned trajectory is executed in: absolute joint
position and velocity targets for every joint group of `FETCH` (base, torso, arm), the head held, and the
gripper driven by mani-skill's mimic controller, so the fingers close by their drive until the food stops
them. The planner's base moves are holonomic (x, y and yaw together), so the base is driven by joint
targets on the three root joints, as mani-skill drives holonomic bases (`PDBaseVelController`); Fetch's own
base controller drives forward and turns only (`pigi execute` reports how far a plan moves sideways).
"""

from typing import Any

from mani_skill.agents.controllers import (
    PDJointPosControllerConfig,
    PDJointPosMimicControllerConfig,
    PDJointPosVelControllerConfig,
)
from mani_skill.agents.registration import register_agent
from mani_skill.agents.robots.fetch import Fetch

from pigi_sapien.robot.model import FETCH

EXECUTION_MODE = "whole_body_pd_joint_pos_vel"
# Drive gains (stiffness N/m or N m/rad, damping per m/s or rad/s, force limit). The arm's and the gripper's
# are mani-skill's Fetch's; the base carries the whole robot and the torso lifts the arm, so they are
# stiffer. mani-skill switches gravity off on the robot's links (`balance_passive_force`), so the drives
# track the plan and nothing sags.
BASE_GAINS = (1e5, 1e4, 1e5)
TORSO_GAINS = (1e5, 1e4, 1e4)
HEAD_GAINS = (1e5, 1e5, 1e5)
# How far (metres) below 0 a finger target may go: an executed grasp drives the fingers past the planned
# closing value (`ExecutionSettings.squeeze`), so that the drive presses the pads into what they hold.
SQUEEZE_RANGE = 0.05


@register_agent()
class PlanFetch(Fetch):  # type: ignore[misc]
    uid = "pigi_fetch"

    @property
    def _controller_configs(self) -> dict[str, Any]:
        configs: dict[str, Any] = dict(super()._controller_configs)

        def pos_vel(group: str, gains: tuple[float, float, float]) -> PDJointPosVelControllerConfig:
            stiffness, damping, force = gains
            return PDJointPosVelControllerConfig(
                list(FETCH.group(group)),
                None,
                None,
                stiffness,
                damping,
                force,
                normalize_action=False,
                vel_lower=-10.0,
                vel_upper=10.0,
            )

        configs[EXECUTION_MODE] = dict(
            base=pos_vel("base", BASE_GAINS),
            torso=pos_vel("torso", TORSO_GAINS),
            arm=pos_vel("arm", (self.arm_stiffness, self.arm_damping, self.arm_force_limit)),
            head=PDJointPosControllerConfig(list(FETCH.group("head")), None, None, *HEAD_GAINS, normalize_action=False),
            gripper=PDJointPosMimicControllerConfig(
                list(FETCH.group("gripper")),
                -SQUEEZE_RANGE,
                FETCH.gripper.opening,
                self.gripper_stiffness,
                self.gripper_damping,
                self.gripper_force_limit,
                normalize_action=False,
                mimic={FETCH.group("gripper")[1]: {"joint": FETCH.group("gripper")[0]}},
            ),
        )
        return configs
