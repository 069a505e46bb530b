defaults:
  - random_skills_schema
  - _self_

name: random_skills
