# a floor: a uniformly random skill of the library at every decision (not the paper's)
defaults:
  - random_skills_schema
  - _self_

name: random_skills
label: random skills
role: floor
target: gim.morl.methods.random_skills:RandomSkills
