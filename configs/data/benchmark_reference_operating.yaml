# benchmark_reference.yaml on the split by operating condition (benchmark_scalars_operating):
# the healthy reference at the test split's speeds is simulated, not read from any record.
defaults:
  - benchmark_scalars_operating
  - _self_
healthy_reference: true
