# A flexible riser of frame (beam) elements on a moored semisubmersible in a regular swell (issue 9):
# the hull and its four grounded chains are the small semisub of tests/support/moored_hull_case.h
# (2.0e7 kg; four 14 m columns and four 7.4 m ring pontoons as Morison members, linear hydrostatics of
# that geometry), plus a 300 m catenary riser (EI = 1.5e5 N m^2, bending length sqrt(EI/H) ~ 2 m)
# hung off between columns 3 and 4 with a clamped top that turns with the hull. The hull receives the
# riser's top force and its clamp moment; `fpsflow run` writes the riser's curvature, bending moment
# and effective tension along the line (profile_riser.csv) and their envelopes (envelope_riser.csv).
# Runs in well under a minute:
#   fpsflow run scenarios/frame_riser_hull.yaml --out out/frame_riser_hull
#   fpsflow run scenarios/frame_riser_hull.yaml --coupling stc-condensed --out out/frame_riser_hull_stc
#   fpsflow compare out/frame_riser_hull out/frame_riser_hull_stc --out out/frame_riser_hull_cmp
# For a bend stiffener instead of a clamp: top_end: pinned with top_rotational_stiffness_Nm_rad (WkC).
name: frame_riser_hull
description: >-
  Semisub (2.0e7 kg, Morison columns and pontoons) on four 800 m chains in 100 m of water with a 300 m
  flexible riser of frame elements (EI 1.5e5 N m^2) clamped to the hull; regular wave H 3 m, T 10 s.

environment:
  depth_m: 100
  water_density_kg_m3: 1025
  gravity_m_s2: 9.81
  seabed: {stiffness_Pa_per_m: 3.0e6, damping_Pa_s_per_m: 3.0e5, friction_coefficient: 0}
  waves:
    components:
      - {height_m: 3.0, period_s: 10.0, direction_deg: 0}

line_types:
  - {name: chain, diameter_m: 0.15, submerged_weight_N_m: 1300.0, mass_per_length_kg_m: 150.0,
     EA_N: 6.0e8, Cdn: 2.4, Cdt: 1.15, Can: 1.0, Cat: 0.5, compression: false}
  # A flexible riser with contents: 120 kg/m, 800 N/m in water.
  - {name: riser, element: frame, EI_Nm2: 1.5e5, GJ_Nm2: 1.0e5, diameter_m: 0.30,
     submerged_weight_N_m: 800.0, mass_per_length_kg_m: 120.0, EA_N: 8.0e8,
     Cdn: 1.2, Cdt: 0.0, Can: 1.0, Cat: 0.0}

lines:
  - {name: chain1, anchor: [800, 0, -100], top: [40, 0, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain2, anchor: [0, 800, -100], top: [0, 40, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain3, anchor: [-800, 0, -100], top: [-40, 0, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  - {name: chain4, anchor: [0, -800, -100], top: [0, -40, -5],
     segments: [{type: chain, length_m: 800, element_length_m: 25}]}
  # Towards 225 deg: the anchor 250 m out on the seabed; ~110 m of the riser lies on it.
  - name: riser
    anchor: [-198.78, -198.78, -100]
    top: [-22, -22, -12]
    anchor_end: pinned
    top_end: clamped
    segments:
      - {type: riser, length_m: 300, element_length_m: 5}
    top_refinement: {length_m: 20, element_length_m: 1}
    touchdown_refinement: {length_m: 30, element_length_m: 2}

hull:
  name: hull
  mass_kg: 2.0e7
  cg_m: [0, 0, -5]
  radii_of_gyration_m: [25, 25, 30]
  hydrostatics_model: linear
  hydrostatics:
    reference_point_m: [0, 0, 0]
    # heave rho g A_wp (A_wp = 4 pi 14^2 / 4 = 615.75 m^2); roll and pitch 3 GN m/rad
    stiffness_diagonal: [0, 0, 6191712.6, 3.0e9, 3.0e9, 0]
    displaced_volume_m3: 19512.195121951219
    # columns (12 315 m^3, centroid z = -10) and pontoons (7 324 m^3, z = -16.3)
    buoyancy_centre_m: [0, 0, -12.35]
  members:
    - {name: column1, end_a_m: [40, 0, -20], end_b_m: [40, 0, 10], diameter_m: 14, Ca_axial: 0.5, strips: 4}
    - {name: column2, end_a_m: [0, 40, -20], end_b_m: [0, 40, 10], diameter_m: 14, Ca_axial: 0.5, strips: 4}
    - {name: column3, end_a_m: [-40, 0, -20], end_b_m: [-40, 0, 10], diameter_m: 14, Ca_axial: 0.5, strips: 4}
    - {name: column4, end_a_m: [0, -40, -20], end_b_m: [0, -40, 10], diameter_m: 14, Ca_axial: 0.5, strips: 4}
    # Pontoons between the column walls (7 m from each centre along the side), axes at z = -16.3.
    - {name: pontoon1, end_a_m: [35.050253, 4.949747, -16.3], end_b_m: [4.949747, 35.050253, -16.3],
       diameter_m: 7.4, cap_a: false, cap_b: false, strips: 4}
    - {name: pontoon2, end_a_m: [-4.949747, 35.050253, -16.3], end_b_m: [-35.050253, 4.949747, -16.3],
       diameter_m: 7.4, cap_a: false, cap_b: false, strips: 4}
    - {name: pontoon3, end_a_m: [-35.050253, -4.949747, -16.3], end_b_m: [-4.949747, -35.050253, -16.3],
       diameter_m: 7.4, cap_a: false, cap_b: false, strips: 4}
    - {name: pontoon4, end_a_m: [4.949747, -35.050253, -16.3], end_b_m: [35.050253, -4.949747, -16.3],
       diameter_m: 7.4, cap_a: false, cap_b: false, strips: 4}

analysis:
  integrator: {type: hht, alpha: -0.1}
  dt_s: 0.1
  duration_s: 120
  ramp_s: 20
  output_interval_s: 0.5
  start: statics
  coupling: {type: wkc, line_substeps: 2}
