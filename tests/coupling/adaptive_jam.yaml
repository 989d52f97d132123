# Adaptive coupling windows against fixed ones (tests/coupling/test_adaptive_accuracy.sh):
# the short jam (jam_short.yaml: 200 floes drift onto 5 piers with gaps
# narrower than the floes) run 20 s, rows every second; the same scene with
# `window: {adaptive: false}` is the fixed-window reference.
name: adaptive_jam
seed: 5
time: {duration: 20, dt_couple: 0.1, output_interval: 1.0, snapshot_interval: 4.0}
coupling:
  scheme: gauss-seidel
  resend_timeout: 0.2
  silent_limit: 5
  window: {adaptive: true, tolerance: 0.05, min: 0.1, max: 1.0}
channel:
  shape: rectangular
  length: 120
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 20.0
  bank_height: 4.0
gauges: [{name: upstream_of_piers, chainage: 93}, {name: downstream_of_piers, chainage: 105}]
flow:
  model: preissmann
  upstream: {hydrograph: [[0, 25]]}
  downstream: {type: normal_depth}
ice:
  floe: {diameter: 2.6, thickness: 0.6}
  pack: {count: 200, x_min: 55, x_max: 90}
  numerics: {dt: 0.002}
structure:
  pier_row: {count: 5, chainage: 100, spacing: 4.0, diameter: 1.5}
