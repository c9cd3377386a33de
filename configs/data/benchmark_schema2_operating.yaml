# The schema-2 benchmark's data split by operating condition (experiment=
# benchmark_schema2_operating, the row "above the training speeds"): trained at 600 and
# 800 rpm input speed, checkpoints chosen at 1000 rpm, tested at 1200 rpm, every load.
defaults:
  - benchmark_schema2
  - _self_
split:
  by: operating
  test_above_rpm: 1100.0
  val_above_rpm: 900.0
