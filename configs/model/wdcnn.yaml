# WDCNN-style 1D-CNN (models/learned/cnn1d.py): a wide first kernel, batch norm, max pooling,
# global average pooling, a presence head (sigmoid per kind) and a contribution head
# (softmax over the kinds present). Inputs must be at least WDCNN.min_length() samples:
# 512 with these settings.
name: wdcnn
net:
  first_kernel: 64           # WDCNN: 64 samples, stride 16
  first_stride: 16
  channels: [16, 32, 64, 64, 64]
  kernel_size: 3
  pool: 2
  hidden: 100
  dropout: 0.1
# loss = BCE(presence) + contribution_weight * MSE(contributions of the kinds present)
contribution_weight: 1.0
# a kind is judged present when its sigmoid score exceeds this
threshold: 0.5
# true: per kind, the F1-best threshold on the validation split instead (written into
# best.pt, so the benchmark's diagnoser uses it too)
tune_thresholds: false
