name: bad_hull
environment: {depth_m: 100}
line_types:
  - {name: chain, diameter_m: 0.15, submerged_weight_N_m: 1300.0, mass_per_length_kg_m: 150.0, EA_N: 6.0e8}
lines:
  - {name: chain1, anchor: [800, 0, -100], top: [40, 0, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}],
     top_motion: {sinusoids: [{dof: x, amplitude_m: 1, period_s: 10}]}}
hull:
  mass_kg: -5
  cg_m: [0, 0]
  radii_of_gyration_m: [25, 25, 30]
  added_mass_matrix: [[1, 2, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],
                      [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
  statics_fixed_dofs: [surge, wobble]
analysis:
  coupling: {type: stc-global, symmetric_tangent: false, ordering: amdd}
