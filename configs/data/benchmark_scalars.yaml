# The benchmark's data with the whole record's log spectrum (benchmark_spectrum.yaml) and,
# beside the features, the numbers standardising the input takes away: the record's mean
# speed [rad/s] and the log10 RMS of its fluctuation, both measured on the noisy record,
# and the load [N m] (datasets.torch_dataset.record_scalars). Inner-race waviness mostly
# rescales lines the healthy bearing already makes, whose level follows the load and speed
# (docs/benchmark/README.md, "The load, the speed and the level"). make bench-diagnosis.
defaults:
  - benchmark_spectrum
  - _self_
scalars: [mean_speed, log_rms, load_torque]
