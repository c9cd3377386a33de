# The dataset records (dataset.yaml) twice as long: 16384 samples at 5120 Hz (3.2 s), after
# the same 0.5 s of settling. For dataset=benchmark_long.
defaults:
  - dataset
  - _self_
duration: 3.2
