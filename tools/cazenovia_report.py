#!/usr/bin/python3
"""The paper's statements on its Cazenovia ice run, measured on a run's
results.h5 the way the paper means them (docs/cazenovia.md).

    /usr/bin/python3 tools/cazenovia_report.py results.h5 [--release T]
        [--gauges UP DOWN] [--wave-rise 0.05]

The release time is the file's attribute barrier_removed_at (a run restarted
from the release checkpoint starts there: its first row), or --release T.
Prints, each from icejam_py.analysis:
  - at the release: the accumulation (head and toe: the first and last
    section whose ice covers half the width), the head loss through it (stage
    one section above its head less the stage one section below its toe) and
    between the two gauges (+388 and +330 m from the ICS);
  - the leading floes at the ICS: the first ice row with ice in a section at
    or below 5 m above the piers, in seconds after the release;
  - the ice held at the piers at the end (volume within 25 m above them, in
    floes of the mean volume) and the piers carrying load;
  - the upstream wave: at each gauge, the first time after the stage's lowest
    value after the leading floes reach the ICS (where the wave starts) at
    which it stands wave_rise above it;
  - peak force along x on each pier and on all of them, peak moment averaged
    over the central five piers (Fig. 5), with their times;
  - the largest energy budget error and the largest ice momentum residual
    against the largest force on the ice mass (Fig. 6).
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from icejam_py import analysis, results  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results")
    ap.add_argument("--release", type=float, default=None, help="release time (s), if the file has none")
    ap.add_argument("--gauges", nargs=2, default=["ICS_plus_388m", "ICS_plus_330m"])
    ap.add_argument("--wave-rise", type=float, default=0.05, help="rise (m) that marks the wave's arrival")
    a = ap.parse_args()
    try:
        r = results.Results(a.results)
    except OSError as e:
        print(f"cazenovia_report: {a.results}: {e}", file=sys.stderr)
        return 2
    tr = a.release
    if tr is None:
        t = r.attrs.get("barrier_removed_at")
        tr = float(t) if t is not None and np.isfinite(t) else None
    if tr is None:
        print(f"cazenovia_report: {a.results}: no barrier_removed_at attribute: give --release T",
              file=sys.stderr)
        return 2
    x_ics = analysis.ics_chainage(r)
    if x_ics is None:
        print(f"cazenovia_report: {a.results}: no piers", file=sys.stderr)
        return 2
    print(f"release at t = {tr:g} s; ICS at chainage {x_ics:g} m")

    j = analysis.jam_at(r, tr)
    if j is None:
        print("at the release: no accumulation (no section half covered)")
    else:
        print(f"at the release (ice row t = {j['time']:g} s): accumulation {j['head']:.0f}-{j['toe']:.0f} m, "
              f"{j['floes']:.0f} floes of ice, head loss through it {j['head_loss']:.2f} m "
              f"(stage {j['stage_above']:.2f} m at {j['x_above']:.0f} m, {j['stage_below']:.2f} m at "
              f"{j['x_below']:g} m)")
    up, dn = (r.gauges.get(g) for g in a.gauges)
    if up is not None and dn is not None:
        k = int(np.argmin(np.abs(r.flow.time - tr)))
        print(f"  head loss {a.gauges[0]} - {a.gauges[1]}: {up.stage[k]:.2f} - {dn.stage[k]:.2f} = "
              f"{up.stage[k] - dn.stage[k]:.2f} m (t = {r.flow.time[k]:g} s)")

    ta = analysis.first_ice_below(r, x_ics - 5.0, tr)
    print("leading floes at the ICS: " + (f"t = {ta:g} s, {ta - tr:.0f} s after the release" if ta is not None
                                          else "never (no ice within 5 m above the piers)"))
    held, loaded = analysis.ice_at_piers(r, x_ics, upstream=25.0)
    print(f"at the end (t = {r.ice.time[-1]:g} s): {held:.0f} floes of ice within 25 m above the piers; "
          f"{loaded} of {r.forces.piers.shape[1]} piers loaded")

    for g in a.gauges:
        gs = r.gauges.get(g)
        if gs is None:
            print(f"wave: no gauge {g}")
            continue
        # the wave starts at the ICS when the leading floes arrive there: the
        # lowest stage is sought from then on (before it the released jam
        # itself passes the gauges near its initial toe)
        w = analysis.wave_arrival(r.flow.time, gs.stage, ta if ta is not None else tr, a.wave_rise)
        if w is None:
            print(f"wave at {g}: no rise of {a.wave_rise} m after its lowest stage")
        else:
            print(f"wave at {g} (chainage {gs.chainage:g} m): lowest {w['low']:.2f} m at {w['t_low']:g} s, "
                  f"+{a.wave_rise:g} m at t = {w['t']:g} s ({w['t'] - tr:.0f} s after the release), "
                  f"highest {w['high']:.2f} m at {w['t_high']:g} s")

    tf, F = r.forces.time, r.forces.piers[:, :, 0]
    tot = F.sum(axis=1)
    kt = int(np.argmax(tot))
    print(f"peak force along x on all piers: {tot[kt] / 1e3:.1f} kN at t = {tf[kt]:g} s")
    for p in analysis.pier_order(r):
        kp = int(np.argmax(F[:, p]))
        print(f"  pier {p} (y = {r.structure.pier_position[p, 1]:+.1f} m): {F[kp, p] / 1e3:.1f} kN at {tf[kp]:g} s")
    tm, mm, piers = analysis.pier_mean_moment(r)
    km = int(np.argmax(mm))
    mx = r.forces.pier_moment.max()
    print(f"peak moment averaged over piers {piers}: {mm[km] / 1e3:.1f} kN m at t = {tm[km]:g} s; "
          f"largest on one pier {mx / 1e3:.1f} kN m")
    err = np.nanmax(np.abs(r.energy.error)) if r.energy.error is not None else np.nan
    fam = analysis.ice_forces(r)
    fmax = max(np.nanmax(np.abs(v)) for k, v in fam.items() if k not in ("residual", "momentum_rate", "sum"))
    res = np.nanmax(np.abs(r.forces.ice["residual"])) if "residual" in r.forces.ice else np.nan
    print(f"energy budget error at most {100 * err:.2f} %; ice momentum residual at most {res:.3g} N "
          f"({res / fmax:.2g} of the largest force on the ice, {fmax / 1e6:.2f} MN)")
    r.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
