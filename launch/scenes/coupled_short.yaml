# Short coupled test case: a few hundred floes released in a 150 m rectangular
# channel drift onto a row of piers whose gaps (2.5 m) are narrower than the
# floes (2.6 m), and jam there. Flow and DEM coupled over LCM every 0.1 s.
#   launch/run.sh launch/scenes/coupled_short.yaml
name: coupled_short
seed: 3
time: {duration: 40, dt_couple: 0.1, output_interval: 0.5, snapshot_interval: 2.0}
coupling: {scheme: gauss-seidel, resend_timeout: 0.5, silent_limit: 20}
channel:
  shape: rectangular
  length: 150
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 20.0
  bank_height: 4.0
gauges: [{name: upstream_of_piers, chainage: 114}, {name: downstream_of_piers, chainage: 132}]
flow:
  # the finite-volume model: the ice run over the piers' approach reaches
  # Froude 1 in places (the floes carry most of the flow in their voids at
  # 2.2 m/s over 1.3 m of water), which the four-point scheme refuses
  model: fv
  upstream: {hydrograph: [[0, 25]]}
  downstream: {type: normal_depth}
ice:
  floe: {diameter: 2.6, thickness: 0.6}
  pack: {count: 300, x_min: 30, x_max: 90}
  numerics: {dt: 0.002}
structure:
  pier_row: {count: 5, chainage: 120, spacing: 4.0, diameter: 1.5}
