# What training reads: dataset files (datasets.store layout), the split, what an input is.
# Inputs are served by datasets.torch_dataset.IASDataset (crop, windows, noise at an SNR,
# order domain, normalisation); the split by datasets.splits.split_records.
paths: [data/small.h5]       # one or more files, concatenated (global record ids)
split:
  by: record                 # record (stratified by class) | operating (test: fastest speeds)
  fractions: [0.7, 0.15, 0.15]   # train, val, test (of records, or of conditions)
  seed: ${seed}
  stratify: true
  test_above_rpm: null       # by=operating only: explicit speed thresholds [rpm]
  val_above_rpm: null
  folds: null                # by=unit only: deal the units into this many folds of test units
  fold: 0                    # the fold tested (0 <= fold < folds); the others train and validate
  train_units: null          # train on this many of the training split's units (a learning
                             # curve: benchmarks/learning_curve.py); null: all
  train_records: null        # then on this many of their records; null: all
length: null                 # crop each record to this many samples; null: the whole record
crop_train: random           # where training crops are taken: random | center (val/test: center)
window: null                 # cut into windows of this many samples (scores averaged per record)
hop: null                    # samples between window starts; null: window
normalize: standardize       # none | standardize | nominal (per input, on its own samples)
snr_db: null                 # training noise [dB], or [low, high]: drawn per record and epoch
                             # (new noise each epoch); null: clean
eval_snr_db: null            # validation and test noise [dB], fixed; null: clean
val_snr_db: null             # choose the checkpoint on trainer.monitor averaged over validation
                             # at each of these SNRs [dB] (null in the list: clean); null:
                             # at eval_snr_db alone
noise_seed: 0                # val and test noise use noise_seed + 1, + 2
noise_on: record             # what the SNRs are set on: record (each record's fluctuation
                             # power) | healthy (the healthy gearbox's at the record's
                             # condition, a sensor's floor: datasets.noise_floor) |
                             # reference (the record's stored healthy reference's: schema 2) |
                             # vibration (that true reference's power above the cut below:
                             # the gearbox's own vibration, the schema-2.1 benchmark's axis)
noise_cut_factor: 4.0        # noise_on=vibration: the cut, times gearbox.speed_control_bandwidth (>= 1)
measured: false              # true: the IAS the file's encoder measures (schema 2,
                             # datasets.measurement), not the true one
cache_measured: false        # true: keep each record's measured IAS in memory after its
                             # first epoch (8 bytes a sample, references too; about half
                             # an item's cost after it; the same items)
contribution_label: energy   # energy (each fault's energy share: schema 2's label) |
                             # coherence (the seed paper's share: schema 1's only one)
order_domain: false          # angle-resample to samples_per_rev per carrier revolution
samples_per_rev: 1024
scalars: []                  # read beside the signal, measured on the whole noisy record:
                             # mean_speed [rad/s], log_rms [log10 rad/s], load_torque [N m],
                             # log_rms_re_reference (log_rms less its stored reference's)
record_spectrum: null         # or {nfft: .., bins: .., floor_db: -60}: each input also carries
                             # its whole record's log spectrum, zero-padded to nfft samples
healthy_reference: false     # true or simulated (needs record_spectrum): beside it, the
                             # record's spectrum minus the healthy gearbox's at its operating
                             # condition, simulated from the data file's config
                             # (datasets.healthy_reference); stored: minus the record's own
                             # stored healthy reference's, measured as the record is (schema 2)
reference_channel: false     # true (with healthy_reference: stored): each input a pair, the
                             # record's window and its reference's at the same place, so that
                             # the time and crop-spectrum branches read the reference too
# +data.extra_train_paths=[FILE, ...] (none when absent): more records to train on, all but
# those of a unit the split validates or tests on and those at a speed or load outside the
# training split's range (datasets.splits.extra_training_records); the split itself is
# made on paths alone
# +data.reference_runs=K (with healthy_reference: stored; 1 when absent): the residual row
# against the averaged spectrum of K healthy runs of the record's unit at its condition
# (its own reference and those of the next records of that unit and condition)
batch_size: 32
num_workers: 0               # DataLoader workers (IASDataset is fork/spawn-safe)
