# DEM alone: 300 floes in three layers settle in still, shallow water in the
# paper's trapezoidal section (a quick check of contacts, bed and buoyancy).
#   icejam-dem --scene launch/scenes/dem_still.yaml --standalone --out dem_still.h5
name: dem_still
seed: 2
time: {duration: 20, dt_couple: 0.1, output_interval: 0.5, snapshot_interval: 1.0}
channel:
  shape: trapezoidal
  length: 90
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 20
  side_slope: 2.0
  bank_height: 4.0
ice:
  floe: {diameter: 2.6, thickness: 0.6, diameter_sd: 0.15, diameter_min: 2.2, diameter_max: 3.0}
  pack: {count: 300, x_min: 5, x_max: 80}
  numerics: {dt: 0.003}
prescribed_flow: {stage: 101.2}
