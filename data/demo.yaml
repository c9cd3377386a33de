gearbox:
  z_sun: 17
  z_planet: 37
  z_ring: 91
  n_planets: 3
  module: 0.005
  pressure_angle_deg: 20.0
  mass_sun: 20.29
  mass_planet: 3.91
  mass_ring: 59.88
  mass_carrier: 57.31
  inertia_sun: 0.02704957
  inertia_planet: 0.02236833
  inertia_ring: 3.85384579
  inertia_carrier: 0.77691024
  base_diameter_sun: 0.07988
  base_diameter_planet: 0.17384
  base_diameter_ring: 0.42756
  support_stiffness_sun: 10000000.0
  support_stiffness_ring: 1000000000.0
  support_stiffness_carrier: 195000000.0
  torsional_stiffness_ring: 45701888.4
  planet_bearing_stiffness: 58000000.0
  mesh_stiffness_sun: 500000000.0
  mesh_stiffness_ring: 500000000.0
  time_varying_mesh: true
  mesh_harmonics: 7
  sun_ring_phase: 0.0
  mesh_damping_ratio: 0.07
  support_damping_ratio: 0.03
  inertia_motor: 0.05
  coupling_stiffness: 200000.0
  inertia_load: 0.5
  output_shaft_stiffness: 500000.0
  shaft_damping_ratio: 0.03
  speed_control_bandwidth: 5.0
  speed_control_damping: 1.0
bearing:
  n_balls: 7
  ball_diameter: 0.0115
  pitch_diameter: 0.0435
  contact_angle_deg: 0.0
  contact_stiffness: 10500000000.0
  clearance: 5.0e-06
  mass_inner_race: 0.08
  mass_outer_race: 0.1
  pin_stiffness: 500000000.0
  fit_stiffness: 500000000.0
  fit_damping_ratio: 0.03
  race_damping: 200.0
  sprung_mass: 0.02
  resonance_frequency: 3000.0
  resonance_damping_ratio: 0.05
operating:
  input_speed_rpm:
  - 600.0
  - 1200.0
  load_torque:
  - 20.0
  - 100.0
  levels: 4
signal:
  fs: 5120.0
  duration: 1.6
  settle_time: 0.5
  max_step: 2.0e-05
  channels:
  - carrier_ias
dataset:
  name: demo
  n_records: 240
  seed: 0
  output: data/demo.h5
  overwrite: true
  contributions: true
  coherence_nperseg: 1024
  coherence_band:
  - 0.0
  - 1000.0
  max_retries: 2
  reuse: []
  faults:
    kinds:
    - distributed_inner
    - distributed_outer
    - distributed_ball
    - localized_inner
    - localized_outer
    - localized_ball
    n_faults_weights:
    - 1.0
    - 2.0
    - 2.0
    - 1.0
    kind_weights: null
    planets: null
    same_bearing: false
    presets: []
  severity:
    waviness_order:
    - 6
    - 12
    waviness_amplitude:
    - 5.0e-07
    - 3.0e-06
    spall_width:
    - 0.0005
    - 0.002
    spall_depth:
    - 1.0e-05
    - 4.0e-05
    spall_position_deg:
    - -30.0
    - 30.0
    spall_edge_fraction: 0.2
executor:
  kind: local
  workers: 0
  address: null
  progress: false
