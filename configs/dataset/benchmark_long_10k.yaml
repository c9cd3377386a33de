# The record-length experiment at the benchmark's size: its 10,000 cases recorded for 3.2 s
# (twice the simulation time of dataset=benchmark). The first 5,000 are benchmark_long's
# (record i is a pure function of the seed and i), so they are copied:
#   python -m datasets.generate dataset=benchmark_long_10k operating=range_benchmark \
#       signal=dataset_long dataset.reuse=[data/benchmark_long.h5]
# An experiment (docs/benchmark/README.md, "10,000 records of 3.2 s"), not the dataset the
# floors are reported on.
defaults:
  - benchmark_long
  - _self_
name: benchmark_long_10k
n_records: 10000
