# A general dataset: every combination of up to three fault kinds, on any planet, each
# record on one of `units` gearboxes drawn from `tolerances` (docs/DATASET.md).
name: default
n_records: 1000
seed: 0
output: data/${dataset.name}.h5
overwrite: false
contributions: true          # simulate each fault alone and the healthy gearbox too
coherence_nperseg: 1024
coherence_band: [0.0, 1000.0]  # [Hz] averaged over by sim.analysis.fault_contributions
max_retries: 2
reuse: []                    # finished files of this config with other n_records: copied, not simulated
faults:
  kinds: [distributed_inner, distributed_outer, distributed_ball,
          localized_inner, localized_outer, localized_ball]
  n_faults_weights: [1.0, 2.0, 2.0, 1.0]   # P(0 faults = healthy) : P(1) : P(2) : P(3)
  kind_weights: null                        # null: every kind equally likely
  planets: null                             # null: any planet
  same_bearing: false                       # true: all of a record's faults on one bearing
  # exclude: pairs of kinds never drawn together (e.g. [[distributed_inner, localized_inner]]);
  # left out of this file so that existing datasets keep their fingerprint: add it with +
  presets: []
severity:
  waviness_order: [6, 12]
  waviness_amplitude: [0.5e-6, 3.0e-6]      # [m]
  spall_width: [0.5e-3, 2.0e-3]             # [m]
  spall_depth: [10.0e-6, 40.0e-6]           # [m]
  spall_position_deg: [-30.0, 30.0]         # from the load-zone centre
  spall_edge_fraction: 0.2
# Schema 2: units, the healthy reference, the measurement chain (docs/DATASET.md).
units: 50                    # distinct gearboxes, drawn from the tolerances; 0: every record the nominal one
reference: true              # simulate and store each record's healthy reference (its unit, its condition)
# Unit-to-unit variation (datasets/units.py). Provisional magnitudes, to be tuned once their
# effect on the IAS is measured. Relative spreads: each parameter uniform within
# +-spread of its nominal value (0 <= spread < 1).
tolerances:
  grade: iso_standard        # a named manufacturing grade (docs/MODEL.md, "Manufacturing
  #                          # tolerance grades"): iso_standard (IT6, ISO 1328 class 6,
  #                          # group N; schema 2.1's), iso_fine (IT5, class 5, group N),
  #                          # schema2_0 (the numbers below) or custom (the fields below,
  #                          # schema 2.0's). A named one replaces pin_error_*,
  #                          # eccentricity_* and clearance (and, under group N,
  #                          # planet_clearance).
  mesh_stiffness: 0.05       # sun and ring mean mesh stiffnesses
  support_stiffness: 0.10    # sun, ring, carrier radial supports; ring torsional support
  contact_stiffness: 0.10    # the planet bearings' Hertzian K
  damping_ratio: 0.20        # mesh, support, shaft, fit and resonator damping ratios
  clearance: 0.20            # the planet bearings' radial clearance
  mass: 0.02                 # sun, planet, ring, carrier and race masses
  inertia: 0.02              # sun, planet, ring and carrier inertias
  # Absolute [m] (0 to 1e-4): pin errors uniform within +-value per planet;
  # eccentricities of magnitude uniform in [0, value] at a uniform phase.
  pin_error_radial: 1.0e-6
  pin_error_tangential: 1.0e-6
  eccentricity_sun: 1.0e-6
  eccentricity_planet: 1.0e-6
  eccentricity_ring: 1.0e-6
  # Added after schema 2.0, drawn after its draws: at 0 the units are schema 2.0's.
  shaft_stiffness: 0.10      # the coupling's and the output shaft's torsional stiffnesses
  speed_loop: 0.10           # the speed loop's bandwidth (its gains follow it)
  planet_clearance: 0.0      # each planet bearing's own clearance about the unit's (group N: drawn)
  planet_contact_stiffness: 0.05  # each planet bearing's own Hertzian K about the unit's
# The measurement chain (sim.encoder.Encoder's fields, docs/ENCODER.md; null: none, the
# loader serves the true IAS). The file stores the true IAS; the loader measures it with
# this encoder, the unit's line errors and the record's encoder seed. Encoder.typical():
encoder:
  lines: 2048                # lines per revolution, on the carrier
  clock_hz: 5.0e+7           # counter clock [Hz]; at least 10 periods per line interval at the top speed
  line_error_rms_deg: 1.4e-4 # each line's position error [deg] rms (0.5 arcsec), drawn once per unit
  eccentricity: 2.0e-4       # mounting eccentricity, a fraction of the reading radius
  eccentricity_phase_deg: 0.0
  jitter_rms: 5.0e-9         # pulse timing jitter [s] rms, drawn per record (records/encoder_seed)
  output: time               # time: the IAS at the record's samples; angle: one estimate per line
