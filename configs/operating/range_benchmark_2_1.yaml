# Operating ranges of the schema-2.1 benchmark (docs/benchmark/DEFINITION_2_1.md): 4 levels
# per range (16 conditions), schema 2.1's loads (range_default.yaml says why).
input_speed_rpm: [600.0, 1200.0]
load_torque: [100.0, 500.0]   # [N m]
levels: 4
