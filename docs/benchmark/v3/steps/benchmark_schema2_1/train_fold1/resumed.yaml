data:
  paths:
  - data/benchmark_schema2_1.h5
  split:
    by: unit
    fractions:
    - 0.7
    - 0.1
    - 0.2
    seed: 0
    stratify: true
    test_above_rpm: null
    val_above_rpm: null
    folds: 5
    fold: 1
    train_units: null
    train_records: null
  length: 2560
  crop_train: random
  window: null
  hop: null
  normalize: standardize
  snr_db:
  - -10.0
  - 40.0
  eval_snr_db: 0.0
  val_snr_db: null
  noise_seed: 0
  noise_on: vibration
  noise_cut_factor: 4.0
  measured: true
  cache_measured: true
  contribution_label: energy
  order_domain: true
  samples_per_rev: 1024
  scalars:
  - mean_speed
  - log_rms
  - load_torque
  record_spectrum:
    nfft: 16384
    bins: 1024
    floor_db: -60.0
  healthy_reference: stored
  reference_channel: false
  batch_size: 64
  num_workers: 0
model:
  name: wdcnn_welch
  net:
    first_kernel: 64
    first_stride: 8
    channels:
    - 32
    - 64
    - 128
    - 128
    - 128
    - 128
    kernel_size: 3
    pool: 2
    hidden: 128
    dropout: 0.1
    spectrum_bins: 512
    spectrum_floor_db: -60.0
    spectrum_channels:
    - 16
    - 32
    - 32
    spectrum_segment: 2048
    spectrum_hop: 256
  contribution_weight: 1.0
  threshold: 0.5
  tune_thresholds: true
optimizer:
  name: adamw
  lr: 0.001
  weight_decay: 0.0001
  betas:
  - 0.9
  - 0.999
  momentum: null
  scheduler: cosine
trainer:
  max_epochs: 40
  patience: 6
  min_delta: 0.0
  monitor: val_loss
  device: auto
  amp: true
  deterministic: true
  num_threads: 1
  grad_clip: null
  progress: false
  resume: outputs/benchmark_schema2_1/train_fold1
seed: 0
