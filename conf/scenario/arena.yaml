defaults:
  - arena_schema
  - _self_

name: arena
target: gim.envs.scenarios.static_arena:StaticArena   # the Scenario class (its id, objectives, drawing)
