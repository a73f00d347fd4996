# Verification: surge free decay of a hull on four slack chains (tests/support/moored_hull_case.h,
# tests/coupling_test.cc). The hull starts 2 m off in surge, held there in the coupled statics (so the
# lines start in equilibrium), then is released. Small-amplitude (0.25 m) decay of this system has a
# period of 310.1 s against 309.4 s for the hull on the linearised static stiffness of the spread
# (k = 12.37 kN/m, m + A11 = 3.0e7 kg). Run it with each coupling and compare:
#   fpsflow run scenarios/verification/moored_hull_decay.yaml --coupling wkc --out out/decay_wkc
#   fpsflow run scenarios/verification/moored_hull_decay.yaml --coupling stc-condensed --out out/decay_stc
#   fpsflow run scenarios/verification/moored_hull_decay.yaml --coupling stc-global --out out/decay_glob
name: moored_hull_decay
description: >-
  Hull (2.0e7 kg, added mass 1.0e7 kg in surge) on four 800 m slack chains in 100 m of water at 0, 90,
  180 and 270 degrees, fairleads 40 m from the centre at z = -5 m; surge free decay from 2 m.

environment:
  depth_m: 100
  water_density_kg_m3: 1025
  gravity_m_s2: 9.81
  seabed: {stiffness_Pa_per_m: 3.0e6, damping_Pa_s_per_m: 3.0e5, friction_coefficient: 0}

line_types:
  - {name: chain, diameter_m: 0.15, submerged_weight_N_m: 1300.0, mass_per_length_kg_m: 150.0,
     EA_N: 6.0e8, Cdn: 2.4, Cdt: 1.15, Can: 1.0, Cat: 0.5, compression: false}

lines:
  - {name: chain1, anchor: [800, 0, -100], top: [42, 0, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain2, anchor: [0, 800, -100], top: [2, 40, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain3, anchor: [-800, 0, -100], top: [-38, 0, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain4, anchor: [0, -800, -100], top: [2, -40, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}

hull:
  name: hull
  mass_kg: 2.0e7
  cg_m: [2, 0, -5]
  radii_of_gyration_m: [25, 25, 30]
  hydrostatics:
    reference_point_m: [2, 0, 0]
    # heave rho g A_wp (A_wp = 1500 m^2); roll and pitch 3 GN m/rad
    stiffness_diagonal: [0, 0, 15083250, 3.0e9, 3.0e9, 0]
    displaced_volume_m3: 19512.195121951219
    buoyancy_centre_m: [2, 0, -15]
  added_mass_diagonal: [1.0e7, 1.0e7, 2.0e7, 5.0e9, 5.0e9, 8.0e9]
  statics_fixed_dofs: [surge]

analysis:
  integrator: {type: hht, alpha: -0.1}
  dt_s: 0.1
  duration_s: 600
  ramp_s: 0
  output_interval_s: 0.5
  start: statics
  coupling: {type: wkc, line_substeps: 1}
