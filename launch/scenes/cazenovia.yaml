# The paper's case (Daly & Hopkins, section 7) at its scale: about 8000 floes
# (Table 1: 2.6 m by 0.6 m) on the synthetic Cazenovia-like surveyed reach
# (cazenovia_survey.csv, 830 m), 9 cylindrical piers (1.5 m, 5.2 m spacing)
# 110 m above the downstream end, a temporary barrier 335 m above them.
# The accumulation is placed at rest behind the barrier and settles there
# (ice.pack.prepare: rest); the barrier goes when the flow through the toe is
# within 2 % of the inflow and its force has settled (structure.barrier.release:
# equilibrium; about 45 s), or the run stops at max_wait (300 s) saying what
# it measured; the run goes on to 600 s. The state at the release is saved
# (checkpoint.at_release): release runs restart there (--restart
# OUT/checkpoints/step_KKKKKK). The DEM step is 1/21 of the window, the
# largest whole fraction the stiffness allows (docs/speed-cazenovia.md). Gauges at
# -90, +3, +330 and +388 m from the ICS as in Fig. 4. docs/cazenovia.md.
#   launch/run.sh launch/scenes/cazenovia.yaml
name: cazenovia
seed: 1
time: {duration: 600, dt_couple: 0.1, output_interval: 1.0, snapshot_interval: 5.0}
coupling: {scheme: gauss-seidel, resend_timeout: 0.5, silent_limit: 60}
channel:
  shape: survey
  survey: cazenovia_survey.csv
  spacing: 3.0
  manning_n: 0.03
  profile_points: 41
  subsections: 9
gauges:
  - {name: ICS_minus_90m, chainage: 810}
  - {name: ICS_plus_3m, chainage: 717}
  - {name: ICS_plus_330m, chainage: 390}
  - {name: ICS_plus_388m, chainage: 332}
flow:
  model: fv       # the finite-volume model; the four-point one is not measured to 600 s
                  # on this scene (docs/cazenovia.md)
  upstream: {hydrograph: [[0, 44]]}
  downstream: {type: normal_depth, slope: 0.001}
ice:
  floe: {diameter: 2.6, thickness: 0.6}
  contact: {kn: 1.0e6, restitution: 0.3, mu_ice: 0.3, mu_bed: 0.6, mu_pier: 0.3}
  pack: {count: 8000, x_min: 40, x_max: 385, gap: 0.05, margin: 0.5, prepare: rest}
  numerics: {dt: 0.004761904761904762}   # 0.1 s / 21 (ice.numerics.dt_fraction 0.3 allows 0.0048)
structure:
  pier_row: {count: 9, chainage: 720, spacing: 5.2, diameter: 1.5, height: 8}
  barrier: {chainage: 385, release: equilibrium, flow_tolerance: 0.02, force_tolerance: 0.02,
            settle_time: 10, max_wait: 300}
checkpoint: {at_release: true}
