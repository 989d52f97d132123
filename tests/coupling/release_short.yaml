# The preparation and release chain, reduced for the suite
# (tests/coupling/test_release.sh): 120 floes placed at rest (ice.pack.prepare:
# rest) behind a temporary barrier at chainage 60 m of a 120 m trapezoidal
# reach; the barrier goes when the flow through the toe is within 2 % of the
# inflow and its force has settled (structure.barrier.release: equilibrium);
# the accumulation then runs downstream. Output every window, so the test can
# recompute the criterion from the flow output. A checkpoint at the release
# (checkpoint.at_release) is what the test restarts the release from.
name: release_short
seed: 4
time: {duration: 130, dt_couple: 0.1, output_interval: 0.1, snapshot_interval: 1.0}
coupling: {scheme: gauss-seidel, resend_timeout: 0.2, silent_limit: 5}
channel:
  shape: trapezoidal
  length: 120
  spacing: 3.0
  slope: 0.001
  z_downstream: 100.0
  manning_n: 0.03
  bottom_width: 12.0
  side_slope: 2.0
  bank_height: 3.0
  subsections: 4
gauges: [{name: above_barrier, chainage: 45}, {name: below_barrier, chainage: 75}]
flow:
  model: fv
  theta: 1.0
  upstream: {hydrograph: [[0, 11]]}
  downstream: {type: normal_depth}
ice:
  floe: {diameter: 2.6, thickness: 0.6}
  pack: {count: 120, x_min: 30, x_max: 60, prepare: rest}
  numerics: {dt: 0.004}
structure:
  barrier: {chainage: 60, release: equilibrium, flow_tolerance: 0.02, force_tolerance: 0.02,
            settle_time: 4, max_wait: 110}
checkpoint: {at_release: true}
