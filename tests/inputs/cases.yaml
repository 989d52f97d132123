# The bad-input corpus, run by run_inputs.py (see its header for the format).
# Each case is one thing a careless user or an attacker could give; `expect`
# is what the programs must answer: the exit code, and the file, line and key
# named, and the words that say what is wrong. Cases that overlap the unit
# tests (tests/common/test_scene.c, tests/dem/test_scene_errors.c,
# tests/dem/test_cli.sh) are not repeated here.
bases:
  # the DEM alone in still water (launch/scenes/dem_still.yaml, smaller)
  dem:
    name: bad
    seed: 2
    time: {duration: 2, dt_couple: 0.1, output_interval: 0.5, snapshot_interval: 1.0}
    channel: {shape: trapezoidal, length: 90, spacing: 3.0, slope: 0.001, z_downstream: 100.0,
              manning_n: 0.03, bottom_width: 20, side_slope: 2.0, bank_height: 4.0}
    ice:
      floe: {diameter: 2.6, thickness: 0.6, diameter_sd: 0.15, diameter_min: 2.2, diameter_max: 3.0}
      pack: {count: 20, x_min: 5, x_max: 80}
      numerics: {dt: 0.003}
    prescribed_flow: {stage: 101.2}
  # the DEM fed at the upstream end in a 1 m/s current (launch/scenes/dem_feed.yaml)
  feed:
    name: bad_feed
    seed: 9
    time: {duration: 10, dt_couple: 0.1, output_interval: 1.0, snapshot_interval: 2.0}
    channel: {shape: rectangular, length: 120, spacing: 3.0, slope: 0.001, z_downstream: 100.0,
              manning_n: 0.03, bottom_width: 20.0, bank_height: 4.0}
    ice:
      floe: {diameter: 2.6, thickness: 0.6, diameter_sd: 0.2, diameter_min: 2.0, diameter_max: 3.2}
      feed: {rate: 2.0, chainage: 6, start: 0, end: 60}
      outflow_chainage: 115
      numerics: {dt: 0.003}
    structure:
      pier_row: {count: 4, chainage: 90, spacing: 5.0, diameter: 1.0, height: 6}
    prescribed_flow: {stage: 101.5, velocity: 1.0}
  # the flow alone (launch/scenes/flow_open.yaml, shorter)
  flow:
    name: bad_flow
    time: {duration: 60, dt_couple: 1.0, output_interval: 10.0}
    channel: {shape: trapezoidal, length: 90, spacing: 3.0, slope: 0.001, z_downstream: 100.0,
              manning_n: 0.03, bottom_width: 46.8, side_slope: 2.0, bank_height: 6.0}
    gauges: [{name: up, chainage: 10}, {name: down, chainage: 80}]
    flow:
      model: preissmann
      upstream: {hydrograph: [[0, 44], [30, 60], [60, 44]]}
      downstream: {type: normal_depth}
  # flow and DEM coupled (launch/scenes/coupled_short.yaml)
  coupled:
    name: bad_coupled
    seed: 3
    time: {duration: 4, dt_couple: 0.1, output_interval: 0.5, snapshot_interval: 2.0}
    coupling: {scheme: gauss-seidel, resend_timeout: 0.5, silent_limit: 20}
    channel: {shape: rectangular, length: 150, spacing: 3.0, slope: 0.001, z_downstream: 100.0,
              manning_n: 0.03, bottom_width: 20.0, bank_height: 4.0}
    gauges: [{name: upstream_of_piers, chainage: 114}]
    flow:
      upstream: {hydrograph: [[0, 25]]}
      downstream: {type: normal_depth}
    ice:
      floe: {diameter: 2.6, thickness: 0.6}
      pack: {count: 30, x_min: 30, x_max: 90}
      numerics: {dt: 0.002}
    structure:
      pier_row: {count: 5, chainage: 120, spacing: 4.0, diameter: 1.5}
  # a surveyed channel: the case gives survey.csv (`survey`)
  survey:
    name: bad_survey
    time: {duration: 10, dt_couple: 1.0}
    channel: {shape: survey, survey: survey.csv, spacing: 3.0, manning_n: 0.03}
    flow:
      upstream: {discharge: 5}
      downstream: {type: free_outfall}

cases:
# ---- nonsense the models would run ------------------------------------------------
- {name: ice denser than water, set: {ice.density: 1500},
   expect: {exit: 1, key: ice.density, words: [does not float]}}
- {name: ice as dense as water, set: {ice.density: 1000},
   expect: {exit: 1, key: ice.density, words: [does not float]}}
- {name: water lighter than the ice, set: {ice.water_density: 850},
   expect: {exit: 1, key: ice.water_density, words: [does not float]}}
- {name: pack outside the channel, set: {ice.pack.x_min: 500, ice.pack.x_max: 600},
   expect: {exit: 1, key: ice.pack.x_min, words: [outside the channel]}}
- {name: pack front beyond the channel end, set: {ice.pack.x_max: 200},
   expect: {exit: 1, key: ice.pack.x_max, words: [beyond the channel end]}}
- {name: pack upstream of the channel, set: {ice.pack.x_min: -50, ice.pack.x_max: -10},
   expect: {exit: 1, key: ice.pack.x_min, words: [outside the channel]}}
- {name: prescribed table stage 1e300, set: {prescribed_flow: {table: [[0, 101.2, 0], [90, 1.0e+300, 0]]}},
   expect: {exit: 1, key: "prescribed_flow.table[1]", words: [stage 1e+300 m is not in]}}
- {name: prescribed table velocity 1e300, set: {prescribed_flow: {table: [[0, 101.2, 1.0e+300], [90, 101.1, 0]]}},
   expect: {exit: 1, key: "prescribed_flow.table[0]", words: [velocity 1e+300 m/s is not in]}}
- {name: prescribed table stage -1e300, set: {prescribed_flow: {table: [[0, -1.0e+300, 0]]}},
   expect: {exit: 1, key: "prescribed_flow.table[0]", words: [stage]}}
- {name: prescribed table chainage 1e300, set: {prescribed_flow: {table: [[0, 101.2, 0], [1.0e+300, 101.2, 0]]}},
   expect: {exit: 1, key: "prescribed_flow.table[1]", words: [chainage]}}
- {name: prescribed uniform stage 1e300, set: {prescribed_flow.stage: 1.0e+300},
   expect: {exit: 1, key: prescribed_flow.stage, words: [out of range]}}
- {name: prescribed uniform velocity 1e3, set: {prescribed_flow.velocity: 1000},
   expect: {exit: 1, key: prescribed_flow.velocity, words: [out of range]}}
- {name: outflow chainage negative, set: {ice.outflow_chainage: -100},
   expect: {exit: 1, key: ice.outflow_chainage, words: [outside the channel]}}
- {name: outflow chainage beyond the end, set: {ice.outflow_chainage: 1000000},
   expect: {exit: 1, key: ice.outflow_chainage, words: [outside the channel]}}
- {name: outflow upstream of the pack, set: {ice.outflow_chainage: 3},
   expect: {exit: 1, key: ice.pack.x_min, words: [every floe would leave]}}
