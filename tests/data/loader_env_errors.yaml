name: env_errors
environment:
  current:
    reference: instantanous_surface
    profile: [{depth_m: 0, speed_m_s: 1}]
  waves:
    spectra:
      - {type: jonswop, Hs_m: 2, Tp_s: 8}
      - {type: pierson_moskowitz, Hs_m: 2, Tp_s: 8, gamma: 3.3}
      - {type: jonswap, Hs_m: 2, Tp_s: 8, directions: 3}
      - {type: jonswap, Hs_m: 2, Tp_s: 8, seed: -1}
      - {type: table, csv: loader_env_bad_spectrum.csv}
      - {type: jonswap, Hs_m: 2, Tp_s: 8, omega_min_rad_s: 3.0, omega_max_rad_s: 1.0}
      - {type: ochi_hubble, Hs_m: 2, Tp_s: 8, Hs2_m: 1}
  wind: {speed_m_s: 10, api_a: 0.5}
