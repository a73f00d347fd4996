# A small, fast ensemble case (tests/ensemble_command_test.cc, docs/ensembles.md): a hull with one
# surface-piercing column (Morison loads) on four slack chains in 100 m of water, in a JONSWAP sea
# (Hs 3 m, Tp 12 s, 60 components, randomised frequencies so the record does not repeat). Every
# replicate of `fpsflow ensemble` differs only in the sea's seed. 120 s simulated take about a
# second; design-length ensembles use 3 h (10800 s) per replicate.
#   fpsflow ensemble scenarios/ensemble/moored_column_sea.yaml --seeds 10 --out out/column_ensemble
name: moored_column_sea
description: >-
  Hull (2.0e7 kg, added mass 1.0e7 kg in surge) with a 20 m column, four 800 m slack chains at 0, 90,
  180 and 270 degrees, JONSWAP Hs 3 m Tp 12 s from +x; linear damping (about 5 % of critical in heave,
  roll and pitch, 10 % in surge and sway) stands in for the radiation damping a column model lacks.

environment:
  depth_m: 100
  water_density_kg_m3: 1025
  gravity_m_s2: 9.81
  waves:
    spectra:
      - {type: jonswap, Hs_m: 3.0, Tp_s: 12.0, gamma: 3.3, components: 60,
         discretisation: randomised_frequency, seed: 1}

line_types:
  - {name: chain, diameter_m: 0.15, submerged_weight_N_m: 1300.0, mass_per_length_kg_m: 150.0,
     EA_N: 6.0e8, Cdn: 2.4, Cdt: 1.15, Can: 1.0, Cat: 0.5, compression: false}

lines:
  - {name: chain1, anchor: [800, 0, -100], top: [40, 0, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain2, anchor: [0, 800, -100], top: [0, 40, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain3, anchor: [-800, 0, -100], top: [-40, 0, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain4, anchor: [0, -800, -100], top: [0, -40, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}

hull:
  name: hull
  mass_kg: 2.0e7
  cg_m: [0, 0, -5]
  radii_of_gyration_m: [25, 25, 30]
  hydrostatics:
    reference_point_m: [0, 0, 0]
    stiffness_diagonal: [0, 0, 15083250, 3.0e9, 3.0e9, 0]
    displaced_volume_m3: 19512.195121951219
    buoyancy_centre_m: [0, 0, -15]
  added_mass_diagonal: [1.0e7, 1.0e7, 2.0e7, 5.0e9, 5.0e9, 8.0e9]
  # Heave: 2 sqrt(k m) = 2 sqrt(1.5e7 * 4.0e7) = 4.9e7 N s/m critical (natural period 10.3 s); roll
  # and pitch: 2 sqrt(3e9 * 1.75e10) = 1.45e10 N m s/rad; surge/sway on ~12 kN/m: 1.2e6 N s/m.
  damping_diagonal: [1.2e5, 1.2e5, 2.5e6, 7.0e8, 7.0e8, 1.0e8]
  members:
    - {name: column, end_a_m: [0, 0, -20], end_b_m: [0, 0, 6], diameter_m: 20, Cd_normal: 1.0,
       Ca_normal: 0.0, cap_a: false, cap_b: false, strips: 13, buoyancy: false}

analysis:
  integrator: {type: hht, alpha: -0.1}
  dt_s: 0.1
  duration_s: 120
  ramp_s: 10
  output_interval_s: 0.5
  start: statics
  coupling: {type: wkc, line_substeps: 1}
