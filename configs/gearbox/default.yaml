# Planetary stage (sun input, carrier output, ring held): every field of
# sim.parameters.Gearbox at its default (Peng Yue 2025, Table 2-1; Lin & Parker 1999).
z_sun: 17
z_planet: 37
z_ring: 91                      # = z_sun + 2 z_planet
n_planets: 3
module: 5.0e-3                  # normal module [m]
pressure_angle_deg: 20.0        # [deg]
mass_sun: 20.29                 # [kg]
mass_planet: 3.91               # [kg]
mass_ring: 59.88                # [kg]
mass_carrier: 57.31             # [kg]
inertia_sun: 27049.57e-6        # polar moment of inertia [kg m^2]
inertia_planet: 22368.33e-6     # [kg m^2]
inertia_ring: 3853845.79e-6     # [kg m^2]
inertia_carrier: 776910.24e-6   # [kg m^2]
base_diameter_sun: 79.88e-3     # base-circle diameter [m]
base_diameter_planet: 173.84e-3 # [m]
base_diameter_ring: 427.56e-3   # [m]
support_stiffness_sun: 10.0e6   # radial (x and y) support stiffness [N/m]
support_stiffness_ring: 1000.0e6      # [N/m]
support_stiffness_carrier: 195.0e6    # [N/m]
torsional_stiffness_ring: 45701888.4  # [N m/rad] = 1e9 N/m x (213.78 mm)^2
planet_bearing_stiffness: 58.0e6      # [N/m], linear-bearing reduction only
mesh_stiffness_sun: 5.0e8       # mean sun-planet mesh stiffness [N/m]
mesh_stiffness_ring: 5.0e8      # mean ring-planet mesh stiffness [N/m]
time_varying_mesh: true         # false: constant mesh stiffness equal to the mean
mesh_harmonics: 7               # Fourier harmonics of the rectangular stiffness wave
sun_ring_phase: 0.0             # ring-mesh phase relative to the sun meshes [mesh cycles]
mesh_damping_ratio: 0.07
support_damping_ratio: 0.03
inertia_motor: 0.05             # motor rotor [kg m^2]
coupling_stiffness: 2.0e5       # motor-to-sun coupling shaft [N m/rad]
inertia_load: 0.5               # load (brake) rotor [kg m^2]
output_shaft_stiffness: 5.0e5   # carrier-to-load output shaft [N m/rad]
shaft_damping_ratio: 0.03
speed_control_bandwidth: 5.0    # closed-loop bandwidth of the motor's PI speed control [Hz]
speed_control_damping: 1.0      # damping ratio of the speed loop
# A unit's geometric errors (the dataset generator draws them per unit; none here):
pin_error_radial: []            # each planet pin's radial position error [m], one per planet
pin_error_tangential: []        # its tangential error [m]: unequal load sharing
eccentricity_sun: 0.0           # sun pitch circle off its axis [m]: sun-order excitation
eccentricity_sun_phase_deg: 0.0
eccentricity_planets: []        # each planet's [m]: planet-order excitation
eccentricity_planet_phases_deg: []
eccentricity_ring: 0.0          # ring off the carrier's axis [m]: carrier-order excitation
eccentricity_ring_phase_deg: 0.0
bearing_clearances: []          # each planet bearing's own radial gap c [m], one per planet; []: bearing.clearance
bearing_contact_stiffnesses: [] # each planet bearing's own Hertzian K [N/m^1.5]; []: bearing.contact_stiffness
