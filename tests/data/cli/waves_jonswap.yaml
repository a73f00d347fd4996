# `fpsflow waves` test sea: a JONSWAP sea (the paper's Hs and Tp) plus a long regular swell.
name: waves_jonswap
environment:
  depth_m: 1800
  waves:
    components:
      - {height_m: 1.0, period_s: 22.0, direction_deg: 45}
    spectra:
      - {type: jonswap, Hs_m: 7.16, Tp_s: 14.78, components: 150, discretisation: randomised_frequency, seed: 3}
analysis:
  dt_s: 0.2
  output_interval_s: 0.2
  duration_s: 1800
