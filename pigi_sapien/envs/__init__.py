"""The kitchen tasks as ManiSkill3 environments (`import pigi_sapien.envs` registers them; `ENV_IDS`)."""

from pigi_sapien.envs import agent as agent  # registers the "pigi_fetch" agent
from pigi_sapien.envs.registry import ENV_IDS, env_id

__all__ = ["ENV_IDS", "env_id"]
