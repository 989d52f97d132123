# A porous floating ice cover (200 m long) drifts through the reach at 1.5 m/s
# under a steady 44 m^3/s (Table 1): the prescribed ice enters and leaves and
# the water volume balance closes to round-off (/flow/water_volume against
# /flow/inflow_volume - /flow/outflow_volume).
#   icejam-flow --scene launch/scenes/flow_cover_pass.yaml --standalone --out pass.h5
name: flow_cover_pass
time: {duration: 900, dt_couple: 0.5, output_interval: 5.0}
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
gauges: [{name: mid, chainage: 415}]
flow:
  upstream: {discharge: 44}
  ice_manning_n: 0.04
  ice: {type: cover, thickness: 0.6, porosity: 0.4, from: -250, to: -50, velocity: 1.5}
