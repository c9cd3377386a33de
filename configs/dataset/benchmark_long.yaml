# The benchmark's fault space and operating ranges with records twice as long (3.2 s)
# and half as many (5,000): about the same simulation time as the 10,000 of 1.6 s. Its
# records are the benchmark's first 5,000 cases (record i is a pure function of the seed
# and i, datasets/sampling.py), simulated for 3.2 s instead of 1.6 s:
#   python -m datasets.generate dataset=benchmark_long operating=range_benchmark \
#       signal=dataset_long
# An experiment on the record length (docs/benchmark/README.md, "Records of 3.2 s"), not
# the dataset the floors are reported on.
defaults:
  - benchmark
  - _self_
name: benchmark_long
n_records: 5000
