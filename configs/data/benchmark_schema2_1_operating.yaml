# The schema-2.1 benchmark's split by operating condition (docs/benchmark/DEFINITION_2_1.md):
# what data=benchmark_schema2_1 reads, trained at 600-800 rpm, checkpoint and thresholds
# chosen at 1000 rpm, tested at 1200 rpm, as schema 2.0's.
defaults:
  - benchmark_schema2_1
  - _self_
split:
  by: operating
  folds: null
  fold: 0
  test_above_rpm: 1100.0
  val_above_rpm: 900.0
