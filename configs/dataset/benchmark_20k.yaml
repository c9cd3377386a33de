# The benchmark dataset at twice the size (20,000 records): a point on the learning curve
# of the CNN (5,000 -> 10,000 records raised exact match at 0 dB from 0.68 to 0.76).
# Record i is record i of configs/dataset/benchmark.yaml, so the first 10,000 are copied:
#   python -m datasets.generate dataset=benchmark_20k operating=range_benchmark \
#       dataset.reuse=[data/benchmark.h5]
# 63 min on 2 cores for the other 10,000 (2026-12-15, 2.8 simulations a record).
defaults:
  - benchmark
  - _self_
name: benchmark_20k
n_records: 20000
