# @package _global_
# The schema-2 benchmark's CNN (make bench-diagnosis): the schema-1 recipe of record's
# network (model=wdcnn_welch, F1-best thresholds tuned on validation) on schema-2 records
# read as the benchmark defines them (data=benchmark_schema2: the encoder's IAS, noise at
# the unit's healthy floor, each record against its own healthy run, split by unit).
#   python train.py experiment=benchmark_schema2            # seed 0
#   python train.py experiment=benchmark_schema2 seed=1 \
#       hydra.run.dir=outputs/benchmark_schema2/train_seed1  # the second seed
# `seed` sets the split and the initialisation together.
defaults:
  - override /data: benchmark_schema2
  - override /model: wdcnn_welch
  - override /trainer: benchmark_schema2

model:
  tune_thresholds: true

hydra:
  run:
    dir: outputs/benchmark_schema2/train
