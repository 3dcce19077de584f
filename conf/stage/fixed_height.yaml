# Curriculum stage 1 (paper §4.7): one cylinder height.
defaults:
  - stage_schema
  - _self_

name: fixed_height
object_height: [0.08, 0.08]
