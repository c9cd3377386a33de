# wdcnn_wide plus a spectral branch (models/learned/cnn1d.py): the log power spectrum of the input
# window, bins 1-512 (orders 0.5-256 with 1024 angle samples per revolution and 2048-sample
# inputs), floored at -60 dB re the window's power, three 5-bin convolutions and a flatten
# that keeps each bin's order. For the narrow lines of race waviness, which the wide first
# kernel's broad bands blur (docs/benchmark/NOTEBOOK.md).
defaults:
  - wdcnn_wide
  - _self_
name: wdcnn_spectral
net:
  spectrum_bins: 512
  spectrum_floor_db: -60.0
  spectrum_channels: [16, 32, 32]
