# @package _global_
# The schema-2 benchmark's dataset (issue 28), on schema 2.0 (dataset=archive/schema2_0,
# its records as published): 10,000 records of 1.6 s with the default
# variability (effects=realistic; 50 units drawn from the tolerances), each record's
# healthy reference (its unit at its condition, randomness of its own) and the default
# encoder, at the benchmark's 16 operating conditions (this file also selects
# operating=range_benchmark: 600-1200 rpm x 20-100 N m, so that a split by operating
# condition can test above the training speeds).
#   python -m datasets.generate dataset=benchmark_schema2
# About 3.7 simulations a record: 1.6 h on 2 cores (docs/SPEED.md, batched integration).
defaults:
  - /dataset/archive/schema2_0
  - override /operating: range_benchmark
  - _self_

dataset:
  name: benchmark_schema2
  n_records: 10000
  seed: 2026
