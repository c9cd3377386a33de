# @package data
# Archived (schema 1): kept so that docs/benchmark/NOTEBOOK.md's runs can be repeated,
# as data=archive/benchmark_spectrum.
# The benchmark's data (benchmark.yaml) with each input's whole-record log spectrum beside
# it (datasets.features.record_log_spectrum): the order-domain record, Hann-windowed
# over its own 2.5 to 5 revolutions and zero-padded to 8192 angle samples (8 revolutions),
# so bin k stands at order k / 8; bins 1-512 reach order 64, above the race wavinesses'
# lines (orders 4-22, experiments/fault_lines.py). The network reads it through a branch of
# its own (models/learned/cnn1d.py, record_spectrum_bins). The trunk and the Welch branch still read
# 2560-sample crops in training and whole records in the benchmark (--cnn-whole).
defaults:
  - /data/archive/benchmark@_here_
  - _self_
record_spectrum:
  nfft: 8192
  bins: 512
  floor_db: -60.0
