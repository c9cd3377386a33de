# @package _global_
# The schema-2 benchmark's CNN split by operating condition (the row "above the training
# speeds"): trained at 600 and 800 rpm, checkpoint chosen at 1000 rpm, tested at 1200 rpm.
#   python train.py experiment=benchmark_schema2_operating
defaults:
  - benchmark_schema2
  - override /data: benchmark_schema2_operating

hydra:
  run:
    dir: outputs/benchmark_schema2/train_operating
