# DEM alone: floes fed at the upstream end (2 per second) drift in a 1 m/s
# current through a row of piers whose gaps are wider than the floes; floes
# leave at the downstream end and are counted.
#   icejam-dem --scene launch/scenes/dem_feed.yaml --standalone --out dem_feed.h5
name: dem_feed
seed: 9
time: {duration: 150, dt_couple: 0.1, output_interval: 1.0, snapshot_interval: 2.0}
channel:
  shape: rectangular
  length: 120
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 20.0
  bank_height: 4.0
  subsections: 5
ice:
  floe: {diameter: 2.6, thickness: 0.6, diameter_sd: 0.2, diameter_min: 2.0, diameter_max: 3.2}
  feed: {rate: 2.0, chainage: 6, start: 0, end: 60}
  outflow_chainage: 115
  numerics: {dt: 0.003}
structure:
  pier_row: {count: 4, chainage: 90, spacing: 5.0, diameter: 1.0, height: 6}
prescribed_flow: {stage: 101.5, velocity: 1.0}