- {name: diameter_min above diameter_max, set: {ice.floe.diameter_min: 3.0, ice.floe.diameter_max: 2.2},
   expect: {exit: 1, key: ice.floe.diameter_max, words: [below diameter_min]}}
- {name: mean diameter below diameter_min, set: {ice.floe.diameter_min: 2.8},
   expect: {exit: 1, key: ice.floe.diameter_min, words: [mean diameter]}}
- {name: mean diameter above diameter_max, set: {ice.floe.diameter_max: 2.4},
   expect: {exit: 1, key: ice.floe.diameter_max, words: [mean diameter]}}
- {name: feed start after its end, base: feed, set: {ice.feed.start: 50, ice.feed.end: 20},
   expect: {exit: 1, key: ice.feed.end, words: [not after feed.start]}}
- {name: feed start equal to its end, base: feed, set: {ice.feed.start: 20, ice.feed.end: 20},
   expect: {exit: 1, key: ice.feed.end, words: [nothing would be fed]}}
- {name: feed rate above one floe per step, base: feed, set: {ice.feed.rate: 10000},
   expect: {exit: 1, key: ice.feed.rate, words: [one floe per DEM step]}}
- {name: feed rate the channel cannot carry, base: feed, set: {ice.feed.rate: 100},
   expect: {exit: 1, key: ice.feed.rate, words: [cannot be delivered, "2 W v / (sqrt(3) (d + gap)^2)"]}}
- {name: feed rate in still water, base: feed, set: {prescribed_flow.velocity: 0},
   expect: {exit: 1, key: ice.feed.rate, words: [cannot be delivered, moving at 0 m/s]}}
- {name: feed upstream of the channel, base: feed, set: {ice.feed.chainage: -10},
   expect: {exit: 1, key: ice.feed.chainage, words: [outside]}}
- {name: feed downstream of the outflow, base: feed, set: {ice.feed.chainage: 118},
   expect: {exit: 1, key: ice.feed.chainage, words: [outflow_chainage]}}
- {name: feed over a run of 1e9 s, base: feed, set: {time.duration: 1.0e+9, time.dt_couple: 100, time.output_interval: 1.0e+8, time.snapshot_interval: null, ice.feed.end: null, ice.numerics.dt: 0.003},
   expect: {exit: 1, key: ice.feed.rate, words: [shorten the feed or give ice.max_floes]}}
- {name: pier a kilometre downstream, set: {structure: {piers: [{chainage: 1090, y: 0, diameter: 1}]}},
   expect: {exit: 1, key: "structure.piers[0].chainage", words: [outside the channel]}}
- {name: pier a kilometre to the side, set: {structure: {piers: [{chainage: 40, y: 1000, diameter: 1}]}},
   expect: {exit: 1, key: "structure.piers[0].y", words: [outside the channel]}}
- {name: second pier outside, set: {structure: {piers: [{chainage: 40, diameter: 1}, {chainage: -5, diameter: 1}]}},
   expect: {exit: 1, key: "structure.piers[1].chainage", words: [outside the channel]}}
- {name: pier row outside, base: feed, set: {structure.pier_row.chainage: 1090},
   expect: {exit: 1, key: structure.pier_row.chainage, words: [outside the channel]}}
- {name: pier row wider than the channel, base: feed, set: {structure.pier_row.count: 9},
   expect: {exit: 1, key: structure.pier_row, words: [outside the channel, banks]}}
- {name: barrier beyond the end, set: {structure: {barrier: {chainage: 500}}},
   expect: {exit: 1, key: structure.barrier.chainage, words: [outside the channel]}}
- {name: barrier upstream of the channel, set: {structure: {barrier: {chainage: -5}}},
   expect: {exit: 1, key: structure.barrier.chainage, words: [outside the channel]}}
- {name: ice density differs from flow ice_density, base: coupled, set: {ice.density: 917},
   expect: {exit: 1, key: ice.density, words: [flow.ice_density 900]}}
- {name: flow ice_density differs from the ice, base: coupled, set: {flow.ice_density: 917},
   expect: {exit: 1, key: flow.ice_density, words: [ice.density is 900]}}
- {name: water density differs between the models, base: coupled, set: {flow.water_density: 1025},
   expect: {exit: 1, key: flow.water_density, words: [same value]}}
- {name: gravity differs between the models, base: coupled, set: {ice.gravity: 9.8},
   expect: {exit: 1, key: ice.gravity, words: [same value]}}
- {name: gravity differs seen by the flow, base: coupled, set: {ice.gravity: 9.8}, args: [flow, --scene, "{scene}", --check],
   expect: {exit: 1, key: ice.gravity, words: [same value]}}
- {name: yaml tag on a number, text: "time: {duration: !!float 2, dt_couple: 0.1}\nchannel: {shape: rectangular, length: 30, slope: 0.001, manning_n: 0.03, bottom_width: 5, bank_height: 2}\n",
   expect: {exit: 1, key: time.duration, words: [YAML tag]}}
- {name: yaml local tag on a map, text: "time: !custom {duration: 2, dt_couple: 0.1}\n",
   expect: {exit: 1, key: time, words: [YAML tag '!custom']}}
- {name: yaml tag on a list, text: "time: {duration: 2, dt_couple: 0.1}\ngauges: !!seq []\n",
   expect: {exit: 1, key: gauges, words: [YAML tag]}}
- {name: yaml tag on the root, text: "--- !scene\ntime: {duration: 2, dt_couple: 0.1}\n",
   expect: {exit: 1, words: [YAML tag, "scene.yaml:"]}}
- {name: yaml anchor, text: "time: &t {duration: 2, dt_couple: 0.1}\n",
   expect: {exit: 1, key: time, words: [anchor '&t']}}
- {name: yaml alias, text: "a: 1\ntime: {duration: *x, dt_couple: 0.1}\n",
   expect: {exit: 1, words: ["scene.yaml:2:"]}}
- {name: gauge beyond a surveyed channel, base: survey, set: {gauges: [{name: g, chainage: 40}]},
   survey: "chainage,y,z\n0,-5,2\n0,0,0\n0,5,2\n30,-5,2\n30,0,-0.03\n30,5,2\n",
   expect: {exit: 1, key: "gauges[0].chainage", words: [beyond the channel end (30 m)]}}

# ---- sizes ------------------------------------------------------------------------
- {name: max_floes 1e8, set: {ice.max_floes: 100000000},
   expect: {exit: 1, key: ice.max_floes, words: [out of range]}}
- {name: snapshots of a million floes, set: {ice.max_floes: 1000000, time.duration: 100, time.snapshot_interval: 0.1},
   expect: {exit: 1, key: ice.max_floes, words: [GB of results, "floes x 56 bytes", at most 10 GB]}}
- {name: snapshots every window of a long run, base: feed, set: {time.duration: 100000, time.snapshot_interval: 0.1, ice.feed.end: 1000},
   expect: {exit: 1, key: time.snapshot_interval, words: [GB of results]}}
