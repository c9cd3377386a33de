# @package _global_
# The schema-2.1 benchmark's reference row (docs/benchmark/DEFINITION_2_1.md): schema 2.0's
# CNN recipe (experiment=benchmark_schema2) retrained on dataset=benchmark_schema2_1's
# records, read as data=benchmark_schema2_1 defines; one run a fold (data.split.fold=0..4).
defaults:
  - benchmark_schema2
  - override /data: benchmark_schema2_1

hydra:
  run:
    dir: outputs/benchmark_schema2_1/train_fold${data.split.fold}
