defaults:
  - arena_schema
  - _self_

name: arena
