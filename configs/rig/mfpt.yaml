# The MFPT fault data sets' rig (docs/RIG.md, "The named rigs"): a bearing of 8 rollers
# on a shaft turning at 25 Hz under a radial load, an accelerometer on its housing.
# Read by sim.rig.load_rig("mfpt"). Speeds in rpm, loads in N unless a name ends in
# _lbf (pounds-force), frequencies in Hz.
bearing:
  name: mfpt  # every parameter from sim.NAMED_BEARINGS (configs/bearing/)
shaft_speed_rpm: 1500  # 25 Hz, every record
fs: 48828  # the fault records' rate (the baseline records': 97,656 Hz)
radial_load_lbf: 270  # the baseline records' load
# Not published: the rotor's mass on this bearing (a placeholder) and the housing's
# modes. These sit at the Welch peaks this project found in the shared records
# (InnerRaceFault_vload_1: 4.71, 9.85 and 13.45 kHz; OuterRaceFault_vload_1: its
# strongest power near 1.2 kHz). Damping and modal masses are guesses. Randomise all.
shaft_mass: 5.0
sensor_angle_deg: 0.0
resonances:
  - {frequency: 1200.0, damping_ratio: 0.05, modal_mass: 2.0}
  - {frequency: 4700.0, damping_ratio: 0.05, modal_mass: 1.0}
  - {frequency: 9850.0, damping_ratio: 0.05, modal_mass: 1.0}
  - {frequency: 13450.0, damping_ratio: 0.05, modal_mass: 1.0}
operating_points:  # the data sets' loads (the inner-race series also has 0 lbf, see notes)
  - {label: baseline, radial_load_lbf: 270, fs: 97656}
  - {label: 25lbf, radial_load_lbf: 25}
  - {label: 50lbf, radial_load_lbf: 50}
  - {label: 100lbf, radial_load_lbf: 100}
  - {label: 150lbf, radial_load_lbf: 150}
  - {label: 200lbf, radial_load_lbf: 200}
  - {label: 250lbf, radial_load_lbf: 250}
  - {label: 300lbf, radial_load_lbf: 300}
fault_sizes: []  # MFPT does not publish the size of its faults
notes: >-
  MFPT (Society for Machinery Failure Prevention Technology) fault data sets.
  Published: the bearing's geometry, the 25 Hz shaft, the loads (baseline 270 lbf;
  outer-race faults 25-300 lbf, inner-race faults 0-300 lbf) and the sampling rates.
  Not published: the faults' sizes, the rotor mass, the housing's modes (set here from
  the records' spectra) and every mechanical parameter of the bearing but its geometry
  (sim.NAMED_BEARINGS' placeholders). The inner-race series' 0 lbf record cannot be
  set as it is: the rig needs a radial load > 0 (the shaft's own weight, unknown).
