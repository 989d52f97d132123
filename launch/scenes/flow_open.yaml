# Open-water flood hydrograph in the paper's trapezoidal channel (Table 1),
# flow model alone: icejam-flow --scene launch/scenes/flow_open.yaml --standalone --out open.h5
name: flow_open
time: {duration: 600, dt_couple: 1.0, output_interval: 10.0}
channel:
  shape: trapezoidal
  length: 831
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 46.8
  side_slope: 2.0
  bank_height: 6.0
gauges: [{name: ICS_plus_3m, chainage: 492}, {name: ICS_minus_90m, chainage: 585}]
flow:
  model: preissmann
  theta: 0.6
  upstream: {hydrograph: [[0, 44], [100, 44], [250, 120], [400, 44]]}
  downstream: {type: normal_depth}
