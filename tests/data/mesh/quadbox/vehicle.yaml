# A quadrotor made only as YAML + two STL files (box body, two-blade flat-plate rotor), used to
# show that `evtolsim mesh` grids a vehicle nobody meshed by hand (docs/grids.md).
name: quadbox
mass_kg: 8
inertia_kg_m2: [0.3, 0.3, 0.5]
cg_m: [0, 0, 0]
passengers: 0
dimensions_m: [2.0, 2.0, 0.4]
reference_area_m2: 0.1
reference_length_m: 2.0
drag_area_m2: [0, 0, 0]
body_meshes:
  - {file: meshes/body.stl, format: stl, scale: 1.0, offset_m: [0, 0, 0], rotation_rpy_rad: [0, 0, 0], closed: true}
rotor_defaults:
  diameter_m: 0.8
  blade_count: 2
  thrust_coeff_N_s2: 0.0009
  torque_coeff_N_m_s2: 0.00003
  inertia_kg_m2: 0.005
  motor_time_constant_s: 0.04
  omega_min_rad_s: 20
  omega_max_rad_s: 400
  omega_hover_rad_s: 150
  blade_meshes: [{file: meshes/blades.stl, scale: 1.0}]
rotors:
  - {name: rotor_1, position_m: [0.6, 0.6, 0.2], axis: [0, 0, 1], spin: ccw}
  - {name: rotor_2, position_m: [-0.6, 0.6, 0.2], axis: [0, 0, 1], spin: cw}
  - {name: rotor_3, position_m: [-0.6, -0.6, 0.2], axis: [0, 0, 1], spin: ccw}
  - {name: rotor_4, position_m: [0.6, -0.6, 0.2], axis: [0, 0, 1], spin: cw}
meshing:
  farfield_margin_spans: 2.0
