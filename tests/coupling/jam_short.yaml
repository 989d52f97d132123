# Coupling integration tests: 200 floes drift 10-20 m onto a row of piers with
# gaps (2.5 m) narrower than the floes (2.6 m) and jam. Short, so that all
# coupling tests together stay well under 3 minutes.
name: jam_short
seed: 5
time: {duration: 12, dt_couple: 0.1, output_interval: 0.1, snapshot_interval: 2.0}
coupling: {scheme: gauss-seidel, resend_timeout: 0.2, silent_limit: 3}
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
