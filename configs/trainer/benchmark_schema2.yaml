# The schema-2 benchmark's training run: 40 epochs (about 7,000 training records under
# noise augmentation; the schema-1 recipe's 80 would not fit the benchmark's 2-core budget),
# checkpoints chosen on the validation loss at 0 dB, stopping after 12 epochs without one.
defaults:
  - default
  - _self_
max_epochs: 40
patience: 12
