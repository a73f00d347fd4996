# Environment with every new key: current in map form, five sea states, wind.
name: env_complete
environment:
  depth_m: 1800
  current:
    reference: mean_level
    profile:
      - {depth_m: 0, speed_m_s: 1.23}
      - {depth_m: 1800, speed_m_s: 0}
  waves:
    stretching: vertical
    components:
      - {height_m: 1.0, period_s: 9.0}
    spectra:
      - type: jonswap
        Hs_m: 7.16
        Tp_s: 14.78
        gamma: 2.5
        sigma_a: 0.06
        sigma_b: 0.1
        direction_deg: 10
        directions: 7
        spreading_s: 12.5
        components: 150
        omega_min_rad_s: 0.2
        omega_max_rad_s: 2.5
        discretisation: randomised_frequency
        seed: 18446744073709551615
      - {type: pierson_moskowitz, Hs_m: 2.0, Tp_s: 20.0, direction_deg: 90}
      - {type: ochi_hubble, Hs_m: 3.0, Tp_s: 16.0, lambda: 3.0, Hs2_m: 4.0, Tp2_s: 8.0, lambda2: 1.2,
         discretisation: equal_energy, components: 60}
      - {type: table, csv: loader_env_spectrum.csv, components: 40}
      - type: table
        table: [[0.3, 0.0], [0.5, 2.0], [1.0, 0.5], [2.0, 0.0]]
        discretisation: equal_period
        components: 30
  wind:
    speed_m_s: 30
    direction_deg: 45
    reference_height_m: 10
    profile: logarithmic
    power_law_exponent: 0.11
    roughness_length_m: 0.001
    air_density_kg_m3: 1.2
    gust: api
    api_a: 0.05
    gust_components: 128
    gust_f_min_hz: 0.002
    gust_f_max_hz: 0.5
    seed: 99
line_types:
  - {name: wire, diameter_m: 0.1, mass_per_length_kg_m: 40, EA_N: 8e8}
lines:
  - name: L1
    anchor: [-500, 0, -1800]
    top: [0, 0, -5]
    segments:
      - {type: wire, length_m: 1900, element_count: 20}
