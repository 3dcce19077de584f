# Curriculum stage 2 (paper §4.7): heights across the training range of FACTS.md.
defaults:
  - stage_schema
  - _self_

name: random_height
object_height: [0.03, 0.14]
