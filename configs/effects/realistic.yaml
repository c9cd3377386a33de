# What a real gearbox adds (sim.parameters.Effects). Provisional magnitudes: slip of 1 %
# (Randall & Antoni, MSSP 2011, give 1-2 %); the others the project's choices, documented
# in docs/MODEL.md.
defaults:
  - ideal
  - _self_
slip_rms: 0.01
ball_spacing_rms_deg: 0.5
ball_waviness_phases: true
ball_waviness_spread: 0.1
gravity: true
mesh_contact_loss: true
load_fluctuation_rms: 0.02
speed_noise_rms: 0.001
# Schema 2.1: the effects hold together (issue 37). A fault's draws keyed on its identity;
# every kinematic angle on the carrier's actual angle; the spin slipping with the cage;
# each record at start angles of its own. effects=realistic_2_0 is schema 2.0's.
fault_streams: identity
shaft_kinematics: true
ball_spin_slip: true
start_phases: true
