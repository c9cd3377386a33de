# Every schema-2 effect off: the seed paper's ideal model (sim.parameters.Effects' defaults).
seed: 0                          # random stream of the random effects (the generator sets it per record)
slip_rms: 0.0                    # cage speed fluctuation, fraction of the cage speed, rms (< 0.1)
slip_bandwidth: 1.0              # [Hz]
ball_spacing_rms_deg: 0.0        # each ball's offset from even spacing [deg], rms
ball_waviness_phases: false      # each ball's waviness its own phase
ball_waviness_spread: 0.0        # relative rms spread of each ball's waviness amplitude
gravity: false                   # the weights, fixed in the ground frame
axis: horizontal                 # horizontal | vertical (gravity along the axis does nothing)
mesh_contact_loss: false         # a mesh whose force would pull separates
load_fluctuation_rms: 0.0        # random load torque fluctuation, fraction of the load, rms
load_fluctuation_bandwidth: 5.0  # [Hz]
load_periodic_amplitude: 0.0     # periodic load component, fraction of the load
load_periodic_frequency: 0.0     # [Hz]
speed_noise_rms: 0.0             # motor speed-control noise, fraction of the input speed, rms
speed_noise_bandwidth: 5.0       # [Hz]
fault_streams: list_position     # what keys a fault's own draws: list_position (schema 2.0) | identity
shaft_kinematics: false          # kinematic angles follow the carrier's actual angle (else nominal time)
ball_spin_slip: false            # a ball's spin slips with its cage
start_phases: false              # each record starts at angles of its own (carrier, mesh, cages, faults)
