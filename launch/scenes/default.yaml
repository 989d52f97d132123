# Default scene of launch/run.sh: a coupled ice run and jam in a couple of
# minutes on 2 cores. 350 floes (Table 1: 2.6 m by 0.6 m) held by a temporary
# barrier at 150 m are released at t = 5 s into a current of 80 m^3/s and jam
# at a row of 9 piers (1.5 m diameter, 5.2 m spacing) at 200 m. Flow
# (Preissmann) and DEM coupled over LCM every 0.1 s (gauss-seidel).
# Larger cases: coupled_jam.yaml (1000 floes), coupled_cazenovia.yaml (the paper's reach).
name: default
seed: 5
time: {duration: 60, dt_couple: 0.1, output_interval: 0.5, snapshot_interval: 1.0}
coupling: {scheme: gauss-seidel, resend_timeout: 0.5, silent_limit: 20}
channel:
  shape: trapezoidal
  length: 249
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 46.8
  side_slope: 2.0
  bank_height: 6.0
  subsections: 9
gauges:
  - {name: ICS_minus_40m, chainage: 240}
  - {name: ICS_plus_3m, chainage: 197}
  - {name: barrier_minus_10m, chainage: 160}
  - {name: barrier_plus_30m, chainage: 120}
flow:
  model: preissmann
  upstream: {hydrograph: [[0, 80]]}
  downstream: {type: normal_depth}
ice:
  floe: {diameter: 2.6, thickness: 0.6}
  contact: {kn: 1.0e6, restitution: 0.3, mu_ice: 0.3, mu_bed: 0.6, mu_pier: 0.3}
  pack: {count: 350, x_min: 95, x_max: 150, gap: 0.05, margin: 0.5}
  numerics: {dt: 0.004}
structure:
  pier_row: {count: 9, chainage: 200, spacing: 5.2, diameter: 1.5, height: 8}
  barrier: {chainage: 150, remove_at: 5}
