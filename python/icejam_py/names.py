"""Every results.h5 name the package reads, with its unit: the one table.

A dataset renamed in the writer (common/ij_h5.h, tools/export_h5.c) is one line
here. Keys are the package's names (group.field); values the HDF5 path and the
SI unit of docs/outputs.md. A unit attribute on the dataset, when the file has
one, takes precedence over the table (Results.units says which was used).
"""

# fixed datasets: key -> (path, unit)
DATASETS = {
    "sections.chainage": ("/sections/chainage", "m"),
    "sections.z_bed": ("/sections/z_bed", "m"),
    "sections.width": ("/sections/width", "m"),
    "sections.y_left": ("/sections/y_left", "m"),
    "sections.y_right": ("/sections/y_right", "m"),
    "flow.time": ("/flow/time", "s"),
    "flow.stage": ("/flow/stage", "m"),
    "flow.discharge": ("/flow/discharge", "m3/s"),
    "flow.velocity": ("/flow/velocity", "m/s"),
    "flow.porous_force": ("/flow/porous_force", "N/m3"),
    "flow.shear_force": ("/flow/shear_force", "N/m3"),
    "flow.slope": ("/flow/slope", "m/m"),
    "flow.water_volume": ("/flow/water_volume", "m3"),
    "flow.inflow_volume": ("/flow/inflow_volume", "m3"),
    "flow.outflow_volume": ("/flow/outflow_volume", "m3"),
    "flow.momentum": ("/flow/momentum", "kg m/s"),
    "flow.ice_impulse": ("/flow/ice_impulse", "N s"),
    "ice.time": ("/ice/time", "s"),
    "ice.bottom": ("/ice/bottom", "m"),
    "ice.top": ("/ice/top", "m"),
    "ice.porosity": ("/ice/porosity", "1"),
    "ice.volume": ("/ice/volume", "m3"),
    "ice.velocity": ("/ice/velocity", "m/s"),
    "ice.drag": ("/ice/drag", "N"),
    "ice.coverage": ("/ice/coverage", "1"),
    "forces.time": ("/forces/time", "s"),
    "forces.piers": ("/forces/piers", "N"),
    "forces.pier_moment": ("/forces/pier_moment", "N m"),
    "forces.momentum": ("/forces/momentum", "N s"),
    "energy.time": ("/energy/time", "s"),
    "energy.error": ("/energy/error", "1"),
    "dem.nfloes": ("/dem/nfloes", "1"),
    "dem.ncontacts": ("/dem/ncontacts", "1"),
    "dem.entered": ("/dem/entered", "1"),
    "dem.left": ("/dem/left", "1"),
    "dem.substeps": ("/dem/substeps", "1"),
    "dem.max_overlap": ("/dem/max_overlap", "m"),
    "structure.pier_position": ("/structure/pier_position", "m"),
    "structure.pier_radius": ("/structure/pier_radius", "m"),
}

# large, read one snapshot at a time (Floes.at)
SNAPSHOTS = {
    "floes.time": ("/floes/time", "s"),
    "floes.position": ("/floes/position", "m"),
    "floes.orientation": ("/floes/orientation", "1"),
    "floes.radii": ("/floes/radii", "m"),
}

# families: key -> (path with {} for the member, unit, members)
FAMILIES = {
    # the forces on the ice mass along x, y, z (window means)
    "forces.ice": ("/forces/ice/{}", "N", ("piers", "bed", "barrier", "drag", "porous",
                                         "pressure", "gravity_buoyancy", "momentum_rate",
                                         "residual")),
    # energy budget terms, cumulative
    "energy.terms": ("/energy/{}", "J", ("kinetic", "potential", "elastic",
                                        "dissipated_normal", "dissipated_friction",
                                        "fluid_work", "inflow", "outflow")),
}

# gauges: group of groups, each with these series and a chainage attribute
GAUGES = "/gauges"
GAUGE_SERIES = {"stage": "m", "discharge": "m3/s"}
GAUGE_CHAINAGE_ATTR = "chainage"

# per-service end counters (attributes)
RUN = "/run"
# the scene text (attribute of /)
SCENE_ATTR = "scene"
