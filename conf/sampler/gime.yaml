defaults:
  - gime_schema
  - _self_

name: gime
