# The dataset of the CNN-against-baselines benchmark (issue: 5,000 records at least).
#   python -m datasets.generate dataset=benchmark operating=range_benchmark
# About 2.8 simulations a record (contribution labels): 32 min on 2 cores with nothing
# else running (2026-12-15; 71 min on 2026-12-14 beside other work).
defaults:
  - default
  - _self_
name: benchmark
n_records: 5000
seed: 2026
