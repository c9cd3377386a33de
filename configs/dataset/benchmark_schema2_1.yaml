# @package _global_
# The schema-2.1 benchmark's dataset (issue 38, docs/benchmark/DEFINITION_2_1.md):
# 10,000 schema-2.1 records of 3.2 s (at least 5 carrier revolutions at 600 rpm), seed
# 2026, 50 units at the iso_standard grade, each record's healthy reference and the
# default encoder, at 16 conditions, 600-1200 rpm x 100-500 N m
# (operating=range_benchmark_2_1).
#   python -m datasets.generate dataset=benchmark_schema2_1
# About twice schema 2.0's benchmark per record (3.2 s against 1.6 s), integrated by the
# IMEX step (issue 42: equal to RK4 on what a classifier reads, docs/SPEED.md; amended on
# 2026-12-25 before any record was read, docs/benchmark/DEFINITION_2_1.md).
defaults:
  - /dataset/default@dataset
  - override /operating: range_benchmark_2_1
  - _self_

dataset:
  name: benchmark_schema2_1
  n_records: 10000
  seed: 2026

signal:
  duration: 3.2
  integrator: imex
