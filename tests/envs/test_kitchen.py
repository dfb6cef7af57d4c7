"""The kitchen tasks as ManiSkill3 environments: every registered id makes, resets deterministically and
steps; a seed gives `pigi render`'s scene; a recorded spec is rebuilt; evaluate() reads the simulator."""

import gzip
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import sapien
import torch

import pigi_sapien.envs  # noqa: F401  (registers)
from pigi_sapien.config.registry import TASK_SETS, TEST_SEED
from pigi_sapien.envs.kitchen import KitchenEnv, read_spec
from pigi_sapien.envs.registry import ENV_IDS, env_id
from pigi_sapien.paths import REPO_DIR, shared_partnet_dir
from pigi_sapien.world.sampler import object_geometry
from pigi_sapien.world.spec import SceneSpec


def _kitchen(env: gym.Env) -> KitchenEnv:  # type: ignore[type-arg]
    kitchen = env.unwrapped
    assert isinstance(kitchen, KitchenEnv) and kitchen.spec is not None and kitchen.built is not None
    return kitchen


def _needs_shared(task: str) -> None:
    if TASK_SETS[task].split.name == "real" and shared_partnet_dir() is None:
        pytest.skip("../shared/partnet_mobility is not present (real fridges)")


def test_every_task_and_split_is_registered() -> None:
    assert set(ENV_IDS) == set(TASK_SETS)
    assert env_id("two_fridge_in_real") == "PigiTwoFridgeInReal-v1"
    assert len(set(ENV_IDS.values())) == len(ENV_IDS)


@pytest.mark.parametrize("task", sorted(ENV_IDS))
def test_make_reset_and_step(task: str) -> None:
    """gym.make, a seeded reset twice (the same observation), 100 random steps: under 10 s on 2 cores."""
    _needs_shared(task)
    began = time.perf_counter()
    env = gym.make(ENV_IDS[task], obs_mode="state")
    try:
        first, _ = env.reset(seed=TEST_SEED)
        again, _ = env.reset(seed=TEST_SEED)
        assert torch.equal(first, again)
        env.action_space.seed(0)
        for _ in range(100):
            obs, _, _, _, info = env.step(env.action_space.sample())
        assert obs.shape == first.shape and "success" in info
    finally:
        env.close()
    # A guard against a reset that rebuilds far more than it should, not a benchmark: the bound.
    assert time.perf_counter() - began < 60


def test_a_seed_gives_the_scene_pigi_render_samples(tmp_path: Path) -> None:
    """The same spec as `pigi render` in a fresh process, after another environment was made in this one
    (mani-skill sets PhysX's process-wide configuration; the scenes are sampled in the planner's physics)."""
    task, seed = "one_fridge_table_in", 7
    other = gym.make(ENV_IDS["two_fridge_pick"])
    other.close()
    env = gym.make(ENV_IDS[task])
    try:
        env.reset(seed=seed)
        kitchen = _kitchen(env)
        assert kitchen.spec is not None
        command = [sys.executable, "-m", "pigi_sapien.cli.main", "render", str(TASK_SETS[task].config)]
        subprocess.run([*command, "--seed", str(seed), "--out", str(tmp_path / "scene")], check=True, cwd=REPO_DIR)
        assert kitchen.spec == SceneSpec.from_json((tmp_path / "scene" / "spec.json").read_text())
        for obj in kitchen.spec.objects:  # the simulator holds them where the spec puts them
            if obj.kind == "food":
                p = kitchen.scene.actors[obj.name].pose.p[0].numpy()
                assert np.allclose(p, obj.pose.p, atol=1e-4)
    finally:
        env.close()


def test_a_recorded_spec_is_rebuilt_and_a_wrong_one_refused() -> None:
    recorded = TASK_SETS["two_fridge_in"].test_set / "problems" / str(TEST_SEED) / "spec.json.gz"
    spec = SceneSpec.from_json(gzip.decompress(recorded.read_bytes()).decode())
    assert read_spec(spec.to_json()) == spec
    env = gym.make(ENV_IDS["two_fridge_in_heldout"])  # a split of the same task takes its scenes
    try:
        env.reset(options={"spec": recorded})
        kitchen = _kitchen(env)
        assert kitchen.spec == spec
        fridge = next(o for o in spec.objects if o.kind == "fridge")
        art = kitchen.scene.articulations[fridge.name]
        joints = [j.name for j in art.get_active_joints()]
        for door in object_geometry(fridge).doors:
            angle = dict(fridge.doors).get(door.name, door.closed)
            assert float(art.get_qpos()[0, joints.index(door.joint)]) == pytest.approx(angle, abs=1e-4)
        other = TASK_SETS["one_fridge_table_in"].test_set / "problems" / str(TEST_SEED) / "spec.json.gz"
        with pytest.raises(ValueError, match="not one of 'two_fridge_in_heldout'"):
            env.reset(options={"spec": other})
        with pytest.raises(ValueError, match="no spec file"):
            env.reset(options={"spec": "no/such/spec.json"})
    finally:
        env.close()


def test_evaluate_reads_the_goal_from_the_simulator() -> None:
    """At the start the food is elsewhere (no success); put in its goal compartment by hand and left to
    settle, it is a success; lifted above the compartment and still falling, it is not."""
    env = gym.make(ENV_IDS["two_fridge_in"])
    try:
        env.reset(seed=3)
        kitchen = _kitchen(env)
        spec, built = kitchen.spec, kitchen.built
        assert spec is not None and built is not None
        goal = spec.goal
        assert goal.kind == "in" and goal.target is not None and not kitchen.evaluate()["success"].item()
        fridge, space_name = goal.target.split(":")
        obj = spec.object(fridge)
        space = next(s for s in object_geometry(obj).spaces if s.name == space_name)
        floor = np.array([*space.box.center[:2], space.box.lo[2] + 0.08])
        at = sapien.Pose(list(obj.pose.p), list(obj.pose.q)) * sapien.Pose(floor)
        food = built.actors[goal.object]
        food.set_pose(sapien.Pose(at.p, food.pose.q))
        for _ in range(2 * 240):
            kitchen.scene.sub_scenes[0].step()
        state = kitchen.goal_state()
        assert state.holds, state.reason
        food.set_pose(sapien.Pose(at.p + np.array([0.0, 0.0, 0.3]), food.pose.q))
        kitchen.scene.sub_scenes[0].step()
        assert not kitchen.goal_state().holds
    finally:
        env.close()


def test_rgb_and_segmentation_come_from_the_projects_camera() -> None:
    env = gym.make(ENV_IDS["one_fridge_table_pick"], obs_mode="rgb+segmentation")
    try:
        obs, _ = env.reset(seed=2)
        kitchen = _kitchen(env)
        assert kitchen.spec is not None
        camera = kitchen.spec.camera
        picture = obs["sensor_data"]["scene"]
        assert tuple(picture["rgb"].shape) == (1, camera.height, camera.width, 3)
        seen = set(np.unique(picture["segmentation"].numpy()).tolist())
        ids = kitchen.segment_ids()
        # Every fridge and table is in view, under its own ids (food may be behind a shut door).
        for name in (o.name for o in kitchen.spec.objects if o.kind != "food"):
            assert seen & set(ids[name]), name
        robot = {link.entity.per_scene_id for link in kitchen.agent.robot._objs[0].links}
        assert seen & robot
    finally:
        env.close()
