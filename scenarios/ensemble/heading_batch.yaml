# An example batch (docs/ensembles.md): the moored column in three wave headings, a higher sea state,
# a stronger current... and with one line removed, each an ensemble of 3 seeds of 120 s.
#   fpsflow batch scenarios/ensemble/heading_batch.yaml --out out/heading_batch
name: heading_batch
scenario: moored_column_sea.yaml
seeds: 3
duration_s: 120
cases:
  - {name: head_000, heading_deg: 0}
  - {name: head_045, heading_deg: 45}
  - {name: head_090, heading_deg: 90}
  - {name: hs6_tp12, Hs_m: 6, Tp_s: 12}
  - {name: no_chain3, lines: [chain1, chain2, chain4]}
  - {name: written, seeds: 0}