- {name: state rows of a long flow run, base: flow, set: {channel.length: 30000, time.duration: 1000000, time.output_interval: 1.0},
   expect: {exit: 1, key: time.output_interval, words: [GB of results, "sections x 128 bytes"]}}
- {name: message log of a long coupled run, base: coupled, set: {channel.length: 30000, structure.pier_row.chainage: 120, time.duration: 1000000, time.output_interval: 1000, time.snapshot_interval: null},
   expect: {exit: 1, key: time.dt_couple, words: [GB of message log]}}
- {name: pack count 2e6, set: {ice.pack.count: 2000000},
   expect: {exit: 1, key: ice.pack.count, words: [out of range]}}
- {name: pack count that does not fit, set: {ice.pack.count: 100000},
   args: [dem, --scene, "{scene}", --standalone, --out, "{work}/out.h5"],
   expect: {exit: 1, words: [do not fit, widen ice.pack.x_min/x_max or lower the count]}}
- {name: survey 2e7 m long, base: survey,
   survey: "chainage,y,z\n0,-5,2\n0,0,0\n0,5,2\n20000000,-5,2\n20000000,0,-0.03\n20000000,5,2\n",
   expect: {exit: 1, key: channel.spacing, words: [sections (at most 100000)]}}
- {name: survey 1e12 m long, base: survey,
   survey: "chainage,y,z\n0,-5,2\n0,0,0\n0,5,2\n1e12,-5,2\n1e12,0,-0.03\n1e12,5,2\n",
   expect: {exit: 1, key: channel.spacing, words: [sections (at most 100000)]}}
