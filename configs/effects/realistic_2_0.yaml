# Schema 2.0's realistic effects (dataset=archive/schema2_0): those of realistic.yaml
# without schema 2.1's (a fault's draws keyed on its list position, kinematics on nominal
# time, the spin on its kinematic rate, every record at the same start angles).
defaults:
  - realistic
  - _self_
fault_streams: list_position
shaft_kinematics: false
ball_spin_slip: false
start_phases: false
