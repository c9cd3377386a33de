# @package _global_
# The recipe of record (experiment=benchmark_v3) on the split by operating condition:
# trained at 600-800 rpm, its checkpoint chosen at 1000 rpm, tested at 1200 rpm; the more
# records' at the training speeds only (datasets.splits.extra_training_records). Its
# speed-invariant levels (data.scalars=[log_rms_re_reference,load_torque]) were not
# adopted: 0.585 against the reference's 0.596 at 1000 rpm (docs/TRAINING.md).
defaults:
  - benchmark_schema2_1_operating

data:
  extra_train_paths: [data/benchmark_schema2_1_more.h5]

hydra:
  run:
    dir: outputs/benchmark_v3/train_operating
