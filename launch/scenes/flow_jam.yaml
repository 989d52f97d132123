# A grounded ice jam held 335 m above the ICS, Table 1 parameters, flow
# model alone (the paper's initial state, fig 2: "the head loss through the
# initial jam was almost 3 m"). The jam is prescribed (flow.ice.type: jam):
# a floating head thickening to a grounded toe at the virtual barrier.
#   icejam-flow --scene launch/scenes/flow_jam.yaml --standalone --out jam.h5
name: flow_jam
time: {duration: 120, dt_couple: 0.5, output_interval: 5.0}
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
gauges:
  - {name: plus_388m, chainage: 107}
  - {name: plus_330m, chainage: 165}
  - {name: plus_3m, chainage: 492}
  - {name: minus_90m, chainage: 585}
flow:
  model: preissmann
  theta: 0.6
  upstream: {discharge: 44}          # Table 1
  downstream: {type: normal_depth}
  k_p: 0.7                           # Table 1 (Beltaos 1995)
  floe: {diameter: 2.6, thickness: 0.6}  # Table 1 -> d_s = 6 V / S = 1.298 m
  ice_manning_n: 0.06
  ice:
    type: jam
    elevation: bed                   # bottom/top measured above the local bed
    # chainage m, bottom m, top m, porosity
    table: [[20, 2.6, 4.0, 0.45], [80, 2.2, 4.1, 0.45], [130, 1.0, 4.3, 0.42],
            [150, -0.05, 4.4, 0.40], [160, -0.05, 4.6, 0.40]]
