"""The robot object (`robot.model.FETCH`) against mani-skill's own Fetch agent, an independent description."""

import math

import numpy as np
import pytest

from pigi_sapien.robot.model import FETCH, GROUPS


@pytest.fixture(scope="module")
def fetch_agent():  # type: ignore[no-untyped-def]
    """mani-skill's Fetch agent, loaded in mani-skill's empty environment (CPU simulation, no rendering)."""
    import gymnasium as gym
    import mani_skill.envs  # noqa: F401  (registers Empty-v1)

    env = gym.make("Empty-v1", robot_uids="fetch", sim_backend="physx_cpu", render_backend="none")
    env.reset(seed=0)
    yield env.unwrapped.agent  # type: ignore[attr-defined]
    env.close()


def test_the_joint_groups_are_mani_skills(fetch_agent) -> None:  # type: ignore[no-untyped-def]
    assert [g for g, _ in FETCH.groups] == list(GROUPS)
    assert list(FETCH.group("arm")) == fetch_agent.arm_joint_names
    assert list(FETCH.group("gripper")) == fetch_agent.gripper_joint_names
    assert list(FETCH.group("base")) == fetch_agent.base_joint_names
    # mani-skill's "body" is the head and the torso together.
    assert set(FETCH.joints("head", "torso")) == set(fetch_agent.body_joint_names)
    assert FETCH.end_effector == fetch_agent.ee_link_name
    active = [j.name for j in fetch_agent.robot.get_active_joints()]
    assert sorted(FETCH.joints()) == sorted(active)


def test_the_limits_are_mani_skills(fetch_agent) -> None:  # type: ignore[no-untyped-def]
    limits = FETCH.limits()
    theirs = fetch_agent.robot.get_qlimits()[0].numpy()
    for joint, (lower, upper) in zip([j.name for j in fetch_agent.robot.get_active_joints()], theirs, strict=True):
        ours = limits[joint]
        assert ours[0] == pytest.approx(lower, abs=1e-5) or (math.isinf(ours[0]) and math.isinf(lower)), joint
        assert ours[1] == pytest.approx(upper, abs=1e-5) or (math.isinf(ours[1]) and math.isinf(upper)), joint
    for finger in FETCH.group("gripper"):
        assert limits[finger][1] == pytest.approx(FETCH.gripper.opening)


def test_the_links_named_are_the_robots(fetch_agent) -> None:  # type: ignore[no-untyped-def]
    links = set(fetch_agent.robot.links_map)
    named = {
        FETCH.end_effector,
        *FETCH.hand_links,
        *FETCH.holding_links,
        *FETCH.mobile_base_links,
        *FETCH.body_links,
        *FETCH.gripper.finger_links,
    }
    assert named <= links, named - links
    assert set(FETCH.hand_links) <= FETCH.holding_links
    assert {j for j, _ in FETCH.sweep_radii} <= set(FETCH.joints())


def test_keyframes_are_within_the_limits() -> None:
    limits = FETCH.limits()
    for frame in FETCH.keyframes:
        for joint, value in frame.qpos:
            assert joint in limits, (frame.name, joint)
            assert limits[joint][0] <= value <= limits[joint][1], (frame.name, joint, value)
    tucked = FETCH.keyframe("tucked").values(FETCH.group("arm"))
    assert len(tucked) == 7 and np.any(np.asarray(tucked) != 0)


def test_unknown_groups_and_keyframes_are_named_in_the_error() -> None:
    with pytest.raises(KeyError, match="the groups: base, torso, arm, gripper, head"):
        FETCH.group("legs")
    with pytest.raises(KeyError, match="tucked"):
        FETCH.keyframe("dance")
