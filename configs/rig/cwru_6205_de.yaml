# The CWRU Bearing Data Center's drive-end rig (docs/RIG.md, "The named rigs"): an SKF
# 6205-2RS JEM in the drive-end housing of a 2 hp motor, the inner race on the shaft,
# a dynamometer through a coupling; the accelerometer on the drive-end housing at 12
# o'clock, 12 kHz. Read by sim.rig.load_rig("cwru_6205_de"). Lengths in metres unless a
# name ends in _in (inches), speeds in rpm, loads in N, frequencies in Hz.
bearing:
  name: cwru_6205_de  # every parameter from sim.NAMED_BEARINGS (configs/bearing/)
shaft_speed_rpm: 1797  # 0 hp, the data centre's nominal speed (the others below)
fs: 12000  # the drive-end records' rate (some records were taken at 48 kHz)
# Not published: the rotor's share this bearing carries (inner race included), and the
# radial load, taken as that share's weight (the motor's 0-3 hp torque goes through the
# coupling, not radially into the bearing). Randomise both.
shaft_mass: 5.0
radial_load: 50.0
sensor_angle_deg: 0.0  # the load (the weight, 6 o'clock) and the sensor (12 o'clock) share one line
# Not published: the housing's modes. These sit where this project found the drive-end
# fault records' power (Welch peaks of 105.mat, 118.mat, 130.mat at 3.36-3.59 kHz and
# 2.61-2.91 kHz; 71-98 % of their power between 2.5 and 4 kHz). Damping and modal masses
# are guesses. Randomise all of them.
resonances:
  - {frequency: 3450.0, damping_ratio: 0.05, modal_mass: 1.0}
  - {frequency: 2800.0, damping_ratio: 0.05, modal_mass: 2.0}
# The housing's modes identified from the healthy recording alone (97.mat's first 5 s,
# tests/data/cwru_97_de.npz) by datasets.rig_modes.healthy_housing_modes, issue 40's rule
# (docs/RIG_CLASSIFIER.md, "v4"); tests/datasets/test_rig_modes.py checks these are what
# it gives. No fault recording was read to set them.
healthy_modes: [4936.5, 1051.8, 2997.1]
operating_points:  # motor load and the data centre's shaft speed
  - {label: 0hp, shaft_speed_rpm: 1797}
  - {label: 1hp, shaft_speed_rpm: 1772}
  - {label: 2hp, shaft_speed_rpm: 1750}
  - {label: 3hp, shaft_speed_rpm: 1730}
fault_sizes:  # the seeded EDM faults (diameter along the rolling direction, depth)
  - {label: 0.007in, width_in: 0.007, depth_in: 0.011}
  - {label: 0.014in, width_in: 0.014, depth_in: 0.011}
  - {label: 0.021in, width_in: 0.021, depth_in: 0.011}
notes: >-
  CWRU Bearing Data Center, drive end. Published: the bearing, the speeds at 0-3 hp,
  the EDM fault diameters and depth, the sampling rate. Outer-race faults were seeded
  at 6 o'clock (the load zone's centre: Fault position_deg 0), 3 o'clock (90) and
  12 o'clock (180). Not published: the radial load, the rotor mass on this bearing,
  the housing's modes and damping (set here from the records' spectra), the bearing's
  clearance and contact damping (sim.NAMED_BEARINGS' placeholders).
