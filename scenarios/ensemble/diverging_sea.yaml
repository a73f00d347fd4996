# Forces a numerical failure in every replicate (tests/ensemble_command_test.cc): one Newton
# iteration allowed, no step cuts, a violent sea on a single chain.
name: diverging_sea
environment:
  depth_m: 100
  waves:
    spectra:
      - {type: jonswap, Hs_m: 12.0, Tp_s: 6.0, components: 20, seed: 5}
line_types:
  - {name: chain, diameter_m: 0.1, submerged_weight_N_m: 1300, mass_per_length_kg_m: 150, EA_N: 6.0e8}
lines:
  - name: west
    anchor: [-500, 0, -100]
    top: [0, 0, -10]
    segments: [{type: chain, length_m: 540, element_length_m: 20}]
    top_motion:
      ramp: false
      sinusoids: [{dof: x, amplitude_m: 20, period_s: 2}]
analysis:
  dt_s: 0.05
  duration_s: 20
  ramp_s: 0
  output_interval_s: 0.05
  newton: {max_iterations: 1, max_step_cuts: 0, residual_tolerance: 1.0e-10, displacement_tolerance_m: 1.0e-10}