- {name: survey of a million bed points, base: survey, set: {channel.profile_points: 1000},
   survey: "chainage,y,z\n0,-5,2\n0,0,0\n0,5,2\n30000,-5,2\n30000,0,-0.03\n30000,5,2\n",
   expect: {exit: 1, key: channel.profile_points, words: [bed points (at most 4000000]}}
- {name: prismatic channel 1e7 m at 0.01 m, base: flow, set: {channel.length: 10000000, channel.spacing: 0.01},
   expect: {exit: 1, key: channel.length, words: [sections (at most]}}
- {name: windows 1e9 s at 1e-3 s, base: flow, set: {time.duration: 1.0e+9, time.dt_couple: 0.001, time.output_interval: 1.0e+8},
   expect: {exit: 1, key: time.dt_couple, words: [windows (at most]}}

# ---- time ------------------------------------------------------------------------
- {name: duration negative, set: {time.duration: -1}, expect: {exit: 1, key: time.duration, words: [out of range]}}
- {name: duration zero, set: {time.duration: 0}, expect: {exit: 1, key: time.duration, words: [must be positive]}}
- {name: duration text, set: {time.duration: long}, expect: {exit: 1, key: time.duration, words: [not a number]}}
- {name: duration a list, set: {time.duration: [1, 2]}, expect: {exit: 1, key: time.duration, words: [expected a number]}}
- {name: duration nan, text: "time: {duration: .nan, dt_couple: 0.1}\n", expect: {exit: 1, key: time.duration}}
- {name: duration infinite, text: "time: {duration: .inf, dt_couple: 0.1}\n", expect: {exit: 1, key: time.duration, words: [not a number]}}
- {name: duration above 1e9, set: {time.duration: 2.0e+9}, expect: {exit: 1, key: time.duration, words: [out of range]}}
- {name: dt_couple zero, set: {time.dt_couple: 0}, expect: {exit: 1, key: time.dt_couple, words: [out of range]}}
- {name: dt_couple above an hour, set: {time.dt_couple: 7200}, expect: {exit: 1, key: time.dt_couple, words: [out of range]}}
- {name: dt_couple missing, set: {time.dt_couple: null}, expect: {exit: 1, key: time.dt_couple, words: [required]}}
- {name: snapshot interval not a multiple, set: {time.snapshot_interval: 0.15}, expect: {exit: 1, key: time.snapshot_interval, words: [whole multiple]}}
- {name: snapshot interval negative, set: {time.snapshot_interval: -1}, expect: {exit: 1, key: time.snapshot_interval, words: [out of range]}}
- {name: output interval zero, set: {time.output_interval: 0}, expect: {exit: 1, key: time.output_interval, words: [out of range]}}
- {name: time a list, set: {time: [1, 2]}, expect: {exit: 1, key: time, words: [expected a map]}}
- {name: time unknown key, set: {time.durration: 5}, expect: {exit: 1, key: time.durration, words: [unknown key]}}

# ---- top level ---------------------------------------------------------------------
- {name: seed negative, set: {seed: -1}, expect: {exit: 1, key: seed}}
- {name: seed fraction, set: {seed: 1.5}, expect: {exit: 1, key: seed}}
- {name: seed text, set: {seed: lucky}, expect: {exit: 1, key: seed}}
- {name: name too long, set: {name: "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"}, expect: {exit: 1, key: name}}
- {name: name a map, set: {name: {a: 1}}, expect: {exit: 1, key: name}}
- {name: unknown top-level key, set: {colour: blue}, expect: {exit: 1, key: colour, words: [unknown key]}}
- {name: misspelt section, set: {structur: {barrier: {chainage: 20}}}, expect: {exit: 1, key: structur, words: [unknown key]}}
- {name: channel missing, set: {channel: null}, expect: {exit: 1, key: channel, words: [required]}}
- {name: root is a list, text: "- time\n- channel\n", expect: {exit: 1, words: ["scene.yaml:1:"]}}
- {name: root is a scalar, text: "just text\n", expect: {exit: 1, words: ["scene.yaml:1:"]}}
- {name: empty file, text: "", expect: {exit: 1, words: [empty scene file]}}
- {name: only comments, text: "# nothing\n# here\n", expect: {exit: 1, words: [empty scene file]}}
- {name: two documents, text: "time: {duration: 1, dt_couple: 0.1}\n---\ntime: {duration: 2, dt_couple: 0.1}\n", expect: {exit: 1, words: [one YAML document]}}
- {name: tab indentation, text: "time:\n\tduration: 1\n", expect: {exit: 1, words: [YAML syntax error, "scene.yaml:2"]}}
- {name: unclosed quote, text: "name: \"open\ntime: {duration: 1, dt_couple: 0.1}\n", expect: {exit: 1, words: [YAML syntax error]}}
- {name: unclosed brace, text: "time: {duration: 1, dt_couple: 0.1\n", expect: {exit: 1, words: [YAML syntax error]}}
- {name: bad indentation, text: "time:\n  duration: 1\n dt_couple: 0.1\n", expect: {exit: 1, words: [YAML syntax error]}}
- {name: key without value then list, text: "time:\n  duration: 1\n  - 2\n", expect: {exit: 1, words: [YAML syntax error]}}
- {name: binary garbage, binary_scene: "00ff13377f8081fe0a0d00", text: "", expect: {exit: 1, words: ["scene.yaml:"]}}
- {name: invalid utf-8, binary_scene: "6e616d653a20c3280a", text: "", expect: {exit: 1, words: ["scene.yaml:"]}}
- {name: complex key, text: "? [a, b]\n: 1\n", expect: {exit: 1, words: [map keys must be plain names]}}
- {name: map as a key, text: "{a: 1}: 2\n", expect: {exit: 1, words: [map keys must be plain names]}}
- {name: merge key, text: "time: {<<: {duration: 1}, dt_couple: 0.1}\n", expect: {exit: 1, key: time, words: [merge keys]}}
- {name: directive, text: "%YAML 1.1\n---\ntime: {duration: !!int 1, dt_couple: 0.1}\n", expect: {exit: 1, words: [YAML tag]}}

# ---- channel -----------------------------------------------------------------------
- {name: channel shape round, set: {channel.shape: round}, expect: {exit: 1, key: channel.shape, words: [not one of]}}
- {name: channel shape missing, set: {channel.shape: null}, expect: {exit: 1, key: channel.shape, words: [required]}}
- {name: manning n zero, set: {channel.manning_n: 0}, expect: {exit: 1, key: channel.manning_n, words: [out of range]}}
- {name: spacing zero, set: {channel.spacing: 0}, expect: {exit: 1, key: channel.spacing, words: [out of range]}}
- {name: length negative, set: {channel.length: -90}, expect: {exit: 1, key: channel.length, words: [out of range]}}
- {name: length not a multiple of spacing, set: {channel.length: 91}, expect: {exit: 1, key: channel.length, words: [whole multiple]}}
- {name: slope of one, set: {channel.slope: 1}, expect: {exit: 1, key: channel.slope, words: [out of range]}}
- {name: bottom width zero, set: {channel.bottom_width: 0}, expect: {exit: 1, key: channel.bottom_width, words: [must be positive]}}
- {name: bank height zero, set: {channel.bank_height: 0}, expect: {exit: 1, key: channel.bank_height, words: [must be positive]}}
- {name: side slope negative, set: {channel.side_slope: -1}, expect: {exit: 1, key: channel.side_slope, words: [out of range]}}
- {name: side slope missing on a trapezoid, set: {channel.side_slope: null}, expect: {exit: 1, key: channel.side_slope, words: [required]}}
- {name: side slope on a rectangle, base: feed, set: {channel.side_slope: 2}, expect: {exit: 1, key: channel.side_slope, words: [unknown key]}}
- {name: subsections zero, set: {channel.subsections: 0}, expect: {exit: 1, key: channel.subsections, words: [out of range]}}
- {name: subsections a fraction, set: {channel.subsections: 2.5}, expect: {exit: 1, key: channel.subsections, words: [whole number]}}
- {name: ice surfaces bogus, set: {channel.ice_surfaces: top}, expect: {exit: 1, key: channel.ice_surfaces, words: [not one of]}}
- {name: z downstream far below, set: {channel.z_downstream: -1.0e+5}, expect: {exit: 1, key: channel.z_downstream, words: [out of range]}}
- {name: survey key on a prismatic channel, set: {channel.survey: x.csv}, expect: {exit: 1, key: channel.survey, words: [unknown key]}}

# ---- surveys -----------------------------------------------------------------------
- {name: survey file missing, base: survey, set: {channel.survey: nowhere.csv}, expect: {exit: 1, key: channel.survey, words: [cannot read]}}
- {name: survey key missing, base: survey, set: {channel.survey: null}, expect: {exit: 1, key: channel.survey, words: [required]}}
- {name: survey a directory, base: survey, set: {channel.survey: .}, expect: {exit: 1, words: [survey]}}
- {name: survey empty, base: survey, survey: "", expect: {exit: 1, words: [survey.csv]}}
- {name: survey header only, base: survey, survey: "chainage,y,z\n", expect: {exit: 1, words: [survey.csv]}}
- {name: survey one section, base: survey, survey: "chainage,y,z\n0,-5,2\n0,0,0\n0,5,2\n", expect: {exit: 1, words: [survey.csv]}}
- {name: survey two columns, base: survey, survey: "chainage,y,z\n0,-5\n0,0\n", expect: {exit: 1, words: ["survey.csv:2"]}}
- {name: survey text value, base: survey, survey: "chainage,y,z\n0,-5,2\n0,zero,0\n0,5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, words: ["survey.csv:3"]}}
- {name: survey nan, base: survey, survey: "chainage,y,z\n0,-5,2\n0,0,nan\n0,5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, words: ["survey.csv:3"]}}
- {name: survey infinite chainage, base: survey, survey: "chainage,y,z\n0,-5,2\n0,0,0\n0,5,2\ninf,-5,2\ninf,0,0\ninf,5,2\n", expect: {exit: 1, words: ["survey.csv:5"]}}
- {name: survey chainage decreasing, base: survey, survey: "chainage,y,z\n10,-5,2\n10,0,0\n10,5,2\n0,-5,2\n0,0,0\n0,5,2\n", expect: {exit: 1, words: ["survey.csv:5"]}}
- {name: survey section of one point, base: survey, survey: "chainage,y,z\n0,-5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, words: [survey.csv]}}
- {name: survey y not increasing, base: survey, survey: "chainage,y,z\n0,5,2\n0,0,0\n0,-5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, words: ["survey.csv:3"]}}
- {name: survey bed above its banks, base: survey, survey: "chainage,y,z\n0,-5,2\n0,0,3\n0,5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, words: [cannot hold water]}}
- {name: survey flat section, base: survey, survey: "chainage,y,z\n0,-5,0\n0,0,0\n0,5,0\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, words: [cannot hold water]}}
- {name: survey elevation 1e300, base: survey, survey: "chainage,y,z\n0,-5,1e300\n0,0,0\n0,5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, words: ["survey.csv:2"]}}
- {name: survey extra column, base: survey, survey: "chainage,y,z\n0,-5,2,7\n0,0,0\n0,5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, words: ["survey.csv:2"]}}
- {name: survey profile points 2, base: survey, set: {channel.profile_points: 2}, survey: "chainage,y,z\n0,-5,2\n0,0,0\n0,5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, key: channel.profile_points, words: [out of range]}}
- {name: survey with a length key, base: survey, set: {channel.length: 30}, survey: "chainage,y,z\n0,-5,2\n0,0,0\n0,5,2\n10,-5,2\n10,0,0\n10,5,2\n", expect: {exit: 1, key: channel.length, words: [unknown key]}}
- {name: survey commented long line is a comment, base: survey, survey: "chainage,y,z\n# 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n0,-5,2\n0,0,0\n0,5,2\n10,-5,2\n10,0,0\n10,5,2\n",
   expect: {exit: 0, words: [valid]}}

# ---- ice -----------------------------------------------------------------------------
- {name: ice a list, set: {ice: [1]}, expect: {exit: 1, key: ice, words: [expected a map]}}
- {name: ice density text, set: {ice.density: heavy}, expect: {exit: 1, key: ice.density, words: [not a number]}}
- {name: ice density zero, set: {ice.density: 0}, expect: {exit: 1, key: ice.density, words: [out of range]}}
- {name: gravity negative, set: {ice.gravity: -9.81}, expect: {exit: 1, key: ice.gravity, words: [out of range]}}
- {name: floe thickness zero, set: {ice.floe.thickness: 0}, expect: {exit: 1, key: ice.floe.thickness, words: [out of range]}}
- {name: floe diameter 10 km, set: {ice.floe.diameter: 10000}, expect: {exit: 1, key: ice.floe.diameter, words: [out of range]}}
- {name: floe diameter sd negative, set: {ice.floe.diameter_sd: -0.1}, expect: {exit: 1, key: ice.floe.diameter_sd, words: [out of range]}}
- {name: floe unknown key, set: {ice.floe.radius: 1.3}, expect: {exit: 1, key: ice.floe.radius, words: [unknown key]}}
- {name: stiffness zero, set: {ice.contact: {kn: 0}}, expect: {exit: 1, key: ice.contact.kn, words: [out of range]}}
- {name: restitution zero, set: {ice.contact: {restitution: 0}}, expect: {exit: 1, key: ice.contact.restitution, words: [out of range]}}
- {name: restitution above one, set: {ice.contact: {restitution: 1.5}}, expect: {exit: 1, key: ice.contact.restitution, words: [out of range]}}
- {name: friction negative, set: {ice.contact: {mu_ice: -0.3}}, expect: {exit: 1, key: ice.contact.mu_ice, words: [out of range]}}
- {name: bed friction text, set: {ice.contact: {mu_bed: rough}}, expect: {exit: 1, key: ice.contact.mu_bed, words: [not a number]}}
- {name: drag coefficient negative, set: {ice.drag: {cd_normal: -1}}, expect: {exit: 1, key: ice.drag.cd_normal, words: [out of range]}}
- {name: shadow angle above 90, set: {ice.drag: {shadow_angle: 120}}, expect: {exit: 1, key: ice.drag.shadow_angle, words: [out of range]}}
- {name: dem dt zero, set: {ice.numerics.dt: 0}, expect: {exit: 1, key: ice.numerics.dt, words: [out of range]}}
- {name: dem dt too large for the stiffness, set: {ice.numerics.dt: 0.5}, expect: {exit: 1, words: [too large for the stiffness, use dt <=]}}
- {name: dem dt above the damped stable step, set: {ice.contact: {restitution: 0.05}, ice.numerics.dt_fraction: 1.0, ice.numerics.dt: 0.01}, expect: {exit: 1, words: [not below the stable step, damped, use dt <]}}
- {name: dt fraction zero, set: {ice.numerics.dt_fraction: 0}, expect: {exit: 1, key: ice.numerics.dt_fraction, words: [out of range]}}
- {name: max overlap two, set: {ice.numerics.max_overlap: 2}, expect: {exit: 1, key: ice.numerics.max_overlap, words: [out of range]}}
- {name: max overlap the floes cannot reach, set: {ice.numerics.max_overlap: 1.0}, expect: {exit: 1, key: ice.numerics.max_overlap, words: [deepest overlap, against a floe, below 1]}}
- {name: max overlap a thin pier cannot reach, base: feed, set: {structure.pier_row.diameter: 0.2, ice.numerics.max_overlap: 0.8}, expect: {exit: 1, key: ice.numerics.max_overlap, words: [deepest overlap, pier radius, below 0.6667]}}
- {name: threads negative, set: {ice.numerics.threads: -1}, expect: {exit: 1, key: ice.numerics.threads, words: [out of range]}}
- {name: threads 5000, set: {ice.numerics.threads: 5000}, expect: {exit: 1, key: ice.numerics.threads, words: [out of range]}}
- {name: buoyancy azimuth two, set: {ice.numerics.buoyancy_azimuth: 2}, expect: {exit: 1, key: ice.numerics.buoyancy_azimuth, words: [out of range]}}
- {name: buoyancy rim zero, set: {ice.numerics.buoyancy_rim: 0}, expect: {exit: 1, key: ice.numerics.buoyancy_rim, words: [out of range]}}
- {name: pack count negative, set: {ice.pack.count: -5}, expect: {exit: 1, key: ice.pack.count, words: [out of range]}}
- {name: pack count fraction, set: {ice.pack.count: 2.5}, expect: {exit: 1, key: ice.pack.count, words: [whole number]}}
- {name: pack count missing, set: {ice.pack.count: null}, expect: {exit: 1, key: ice.pack.count, words: [required]}}
- {name: pack x_max below x_min, set: {ice.pack.x_min: 60, ice.pack.x_max: 30}, expect: {exit: 1, key: ice.pack.x_max, words: [must exceed x_min]}}
- {name: pack gap negative, set: {ice.pack.gap: -0.1}, expect: {exit: 1, key: ice.pack.gap, words: [out of range]}}
- {name: pack margin 1 km, set: {ice.pack.margin: 1000}, expect: {exit: 1, key: ice.pack.margin, words: [out of range]}}
- {name: feed rate negative, base: feed, set: {ice.feed.rate: -2}, expect: {exit: 1, key: ice.feed.rate, words: [out of range]}}
- {name: feed rate missing, base: feed, set: {ice.feed.rate: null}, expect: {exit: 1, key: ice.feed.rate, words: [required]}}
- {name: feed velocity negative, base: feed, set: {ice.feed.velocity: -5}, expect: {exit: 1, key: ice.feed.velocity, words: [out of range]}}
- {name: feed start negative, base: feed, set: {ice.feed.start: -5}, expect: {exit: 1, key: ice.feed.start, words: [below the minimum 0]}}
- {name: max floes negative, set: {ice.max_floes: -1}, expect: {exit: 1, key: ice.max_floes, words: [out of range]}}
- {name: structure piers a map, set: {structure: {piers: {chainage: 40}}}, expect: {exit: 1, key: structure.piers, words: [expected a list]}}
- {name: structure pier a number, set: {structure: {piers: [40]}}, expect: {exit: 1, key: "structure.piers[0]", words: [a pier is a map]}}
- {name: pier height zero, set: {structure: {piers: [{chainage: 40, diameter: 1, height: 0}]}}, expect: {exit: 1, key: "structure.piers[0].height", words: [out of range]}}
- {name: pier chainage missing, set: {structure: {piers: [{diameter: 1}]}}, expect: {exit: 1, key: "structure.piers[0].chainage", words: [required]}}
- {name: piers and a pier row, set: {structure: {piers: [{chainage: 40, diameter: 1}], pier_row: {count: 2, chainage: 40, spacing: 3, diameter: 1}}}, expect: {exit: 1, key: structure.pier_row, words: [not both]}}
- {name: pier row count zero, base: feed, set: {structure.pier_row.count: 0}, expect: {exit: 1, key: structure.pier_row.count, words: [out of range]}}
- {name: pier row spacing zero, base: feed, set: {structure.pier_row.spacing: 0}, expect: {exit: 1, key: structure.pier_row.spacing, words: [out of range]}}
- {name: barrier remove_at negative, set: {structure: {barrier: {chainage: 40, remove_at: -5}}}, expect: {exit: 1, key: structure.barrier.remove_at, words: [below the minimum]}}
- {name: barrier settle time negative, set: {structure: {barrier: {chainage: 40, release: equilibrium, settle_time: -1}}}, expect: {exit: 1, key: structure.barrier.settle_time, words: [out of range]}}
- {name: prescribed flow both stage and table, set: {prescribed_flow: {stage: 101, table: [[0, 101, 0]]}}, expect: {exit: 1, key: prescribed_flow.table, words: [give either]}}
- {name: prescribed table of two columns, set: {prescribed_flow: {table: [[0, 101]]}}, expect: {exit: 1, key: "prescribed_flow.table[0]", words: [list of 3 numbers]}}
- {name: prescribed table empty, set: {prescribed_flow: {table: []}}, expect: {exit: 1, key: prescribed_flow.table, words: [no rows]}}
- {name: porous force 1e7, set: {prescribed_flow.porous_force: 1.0e+7}, expect: {exit: 1, key: prescribed_flow.porous_force, words: [out of range]}}
- {name: dem check of a flow scene, base: flow, args: [dem, --scene, "{scene}", --check], expect: {exit: 1, words: [no 'ice' section]}}

# ---- flow ----------------------------------------------------------------------------
- {name: flow model bogus, base: flow, set: {flow.model: telepathy}, expect: {exit: 1, words: [telepathy]}}
- {name: flow theta below one half, base: flow, set: {flow.theta: 0.4}, expect: {exit: 1, key: flow.theta, words: [out of range]}}
- {name: flow dt not dividing the window, base: flow, set: {flow.dt: 0.3}, expect: {exit: 1, key: flow.dt, words: [must divide]}}
- {name: flow dt above the window, base: flow, set: {flow.dt: 2}, expect: {exit: 1, key: flow.dt, words: [must divide]}}
- {name: newton tolerance zero, base: flow, set: {flow.newton: {tol: 0}}, expect: {exit: 1, key: flow.newton.tol, words: [out of range]}}
- {name: newton iterations zero, base: flow, set: {flow.newton: {max_iter: 0}}, expect: {exit: 1, key: flow.newton.max_iter, words: [out of range]}}
- {name: upstream missing, base: flow, set: {flow.upstream: null}, expect: {exit: 1, key: flow.upstream, words: [required]}}
- {name: upstream type bogus, base: flow, set: {flow.upstream.type: pump}, expect: {exit: 1, key: flow.upstream.type, words: [not one of]}}
- {name: upstream discharge and hydrograph, base: flow, set: {flow.upstream.discharge: 44}, expect: {exit: 1, key: flow.upstream, words: [exactly one of]}}
- {name: upstream neither, base: flow, set: {flow.upstream: {type: discharge}}, expect: {exit: 1, key: flow.upstream, words: [exactly one of]}}
- {name: upstream discharge zero, base: flow, set: {flow.upstream: {discharge: 0}}, expect: {exit: 1, key: flow.upstream.discharge, words: [out of range]}}
- {name: upstream discharge 1e300, base: flow, set: {flow.upstream: {discharge: 1.0e+300}}, expect: {exit: 1, key: flow.upstream.discharge, words: [out of range]}}
- {name: hydrograph time not increasing, base: flow, set: {flow.upstream.hydrograph: [[0, 44], [30, 60], [30, 44]]}, expect: {exit: 1, key: flow.upstream.hydrograph, words: [must increase]}}
- {name: hydrograph discharge 1e300, base: flow, set: {flow.upstream.hydrograph: [[0, 44], [30, 1.0e+300]]}, expect: {exit: 1, key: flow.upstream.hydrograph, words: [row 2]}}
- {name: hydrograph negative discharge, base: flow, set: {flow.upstream.hydrograph: [[0, 44], [30, -60]]}, expect: {exit: 1, key: flow.upstream.hydrograph, words: [row 2]}}
- {name: hydrograph rows of three, base: flow, set: {flow.upstream.hydrograph: [[0, 44, 1]]}, expect: {exit: 1, key: "flow.upstream.hydrograph[0]", words: [list of 2 numbers]}}
- {name: hydrograph a number, base: flow, set: {flow.upstream.hydrograph: 44}, expect: {exit: 1, key: flow.upstream.hydrograph, words: [expected a list]}}
- {name: upstream stage type without stage, base: flow, set: {flow.upstream: {type: stage}}, expect: {exit: 1, key: flow.upstream, words: [exactly one of]}}
- {name: hydrograph null, base: flow, set: {flow.upstream: {hydrograph: ~}}, expect: {exit: 1}}
- {name: downstream type bogus, base: flow, set: {flow.downstream.type: sink}, expect: {exit: 1, key: flow.downstream.type, words: [not one of]}}
- {name: downstream type missing, base: flow, set: {flow.downstream: {slope: 0.001}}, expect: {exit: 1, key: flow.downstream.type, words: [required]}}
- {name: no downstream on a flat channel, base: flow, set: {channel.slope: 0, flow.downstream: null}, expect: {exit: 1, key: flow, words: [positive channel slope]}}
- {name: normal depth slope zero, base: flow, set: {flow.downstream.slope: 0}, expect: {exit: 1, key: flow.downstream.slope, words: [out of range]}}
- {name: rating of one row, base: flow, set: {flow.downstream: {type: rating, rating: [[100, 0]]}}, expect: {exit: 1, key: flow.downstream.rating, words: [at least 2 rows]}}
- {name: rating discharge falling, base: flow, set: {flow.downstream: {type: rating, rating: [[100, 0], [101, 50], [102, 20]]}}, expect: {exit: 1, key: flow.downstream.rating, words: [must not decrease]}}
- {name: rating negative discharge, base: flow, set: {flow.downstream: {type: rating, rating: [[100, -5], [101, 50]]}}, expect: {exit: 1, key: flow.downstream.rating, words: [not in]}}
- {name: rating stage not increasing, base: flow, set: {flow.downstream: {type: rating, rating: [[101, 0], [100, 50]]}}, expect: {exit: 1, key: flow.downstream.rating, words: [must increase]}}
- {name: downstream stage 1e6, base: flow, set: {flow.downstream: {type: stage, stage: 1.0e+6}}, expect: {exit: 1, key: flow.downstream.stage, words: [out of range]}}
- {name: initial bogus word, base: flow, set: {flow.initial: dry}, expect: {exit: 1, key: flow.initial, words: [is not a state]}}
- {name: initial type bogus, base: flow, set: {flow.initial: {type: frozen}}, expect: {exit: 1, key: flow.initial.type, words: [not one of]}}
- {name: initial still without stage, base: flow, set: {flow.initial: {type: still}}, expect: {exit: 1, key: flow.initial.stage, words: [required]}}
- {name: initial dam break without at, base: flow, set: {flow.initial: {type: dam_break, stage_upstream: 103, stage_downstream: 101}}, expect: {exit: 1, key: flow.initial.at, words: [required]}}
- {name: initial profile stage 1e6, base: flow, set: {flow.initial: {type: profile, table: [[0, 1.0e+6, 44]]}}, expect: {exit: 1, key: flow.initial.table, words: [out of range]}}
- {name: initial profile chainage falling, base: flow, set: {flow.initial: {type: profile, table: [[50, 102, 44], [10, 102, 44]]}}, expect: {exit: 1, key: flow.initial.table, words: [below the row before]}}
- {name: initial profile three rows at one chainage, base: flow, set: {flow.initial: {type: profile, table: [[10, 102, 44], [10, 102, 44], [10, 102, 44]]}}, expect: {exit: 1, key: flow.initial.table, words: [a jump takes two]}}
- {name: flow ice denser than water, base: flow, set: {flow.ice_density: 1100}, expect: {exit: 1, key: flow.ice_density, words: [ice floats]}}
- {name: flow water density 100, base: flow, set: {flow.water_density: 100}, expect: {exit: 1, key: flow.water_density, words: [out of range]}}
- {name: flow gravity zero, base: flow, set: {flow.gravity: 0}, expect: {exit: 1, key: flow.gravity, words: [out of range]}}
- {name: flow ice type bogus, base: flow, set: {flow.ice: {type: slush}}, expect: {exit: 1, key: flow.ice.type, words: [not one of]}}
- {name: flow cover without thickness, base: flow, set: {flow.ice: {type: cover}}, expect: {exit: 1, key: flow.ice.thickness, words: [required]}}
- {name: flow cover ending before it starts, base: flow, set: {flow.ice: {type: cover, thickness: 0.5, from: 50, to: 20}}, expect: {exit: 1, key: flow.ice.to, words: [must be above]}}
- {name: flow cover porosity one, base: flow, set: {flow.ice: {type: cover, thickness: 0.5, porosity: 1}}, expect: {exit: 1, key: flow.ice.porosity, words: [out of range]}}
- {name: flow jam top below bottom, base: flow, set: {flow.ice: {type: jam, table: [[0, 101, 100, 0.4]]}}, expect: {exit: 1, key: flow.ice.table, words: [below bottom]}}
- {name: flow jam porosity one, base: flow, set: {flow.ice: {type: jam, table: [[0, 100, 101, 1.0]]}}, expect: {exit: 1, key: flow.ice.table, words: [porosity]}}
- {name: fv cfl two, base: flow, set: {flow.model: fv, flow.fv: {cfl: 2}}, expect: {exit: 1, key: flow.fv.cfl, words: [out of range]}}
- {name: fv order three, base: flow, set: {flow.model: fv, flow.fv: {order: 3}}, expect: {exit: 1, key: flow.fv.order, words: [out of range]}}
- {name: fv limiter bogus, base: flow, set: {flow.model: fv, flow.fv: {limiter: superbee}}, expect: {exit: 1, key: flow.fv.limiter, words: [not one of]}}
- {name: lpi exponent zero, base: flow, set: {flow.lpi: {exponent: 0}}, expect: {exit: 1, key: flow.lpi.exponent, words: [out of range]}}
- {name: porous coefficient zero, base: flow, set: {flow.k_p: 0}, expect: {exit: 1, key: flow.k_p, words: [out of range]}}
- {name: porosity cap one, base: flow, set: {flow.porosity_max: 1}, expect: {exit: 1, key: flow.porosity_max, words: [out of range]}}
- {name: flow floe thicker than wide, base: flow, set: {flow.floe: {diameter: 0.5, thickness: 0.6}}, expect: {exit: 1, key: flow.floe.diameter, words: [must exceed the thickness]}}
- {name: dry depth one metre, base: flow, set: {flow.dry_depth: 1}, expect: {exit: 1, key: flow.dry_depth, words: [out of range]}}
- {name: flow a scalar, base: flow, set: {flow: fast}, expect: {exit: 1, key: flow, words: [expected a map]}}

# ---- coupling, checkpoint, gauges -----------------------------------------------------
- {name: coupling scheme bogus, base: coupled, set: {coupling.scheme: newton}, expect: {exit: 1, key: coupling.scheme, words: [not one of]}}
- {name: resend timeout zero, base: coupled, set: {coupling.resend_timeout: 0}, expect: {exit: 1, key: coupling.resend_timeout, words: [out of range]}}
- {name: silent limit below resend timeout, base: coupled, set: {coupling.silent_limit: 0.2}, expect: {exit: 1, key: coupling.silent_limit, words: [must exceed resend_timeout]}}
- {name: implicit settings with gauss-seidel, base: coupled, set: {coupling.implicit: {tolerance: 1e-3}}, expect: {exit: 1, key: coupling.implicit, words: [need coupling.scheme, implicit]}}
- {name: implicit tolerance zero, base: coupled, set: {coupling.scheme: implicit, coupling.implicit: {tolerance: 0}}, expect: {exit: 1, key: coupling.implicit.tolerance, words: [out of range]}}
- {name: implicit max_iterations zero, base: coupled, set: {coupling.scheme: implicit, coupling.implicit: {max_iterations: 0}}, expect: {exit: 1, key: coupling.implicit.max_iterations, words: [out of range]}}
- {name: implicit reuse negative, base: coupled, set: {coupling.scheme: implicit, coupling.implicit: {reuse: -1}}, expect: {exit: 1, key: coupling.implicit.reuse, words: [out of range]}}
- {name: implicit relaxation above one, base: coupled, set: {coupling.scheme: implicit, coupling.implicit: {relaxation: 1.5}}, expect: {exit: 1, key: coupling.implicit.relaxation, words: [out of range]}}
- {name: implicit key misspelt, base: coupled, set: {coupling.scheme: implicit, coupling.implicit: {tolerence: 1e-3}}, expect: {exit: 1, key: coupling.implicit.tolerence, words: [unknown]}}
- {name: window without adaptive, base: coupled, set: {coupling.window: {tolerance: 0.01}}, expect: {exit: 1, key: coupling.window.adaptive, words: [required]}}
- {name: window adaptive without tolerance, base: coupled, set: {coupling.window: {adaptive: true, max: 0.5}}, expect: {exit: 1, key: coupling.window.tolerance, words: [required]}}
- {name: window tolerance zero, base: coupled, set: {coupling.window: {adaptive: true, tolerance: 0, max: 0.5}}, expect: {exit: 1, key: coupling.window.tolerance, words: [out of range]}}
- {name: window max not a multiple, base: coupled, set: {coupling.window: {adaptive: true, tolerance: 0.01, max: 0.25}}, expect: {exit: 1, key: coupling.window.max, words: [not a whole multiple of time.dt_couple]}}
- {name: window min below dt_couple, base: coupled, set: {coupling.window: {adaptive: true, tolerance: 0.01, min: 0.05, max: 0.5}}, expect: {exit: 1, key: coupling.window.min, words: [not a whole multiple of time.dt_couple]}}
- {name: window max below min, base: coupled, set: {coupling.window: {adaptive: true, tolerance: 0.01, min: 0.5, max: 0.2}}, expect: {exit: 1, key: coupling.window.max, words: [shorter than min]}}
- {name: window keys with fixed windows, base: coupled, set: {coupling.window: {adaptive: false, max: 0.5}}, expect: {exit: 1, key: coupling.window.max, words: [only with adaptive]}}
- {name: window adaptive with jacobi, base: coupled, set: {coupling.scheme: jacobi, coupling.window: {adaptive: true, tolerance: 0.01, max: 0.5}}, expect: {exit: 1, key: coupling.window.adaptive, words: [gauss-seidel]}}
- {name: window grow below one, base: coupled, set: {coupling.window: {adaptive: true, tolerance: 0.01, max: 0.5, grow: 0.5}}, expect: {exit: 1, key: coupling.window.grow, words: [out of range]}}
- {name: window adaptive without a flow partner, base: dem, set: {coupling: {window: {adaptive: true, tolerance: 0.01, max: 0.5}}}, expect: {exit: 1, key: coupling.window.adaptive, words: [needs an `ice` section and no prescribed_flow]}}
- {name: checkpoint interval negative, set: {checkpoint: {interval: -1}}, expect: {exit: 1, key: checkpoint.interval, words: [out of range]}}
- {name: restart perturbation one, set: {checkpoint: {restart_perturbation: 1}}, expect: {exit: 1, key: checkpoint.restart_perturbation, words: [out of range]}}
- {name: checkpoint at release a word, set: {checkpoint: {at_release: maybe}}, expect: {exit: 1, key: checkpoint.at_release}}
- {name: gauge name with a space, base: flow, set: {"gauges[0].name": "up stream"}, expect: {exit: 1, key: "gauges[0].name", words: [letters, digits]}}
- {name: gauge name with a slash, base: flow, set: {"gauges[0].name": "../up"}, expect: {exit: 1, key: "gauges[0].name", words: [HDF5 group]}}
- {name: gauge name twice, base: flow, set: {"gauges[1].name": up}, expect: {exit: 1, key: "gauges[1].name", words: [given twice]}}
- {name: gauge chainage negative, base: flow, set: {"gauges[0].chainage": -1}, expect: {exit: 1, key: "gauges[0].chainage", words: [out of range]}}
- {name: gauge a number, base: flow, set: {gauges: [7]}, expect: {exit: 1, key: "gauges[0]", words: [each gauge is a map]}}
- {name: gauge without a name, base: flow, set: {gauges: [{chainage: 10}]}, expect: {exit: 1, key: "gauges[0].name", words: [required]}}

# ---- command lines ------------------------------------------------------------------------
- {name: dem without arguments, kind: cli, args: [dem], expect: {exit: 2, words: [usage]}}
- {name: dem scene that does not exist, kind: cli, args: [dem, --scene, "{work}/nowhere.yaml", --check], expect: {exit: 1, words: [nowhere.yaml, cannot read]}}
- {name: dem standalone without out, kind: cli, args: [dem, --scene, "{scene}", --standalone], expect: {exit: 2, words: [--out]}}
- {name: dem standalone and check, kind: cli, args: [dem, --scene, "{scene}", --standalone, --check], expect: {exit: 2, words: [exclude each other]}}
- {name: dem restart standalone, kind: cli, args: [dem, --scene, "{scene}", --standalone, --out, "{work}/o.h5", --restart, "{work}"], expect: {exit: 2, words: [--restart is for coupled runs]}}
- {name: dem restart from nothing, kind: cli, args: [dem, --scene, "{scene}", --check, --restart, "{work}/none"], expect: {exit: 1, words: [none]}}
- {name: dem out into a missing folder, kind: cli, args: [dem, --scene, "{scene}", --standalone, --out, "{work}/no/such/dir/o.h5"], expect: {exit: 1, words: [o.h5]}}
- {name: dem two scenes, kind: cli, args: [dem, --scene, "{scene}", --scene, "{scene}", --check], expect: {exit: 2, words: [given twice]}}
- {name: flow two models, kind: cli, base: flow, args: [flow, --scene, "{scene}", --model, fv, --model, diffusive, --check], expect: {exit: 2, words: [given twice]}}
- {name: dem positional argument, kind: cli, args: [dem, "{scene}", --check], expect: {exit: 2}}
- {name: flow without arguments, kind: cli, args: [flow], expect: {exit: 2, words: [usage]}}
- {name: flow model missing its value, kind: cli, base: flow, args: [flow, --scene, "{scene}", --check, --model], expect: {exit: 2}}
- {name: flow model unknown on the command line, kind: cli, base: flow, args: [flow, --scene, "{scene}", --model, nope, --check], expect: {exit: 2, words: [unknown model 'nope']}}
- {name: flow unknown option, kind: cli, base: flow, args: [flow, --scene, "{scene}", --fast], expect: {exit: 2, words: [--fast]}}
- {name: flow standalone without out, kind: cli, base: flow, args: [flow, --scene, "{scene}", --standalone], expect: {exit: 2, words: [--out]}}
- {name: flow check of a scene without flow, kind: cli, args: [flow, --scene, "{scene}", --check], expect: {exit: 1, words: [flow]}}
- {name: flow scene a directory, kind: cli, args: [flow, --scene, "{work}", --check], expect: {exit: 1, words: [a directory]}}
- {name: export without arguments, kind: cli, args: [export], expect: {exit: 1, words: [usage]}}
- {name: export log that does not exist, kind: cli, args: [export, "{work}/none.lcm", "{work}/o.h5"], expect: {exit: 1, words: [none.lcm]}}
- {name: export a text file as the log, kind: cli, args: [export, "{scene}", "{work}/o.h5"], expect: {exit: 1, words: [scene.yaml]}}
- {name: export an empty log, kind: cli, text: "", args: [export, "{scene}", "{work}/o.h5"], expect: {exit: 1}}
- {name: export output interval negative, kind: cli, args: [export, a.lcm, b.h5, --output-interval, "-1"], expect: {exit: 1, words: [output-interval '-1']}}
- {name: export output interval 1e10, kind: cli, args: [export, a.lcm, b.h5, --output-interval, "1e10"], expect: {exit: 1, words: [output-interval '1e10']}}
- {name: export output interval missing, kind: cli, args: [export, a.lcm, b.h5, --output-interval], expect: {exit: 1, words: [output-interval]}}
- {name: export unknown option, kind: cli, args: [export, --verbose, a.lcm, b.h5], expect: {exit: 1, words: [--verbose]}}
- {name: export three files, kind: cli, args: [export, a.lcm, b.h5, c.h5], expect: {exit: 1}}

# ---- inputs that must pass (the checks refuse nothing sound) ---------------------------------
- {name: the dem base passes, expect: {exit: 0, words: [valid]}}
- {name: the feed base passes, base: feed, expect: {exit: 0, words: [valid]}}
- {name: the flow base passes, base: flow, expect: {exit: 0}}
- {name: the coupled base passes, base: coupled, expect: {exit: 0, words: [valid]}}
- {name: the coupled base passes the flow check, base: coupled, args: [flow, --scene, "{scene}", --check], expect: {exit: 0}}
- {name: equal densities given twice pass, base: coupled, set: {ice.density: 917, flow.ice_density: 917}, expect: {exit: 0}}
- {name: a survey with comments and CRLF passes, base: survey, survey: "# surveyed 2026\r\nchainage,y,z\r\n0,-5,2\r\n0,0,0\r\n0,5,2\r\n\r\n10,-5,2 # left bank\r\n10,0,-0.01\r\n10,5,2\r\n", expect: {exit: 0}}
