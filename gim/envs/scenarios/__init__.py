"""The multi-objective scenarios (and the static arena) as Gymnasium envs."""

from gim.envs.scenarios.resource_gathering import ResourceGatheringEnv
from gim.envs.scenarios.search_rescue import SearchRescueEnv
from gim.envs.scenarios.static_arena import ArenaEnv
from gim.envs.scenarios.treasure_search import TreasureSearchEnv

__all__ = ["ArenaEnv", "ResourceGatheringEnv", "SearchRescueEnv", "TreasureSearchEnv"]
