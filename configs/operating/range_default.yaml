# Operating ranges for the dataset generator: each record draws its condition
# uniformly from these (datasets.schema.OperatingSpace).
input_speed_rpm: [600.0, 1200.0]
# [N m] Schema 2.1: 100-500 N m. At schema 2.0's 20-100 N m (a few percent of this
# gearbox's rating) a mesh carries 26-131 N, a deflection of 0.05-0.26 um, and a unit's
# ISO grade-6 errors (pins, runout, clearances of 3-20 um) unload a sun mesh 72 % of the
# time at 20 N m (docs/MODEL.md, "Do the meshes separate?").
load_torque: [100.0, 500.0]
# 0: continuous values; n: n evenly spaced levels per range, so conditions repeat
# and one healthy reference simulation serves every record at a condition.
levels: 0
