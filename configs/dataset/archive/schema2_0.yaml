# @package _global_
# Schema 2.0's dataset: its effects (effects=realistic_2_0) and its tolerances (the
# fields' numbers, no grade, no per-unit shaft, speed-loop or per-planet spreads). Its
# records are schema 2.0's generator's, bit for bit (tests/datasets/test_schema2_1.py),
# and its config's fingerprint theirs, so a schema-2.0 file is reused and resumed by it.
#   python -m datasets.generate dataset=archive/schema2_0
defaults:
  - /dataset/default@dataset
  - override /effects: realistic_2_0
  - _self_

dataset:
  name: schema2_0
  tolerances:
    grade: custom
    shaft_stiffness: 0.0
    speed_loop: 0.0
    planet_clearance: 0.0
    planet_contact_stiffness: 0.0

operating:
  load_torque: [20.0, 100.0]  # [N m], schema 2.0's and 1's range (schema 2.1: 100-500)
