#!/usr/bin/python3
"""Checks of python/icejam_py on a real coupled run (tests/python/test_python.sh).

    check_package.py log RUN.lcm RESULTS.h5 EXPORT COUNTS_OUT
        the log decoded by the package against the results file icejam-export
        wrote from it: the same states bit for bit, the same counts as the
        services' end messages and the exporter's counters; every name of the
        package's table present; damaged logs refused with the byte offset
    check_package.py analysis RUN.lcm RESULTS.h5
        the quantities the figures plot against hand computations
    check_package.py figures RESULTS.h5 OUTDIR SUMMARY [expect-skip]
        figures.py's files, or (expect-skip) the ice figures left out with a reason
"""
import json
import os
import struct
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from icejam_py import Log, LogError, Results, events, names  # noqa: E402
from icejam_py import analysis as an  # noqa: E402

FAILS = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILS.append(what)


def same(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


# The log's message fields and where the exporter puts them: the test's own
# statement of docs/outputs.md, independent of the package's table.
FLOW = {f: "flow." + f for f in ("stage", "discharge", "velocity", "porous_force", "shear_force",
                                  "slope", "water_volume", "inflow_volume", "outflow_volume",
                                  "momentum", "ice_impulse")}
ICE = {f: "ice." + f for f in ("bottom", "top", "porosity", "volume", "velocity", "drag", "coverage")}
DIAG = {"f_piers": "forces.ice.piers", "f_bed": "forces.ice.bed", "f_barrier": "forces.ice.barrier",
        "f_drag": "forces.ice.drag", "f_porous": "forces.ice.porous",
        "f_pressure": "forces.ice.pressure", "f_gravity_buoyancy": "forces.ice.gravity_buoyancy",
        "momentum_rate": "forces.ice.momentum_rate", "residual": "forces.ice.residual",
        "momentum": "forces.momentum", "pier_force": "forces.piers",
        "pier_moment": "forces.pier_moment", "kinetic": "energy.terms.kinetic",
        "potential": "energy.terms.potential", "elastic": "energy.terms.elastic",
        "dissipated_normal": "energy.terms.dissipated_normal",
        "dissipated_friction": "energy.terms.dissipated_friction",
        "fluid_work": "energy.terms.fluid_work", "energy_inflow": "energy.terms.inflow",
        "energy_outflow": "energy.terms.outflow", "energy_error": "energy.error",
        "nfloes": "dem.nfloes", "ncontacts": "dem.ncontacts", "entered": "dem.entered",
        "left": "dem.left", "substeps": "dem.substeps", "max_overlap": "dem.max_overlap"}


def h5(r, key):
    parts = key.split(".")
    v = getattr(r, parts[0])
    v = getattr(v, parts[1])
    return v[parts[2]] if len(parts) == 3 else v


def rows_vs_states(r, log, channel, timekey, table):
    """Every row of the results file is the log's state of the same time,
    field for field, bit for bit; as many rows as states at output times."""
    st = {m["time"]: m for m in log.states[channel].values()}
    t = h5(r, timekey)
    oi = log.hello["flow" if channel == "ICEJAM_FLOW" else "dem"]["output_interval"]
    on_grid = [tt for tt in st if abs(tt / oi - round(tt / oi)) < 1e-6]
    check(len(t) == len(on_grid), f"{channel}: {len(t)} rows of {timekey}, {len(on_grid)} states "
          f"in the log at multiples of {oi} s")
    missing = [tt for tt in t if tt not in st]
    check(not missing, f"{channel}: every row's time is a state's time in the log ({missing[:3]})")
    if missing:
        return
    for field, key in table.items():
        a = h5(r, key)
        b = np.array([st[tt][field] for tt in t])
        check(same(a, b), f"{channel}.{field} == {key} for all {len(t)} rows")


def cmd_log(lcm, res, export, counts_out):
    log = Log(lcm)
    r = Results(res)
    N = log.hello["flow"]["nsteps"]
    check(log.foreign == 0 and set(log.hello) == {"flow", "dem"},
          f"hello from flow and dem, {log.events} events, no foreign run ({log.foreign})")
    steps = {c: sorted(v) for c, v in log.states.items()}
    check(steps["ICEJAM_FLOW"] == list(range(-1, N + 1)), f"flow states -1..{N}")
    check(steps["ICEJAM_ICE"] == list(range(-1, N)), f"ice states -1..{N - 1}")
    check(steps["ICEJAM_DIAG"] == list(range(0, N)), f"diagnostics 0..{N - 1}")
    # counts: what each service says it published, what the exporter read, what we decoded
    for svc, end in log.ends.items():
        check(end["ok"] == 1, f"{svc} ended ok")
        for ch, n in zip(end["channel"], end["count"]):
            if ch not in log.distinct or n == 0:
                continue
            exp = r.run[svc].get("published_" + ch)
            check(n == log.distinct[ch] == exp, f"{svc} {ch}: end message {n}, decoded "
                  f"{log.distinct[ch]}, icejam-export {exp}")
    rows_vs_states(r, log, "ICEJAM_FLOW", "flow.time", FLOW)
    rows_vs_states(r, log, "ICEJAM_ICE", "ice.time", ICE)
    rows_vs_states(r, log, "ICEJAM_DIAG", "forces.time", DIAG)
    # gauges: the hello's names and chainages
    h = log.hello["flow"]
    check(sorted(h["gauge_name"]) == sorted(r.gauges) and all(
        r.gauges[g].chainage == x for g, x in zip(h["gauge_name"], h["gauge_chainage"])),
        "gauges: the hello's names and chainages")
    for f in ("chainage", "z_bed", "width", "y_left", "y_right"):
        check(same(h[f], getattr(r.sections, f)), f"hello.{f} == sections.{f}")
    # floe snapshots
    fl = [log.states["ICEJAM_FLOES"][k] for k in sorted(log.states["ICEJAM_FLOES"])]
    check(len(fl) == len(r.floes) and same([m["time"] for m in fl], r.floes.time),
          f"{len(fl)} floe snapshots, the same times")
    ok = True
    for k, m in enumerate(fl):
        s = r.floes.at(k)
        ok &= m["nf"] == len(s.position) and same(m["position"], s.position) and \
            same(m["orientation"], s.orientation) and same(np.stack([m["r1"], m["r2"]], 1), s.radii)
    check(ok, "every snapshot's floes: positions, orientations, radii bit for bit")
    check(same(fl[0]["pier_position"], r.structure.pier_position) and
          same(fl[0]["pier_radius"], r.structure.pier_radius), "pier positions and radii")
    # every name the package reads exists in a coupled run's file (a rename in
    # the writer must be one line in names.py, and this says which)
    absent = [k for k, (p, _) in {**names.DATASETS, **names.SNAPSHOTS}.items() if p not in r._f]
    absent += [f"{k}.{m}" for k, (p, _, ms) in names.FAMILIES.items() for m in ms
               if p.format(m) not in r._f]
    check(not absent, f"every name of icejam_py/names.py in the file (absent: {absent})")
    with open(counts_out, "w") as fh:
        for ch in sorted(log.per_channel):
            if ch.startswith("ICEJAM_"):
                fh.write(f"{ch} {log.per_channel[ch]}\n")
    # damaged logs
    data = open(lcm, "rb").read()
    evs = list(events(lcm))
    cut = evs[len(evs) // 2]
    T = os.path.dirname(counts_out)
    trunc = os.path.join(T, "truncated.lcm")
    open(trunc, "wb").write(data[:cut.offset + 40])
    try:
        Log(trunc)
        check(False, "a truncated log is refused")
    except LogError as e:
        check(f"byte {cut.offset}" in str(e) and "truncated" in str(e),
              f"a truncated log is refused: {e}")
    dmg = []
    n = sum(1 for _ in events(trunc, strict=False, damage=dmg))
    check(n == len(evs) // 2 and len(dmg) == 1, f"not strict: the {n} events before the cut, and why")
    rc = subprocess.run([export, trunc, os.path.join(T, "truncated.h5")], capture_output=True).returncode
    check(rc == 3, f"icejam-export also calls the truncated log incomplete (exit {rc})")
    bad = bytearray(data)
    at = evs[len(evs) // 3].offset
    bad[at] ^= 0xFF
    corrupt = os.path.join(T, "corrupt.lcm")
    open(corrupt, "wb").write(bytes(bad))
    try:
        Log(corrupt)
        check(False, "a log with a damaged sync word is refused")
    except LogError as e:
        check(f"byte {at}" in str(e) and "sync word" in str(e), f"a damaged sync word is refused: {e}")
    bad = bytearray(data)
    e2 = evs[len(evs) // 4]
    # its data length 9 bytes short: the message no longer decodes whole
    struct.pack_into(">i", bad, e2.offset + 24, len(e2.data) - 9)
    short = os.path.join(T, "short.lcm")
    open(short, "wb").write(bytes(bad))
    try:
        Log(short)
        check(False, "a message cut short inside the log is refused")
    except LogError as e:
        check(f"byte {e2.offset}" in str(e), f"a message cut short is refused: {e}")


def cmd_analysis(lcm, res):
    r = Results(res)
    log = Log(lcm)
    check(an.five_piers(9) == [2, 3, 4, 5, 6] and an.five_piers(5) == [0, 1, 2, 3, 4],
          "five piers: the central five of nine, all of five")
    # Fig 5 against the DEM's own messages: the mean of the five piers' moments
    # summed by hand from each diagnostic message of the row's time
    t, m, piers = an.pier_mean_moment(r)
    diag = {d["time"]: d for d in log.states["ICEJAM_DIAG"].values()}
    hand = np.array([sum(float(diag[tt]["pier_moment"][p]) for p in piers) / len(piers) for tt in t])
    err = np.max(np.abs(m - hand))
    scale = np.max(np.abs(hand))
    check(scale > 0 and err <= 1e-12 * scale,
          f"Fig 5 mean moment of piers {piers} against a hand sum over the log: {err:.3g} of {scale:.3g} N m")
    # Fig 6 lists every force: their sum less the momentum rate is the DEM's
    # residual (round-off: 1e-12 of the largest term; leaving out one force,
    # e.g. gravity plus buoyancy, would miss by that force)
    fx = an.ice_forces(r)
    d = np.max(np.abs(fx["sum"] - fx["momentum_rate"] - fx["residual"]))
    big = max(np.max(np.abs(v)) for v in fx.values())
    check(d <= 1e-12 * big, f"Fig 6: sum of its forces - momentum rate = residual ({d:.3g} of {big:.3g} N)")
    check("gravity_buoyancy" in fx and np.max(np.abs(r.forces.ice["gravity_buoyancy"][:, 2])) > 0,
          "Fig 6 and forces.png carry gravity plus buoyancy")
    # Fig 4's stage at a chainage against the exporter's gauges (C, the same
    # linear rule between sections): 1e-9 m
    for g in r.gauges.values():
        e = np.max(np.abs(an.stage_at(r, g.chainage) - g.stage))
        check(e <= 1e-9, f"stage at {g.name} (x = {g.chainage} m) against the exported gauge: {e:.3g} m")
    # --times picks the nearest ice rows
    oi = log.hello["dem"]["output_interval"]
    want = [1.0, 6.05, 12.0]
    rows = an.profile_rows(r, want)
    check(len(rows) == 3 and all(abs(tk - w) <= oi / 2 + 1e-9 for (k, tk), w in zip(rows, want)),
          f"profile rows for {want}: {rows}")
    check(an.no_ice_reason(r) is None, "the run has ice to draw")
    # the plan view's extent: every floe inside, 10 m of pad, a pier row
    # within 60 m of the floes taken in
    snap = r.floes.at(-1)
    lo, hi = an.plan_extent(snap.position[:, 0], keep=(an.ics_chainage(r),))
    xmin, xmax = snap.position[:, 0].min(), snap.position[:, 0].max()
    check(lo == min(xmin, an.ics_chainage(r)) - 10 and hi == max(xmax, an.ics_chainage(r)) + 10,
          f"plan extent {lo:.1f}..{hi:.1f} m for floes {xmin:.1f}..{xmax:.1f} m and piers at "
          f"{an.ics_chainage(r):.1f} m")
    # a unit attribute on a dataset is taken over the table's
    import shutil
    import h5py
    tmp = os.path.join(os.path.dirname(os.path.abspath(res)), "units.h5")
    shutil.copy(res, tmp)
    with h5py.File(tmp, "a") as f:
        f["/flow/stage"].attrs["units"] = "ft"
    with Results(tmp) as r2:
        check(r2.units["flow.stage"] == "ft" and r2.units["flow.discharge"] == "m3/s",
              f"units: the file's attribute first ({r2.units['flow.stage']}), else the table's")
    # the upstream wave's arrival (docs/cazenovia.md) on a series whose answer
    # is known: 101 m to t = 20 s, down to 99 m at t = 40 s, then up
    # 0.01 m/s: lowest at 40 s, 0.05 m above it at 45 s, highest at the end
    tw = np.arange(0.0, 101.0)
    sw = np.where(tw <= 20, 101.0, np.where(tw <= 40, 101.0 - 0.1 * (tw - 20), 99.0 + 0.01 * (tw - 40)))
    w = an.wave_arrival(tw, sw, 10.0, 0.05)
    check(w is not None and w["t_low"] == 40 and w["t"] == 45 and w["t_high"] == 100 and abs(w["low"] - 99) < 1e-12,
          f"wave arrival on a known series: {w}")
    check(an.wave_arrival(tw, np.full_like(tw, 100.0), 0.0, 0.05) is None, "no wave on a still stage")
    # the first ice below a chainage and the accumulation, against loops over
    # the arrays
    xs = r.sections.chainage
    xm = float(xs[len(xs) // 2])
    hand = next((float(tt) for tt, v in zip(r.ice.time, r.ice.volume) if np.nansum(v[xs >= xm]) > 0), None)
    check(an.first_ice_below(r, xm, r.ice.time[0]) == hand, f"first ice at or below {xm} m: {hand}")
    j = an.jam_at(r, r.ice.time[-1])
    cov = r.ice.coverage[-1]
    on = [k for k in range(len(xs)) if np.isfinite(cov[k]) and cov[k] >= 0.5]
    if on:
        a_, b_ = max(on[0] - 1, 0), min(on[-1] + 1, len(xs) - 1)
        hl = r.flow.stage[int(np.argmin(np.abs(r.flow.time - r.ice.time[-1])))]
        check(j["head"] == xs[on[0]] and j["toe"] == xs[on[-1]] and j["head_loss"] == hl[a_] - hl[b_],
              f"accumulation {j['head']}-{j['toe']} m, head loss {j['head_loss']:.3f} m")
        nf = r.dem.nfloes[-1]
        check(abs(j["floes"] - nf * np.nansum(r.ice.volume[-1, on[0]:on[-1] + 1]) / np.nansum(r.ice.volume[-1])) < 1e-6,
              f"floes in the accumulation {j['floes']:.1f} of {nf}")
    else:
        check(j is None, "no accumulation when no section is half covered")
    x0 = an.ics_chainage(r)
    check(abs(x0 - np.mean(log.states["ICEJAM_FLOES"][min(log.states["ICEJAM_FLOES"])]["pier_position"][:, 0])) < 1e-12,
          f"ICS at {x0} m")


def cmd_figures(res, out, summ, expect_skip=False):
    s = json.load(open(summ))
    made = set(os.listdir(out))
    ice = {"ice_thickness.png", "plan_view.png", "fig2_initial_ice.png", "fig3_jam_at_ics.png"}
    flow = {"fig1_geometry.png", "fig4_hydrographs.png", "hydrographs.png", "discharge.png"}
    dem = {"fig5_moments.png", "fig6_forces.png", "forces.png", "pier_moments.png", "energy.png"}
    if expect_skip:
        check(not (made & ice), f"no ice figure without ice states ({sorted(made & ice)})")
        check(flow <= made, f"the flow figures still drawn ({sorted(flow - made)} missing)")
        why = s.get("figures_skipped", {})
        check(all("ice" in why.get(k, "") for k in ("thickness", "plan", "initial_ice", "jam")),
              f"summary.json says why: {why}")
    else:
        check((ice | flow | dem) <= made, f"every figure drawn ({sorted((ice | flow | dem) - made)} missing)")
        check(s.get("figures_skipped") == {}, f"none skipped: {s.get('figures_skipped')}")
        check(all(os.path.getsize(os.path.join(out, f)) > 20000 for f in ice | flow | dem),
              "each PNG holds more than 20 kB")


if __name__ == "__main__":
    cmd = sys.argv[1]
    {"log": cmd_log, "analysis": cmd_analysis, "figures": cmd_figures}[cmd](*sys.argv[2:])
    print(f"{len(FAILS)} failures" if FAILS else "all checks passed")
    sys.exit(1 if FAILS else 0)
