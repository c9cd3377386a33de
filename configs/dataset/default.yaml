# A general dataset: every combination of up to three fault kinds, on any planet.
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
