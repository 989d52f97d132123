# The flow model alone on the paper's surveyed reach (cazenovia_survey.csv,
# 830 m): the initial ice jam held behind the temporary barrier 335 m above
# the ICS (paper section 7, fig 2; "the head loss through the initial jam was
# almost 3 m": here 3.6 m with this prescribed thickness profile), Table 1
# discharge and k_p. The jam is prescribed (flow.ice.type: jam, fixed).
#   icejam-flow --scene launch/scenes/flow_cazenovia_jam.yaml --standalone --out caz_jam.h5
name: flow_cazenovia_jam
seed: 1
time: {duration: 120, dt_couple: 0.5, output_interval: 5.0}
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
  model: preissmann
  upstream: {hydrograph: [[0, 44]]}
  downstream: {type: normal_depth, slope: 0.001}
  ice:
    type: jam
    elevation: bed
    table: [[150, 2.0, 3.4, 0.45], [300, 1.0, 3.8, 0.42], [376, -0.05, 4.4, 0.40], [385, -0.05, 4.6, 0.40]]
