# A reduced ice run for the preparation of the accumulation and its release:
# 400 floes (Table 1: 2.6 m by 0.6 m) behind a temporary barrier at chainage
# 150 m of a 300 m trapezoidal reach (16 m bottom, banks 1:2), slope 0.001,
# 15 m^3/s (about the depth of the paper's reach at 44 m^3/s). The pack is
# placed at rest against the barrier (ice.pack.prepare: rest), the barrier goes
# when the flow through the toe is within 2 % of the inflow and its force has
# settled (structure.barrier.release: equilibrium). docs/cazenovia.md compares
# prepare: rest, drift and feed on this scene.
#   launch/run.sh launch/scenes/release_small.yaml
name: release_small
seed: 3
time: {duration: 900, dt_couple: 0.1, output_interval: 0.5, snapshot_interval: 1.0}
coupling: {scheme: gauss-seidel, resend_timeout: 0.5, silent_limit: 30}
channel:
  shape: trapezoidal
  length: 300
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 16.0
  side_slope: 2.0
  bank_height: 4.0
  subsections: 5
gauges:
  - {name: barrier_plus_30m, chainage: 180}
  - {name: barrier_minus_30m, chainage: 120}
flow:
  model: fv       # the released ice runs carrying its pore water over shallow
                  # water, transcritical: the four-point model refuses it
  upstream: {hydrograph: [[0, 15]]}
  downstream: {type: normal_depth}
ice:
  floe: {diameter: 2.6, thickness: 0.6}
  contact: {kn: 1.0e6, restitution: 0.3, mu_ice: 0.3, mu_bed: 0.6}
  pack: {count: 400, x_min: 60, x_max: 150, gap: 0.05, margin: 0.5, prepare: rest}
  numerics: {dt: 0.004}
structure:
  barrier: {chainage: 150, release: equilibrium, flow_tolerance: 0.02, force_tolerance: 0.02,
            settle_time: 10, max_wait: 1500}
