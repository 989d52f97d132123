# Adaptive coupling windows for the suite (tests/coupling/test_adaptive.sh;
# docs/model.md, "The coupling window"): a 120 m reach in steady open water
# until a flood wave enters from 20 to 21 s (25 -> 75 m^3/s), then floes fed
# at the upstream end from 21 s. The windows must lengthen to max while the
# river is quiet and stay at min while the wave rises; checkpoints every 8 s
# for the restart.
name: adaptive_wave
seed: 6
time: {duration: 26, dt_couple: 0.1, output_interval: 2.0, snapshot_interval: 4.0}
coupling:
  scheme: gauss-seidel
  resend_timeout: 0.2
  silent_limit: 5
  window: {adaptive: true, tolerance: 0.05, min: 0.1, max: 2.0}
checkpoint: {interval: 8.0}
channel:
  shape: rectangular
  length: 120
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 20.0
  bank_height: 4.0
gauges: [{name: upstream, chainage: 30}, {name: downstream, chainage: 105}]
flow:
  model: fv
  upstream: {hydrograph: [[0, 25], [20, 25], [21, 75]]}
  downstream: {type: normal_depth}
ice:
  floe: {diameter: 2.6, thickness: 0.6}
  feed: {rate: 3.0, chainage: 6, start: 21, end: 26}
  numerics: {dt: 0.002}
