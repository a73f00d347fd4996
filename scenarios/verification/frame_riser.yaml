# Verification: a catenary riser of frame (beam) elements with bending stiffness, on the geometry of
# catenary_grounded.yaml (800 m, w = 1300 N/m, EA = 600 MN, 100 m depth, top at (760, 0, -5)).
# EI = 2.4134e6 N m^2 makes the bending length lambda = sqrt(EI/H) = 4.54 m at H = 1.17e5 N, so
# epsilon = lambda w / H = 0.05. tests/frame_line_test.cc (TouchdownCurvatureMatchesBoundaryLayerEstimate)
# runs this line: the peak curvature near touchdown, 1.062e-2 1/m, is 0.43 % below the first-order
# boundary-layer estimate (Pesce, Aranha & Martins 1998) and 4.4 % below the cable's w/H = 1.111e-2;
# the touchdown point moves 4.0 m towards the anchor (estimate: lambda = 4.5 m). The seabed is made
# near-rigid (1e8 Pa/m) so that the foundation length (4 EI / k D)^(1/4) = 1.2 m stays below lambda.
name: frame_riser
description: >-
  Catenary riser of frame elements (EI = 2.41 MN m^2) from an anchor on the seabed at (0, 0, -100)
  to a clamped hang-off at (760, 0, -5); 1 m elements over +-80 m around touchdown.

environment:
  depth_m: 100
  water_density_kg_m3: 1025
  gravity_m_s2: 9.81
  seabed:
    stiffness_Pa_per_m: 1.0e8
    damping_Pa_s_per_m: 3.0e5
    friction_coefficient: 0

line_types:
  - name: riser
    element: frame
    EI_Nm2: 2.4134e6
    GJ_Nm2: 1.8565e6
    diameter_m: 0.15
    submerged_weight_N_m: 1300.0
    mass_per_length_kg_m: 150.0
    EA_N: 6.0e8
    Cdn: 1.2
    Cdt: 0.0
    Can: 1.0
    Cat: 0.0

lines:
  - name: riser
    anchor: [0, 0, -100]
    top: [760, 0, -5]
    anchor_end: clamped
    top_end: clamped
    segments:
      - {type: riser, length_m: 800, element_length_m: 20}
    touchdown_refinement: {length_m: 80, element_length_m: 1}
    top_motion:
      sinusoids:
        - {dof: x, amplitude_m: 1.0, period_s: 8.0}
        - {dof: z, amplitude_m: 0.5, period_s: 8.0}

analysis:
  integrator: {type: hht, alpha: -0.1}
  dt_s: 0.05
  duration_s: 20
  ramp_s: 8
  output_interval_s: 0.5
  start: statics
