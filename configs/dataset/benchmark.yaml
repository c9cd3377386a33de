# The dataset of the CNN-against-baselines benchmark (issue: 5,000 records at least; 10,000
# since 2026-12-15, when the network's validation loss stood at twice its training loss).
#   python -m datasets.generate dataset=benchmark operating=range_benchmark
# About 2.8 simulations a record (contribution labels): 64 min on 2 cores with nothing
# else running. Record i is the same record at any n_records (datasets/sampling.py), so a
# finished file of this config with fewer records is copied, not simulated, with
#   dataset.reuse=[data/benchmark_5k.h5]
# (the first 5,000, the benchmark of 2026-12-14/15: 32 min to add the other 5,000).
defaults:
  - default
  - _self_
name: benchmark
n_records: 10000
seed: 2026
