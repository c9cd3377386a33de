# @package _global_
# Every schema-2 addition off: the seed paper's ideal model (effects=ideal), every record
# on the nominal gearbox (units: 0), no healthy reference, no encoder. Its records are the
# schema-1 generator's, bit for bit (signals, conditions, faults, severities; the coherence
# label as labels/contributions_coherence): tests/datasets/test_schema2.py holds them equal.
#   python -m datasets.generate dataset=archive/schema1
defaults:
  - /dataset/default@dataset
  - override /effects: ideal
  - _self_

dataset:
  name: schema1
  units: 0
  reference: false
  encoder: null
  tolerances:
    grade: custom
    mesh_stiffness: 0.0
    support_stiffness: 0.0
    contact_stiffness: 0.0
    damping_ratio: 0.0
    clearance: 0.0
    mass: 0.0
    inertia: 0.0
    pin_error_radial: 0.0
    pin_error_tangential: 0.0
    eccentricity_sun: 0.0
    eccentricity_planet: 0.0
    eccentricity_ring: 0.0
    shaft_stiffness: 0.0
    speed_loop: 0.0
    planet_clearance: 0.0
    planet_contact_stiffness: 0.0

operating:
  load_torque: [20.0, 100.0]  # [N m], schema 2.0's and 1's range (schema 2.1: 100-500)
