# What the schema-2.1 benchmark's methods read (docs/benchmark/DEFINITION_2_1.md): the
# schema-2 benchmark's inputs on dataset=benchmark_schema2_1's records, the SNR set on the
# healthy gearbox's vibration (noise_on: vibration, above 4 x the speed loop's bandwidth),
# the split by unit in 5 folds of disjoint test units (data.split.fold=0..4). The whole
# record's spectrum over 16384 samples, 1024 bins: orders 0-64 as schema 2.0's 8192 / 512
# read them, at half the step, since a 3.2 s record at 1200 rpm holds 10,315 angle samples.
defaults:
  - benchmark_schema2
  - _self_
paths: [data/benchmark_schema2_1.h5]
noise_on: vibration
noise_cut_factor: 4.0
split:
  by: unit
  fractions: [0.7, 0.1, 0.2]   # with folds, train : val = 7 : 1 of the other folds' units
  folds: 5
  fold: 0
record_spectrum:
  nfft: 16384
  bins: 1024
  floor_db: -60.0
