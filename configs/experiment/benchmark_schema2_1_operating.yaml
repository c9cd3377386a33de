# @package _global_
# The schema-2.1 benchmark's CNN on the split by operating condition.
defaults:
  - benchmark_schema2
  - override /data: benchmark_schema2_1_operating

hydra:
  run:
    dir: outputs/benchmark_schema2_1/train_operating
