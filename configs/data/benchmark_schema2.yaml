# What the schema-2 benchmark's network reads (experiment=benchmark_schema2; the records of
# configs/dataset/benchmark_schema2). The schema-1 recipe's inputs (data=benchmark_reference:
# order domain, 2560-angle-sample crops, the whole record's log spectrum, the scalars),
# read as the benchmark of record defines them (docs/benchmark/README.md):
# - measured: the IAS the unit's encoder measures (datasets.measurement), not the true one;
# - noise_on: reference: the SNR is set on the unit's healthy run at the record's condition
#   (a sensor's floor, which a fault does not raise), drawn per record and epoch;
# - healthy_reference: stored: the spectrum's second row is the record's against its own
#   unit's healthy run (the file's references), measured and noised as the record is;
# - split by unit: no gearbox on two sides; the label, each fault's energy share.
defaults:
  - benchmark_reference
  - _self_
paths: [data/benchmark_schema2.h5]
split:
  by: unit
measured: true
cache_measured: true         # 1.3 GB for the 10,000 records: half an item's cost
noise_on: reference
healthy_reference: stored
contribution_label: energy
