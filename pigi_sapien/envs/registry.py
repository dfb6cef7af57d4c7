"""Every task and split of `config.registry.TASK_SETS` as a registered ManiSkill3 environment.

    import gymnasium as gym
    import pigi_sapien.envs  # registers them
    env = gym.make("PigiOneFridgeTableIn-v1", obs_mode="state")   # one_fridge_table_in
    obs, info = env.reset(seed=100000)   # the scene of `pigi render tasks/one_fridge_table_in.yaml --seed 100000`

Ids follow mani-skill's naming (`PickCube-v1`): "Pigi" and the task's name in CamelCase (`ENV_IDS`).
"""

from mani_skill.utils.registration import register_env

from pigi_sapien.config.registry import TASK_SETS
from pigi_sapien.envs.kitchen import KitchenEnv

# Steps of 1/CONTROL_FREQ s an episode may last: the longest planned trajectories take about 3 minutes.
MAX_EPISODE_STEPS = 15_000


def env_id(task: str) -> str:
    """`two_fridge_in_real` -> `PigiTwoFridgeInReal-v1`."""
    return "Pigi" + "".join(word.capitalize() for word in task.split("_")) + "-v1"


ENV_IDS: dict[str, str] = {task: env_id(task) for task in TASK_SETS}

for _task, _uid in ENV_IDS.items():
    register_env(_uid, max_episode_steps=MAX_EPISODE_STEPS, task=_task)(KitchenEnv)
