# The default gearbox as one unit at schema 2.1's grade (dataset.tolerances.grade=
# iso_standard: pins within IT6, gears within ISO 1328 class 6, each planet bearing its
# own group-N clearance; docs/MODEL.md, "Manufacturing tolerance grades"): the geometric
# errors of unit 0 of dataset=small, rounded. For python -m sim mode=compare
# (docs/figures/realism_compare.png).
defaults:
  - default
  - _self_
pin_error_radial: [0.42e-6, 8.44e-6, 2.12e-6]
pin_error_tangential: [-11.6e-6, -5.51e-6, -8.13e-6]
eccentricity_sun: 2.65e-6
eccentricity_sun_phase_deg: 191.6
eccentricity_planets: [4.01e-6, 7.20e-6, 10.6e-6]
eccentricity_planet_phases_deg: [309.1, 271.4, 142.8]
eccentricity_ring: 15.6e-6
eccentricity_ring_phase_deg: 17.0
bearing_clearances: [3.67e-6, 4.06e-6, 3.64e-6]
bearing_contact_stiffnesses: [1.158e10, 1.169e10, 1.152e10]
