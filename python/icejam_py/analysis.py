"""The quantities the figures plot, computed from a Results (tools/figures.py
draws them; tests/python checks them against hand computations)."""
import numpy as np

# the paper's Fig 4 gauges: metres upstream of the ICS (negative: downstream)
FIG4_OFFSETS = (-90.0, 3.0, 330.0, 388.0)


def scene_dict(r):
    """The run's scene (YAML text of the file's `scene` attribute) as a dict;
    {} when there is none or python3-yaml is missing. Parsed once per file."""
    if getattr(r, "_scene_dict", None) is None:
        d = {}
        try:
            import yaml
            d = yaml.safe_load(r.scene or "") or {}
        except ImportError:
            pass
        except yaml.YAMLError:
            d = {}
        r._scene_dict = d if isinstance(d, dict) else {}
    return r._scene_dict


def ics_chainage(r):
    """Chainage of the ice-control structure: the mean x of the pier bases
    (None without piers)."""
    p = r.structure.pier_position
    if p is None or not len(p):
        return None
    return float(np.mean(p[:, 0]))


def barrier_chainage(r):
    """Chainage of the temporary barrier from the scene (None without one)."""
    b = (scene_dict(r).get("structure") or {}).get("barrier")
    if isinstance(b, dict) and "chainage" in b:
        return float(b["chainage"])
    return None


def pier_order(r):
    """Pier indices sorted by y (left bank, y > 0, first)."""
    p = r.structure.pier_position
    return list(np.argsort(-p[:, 1], kind="stable")) if p is not None else []


def five_piers(npier):
    """The paper averages the moment over five of the nine piers and does not
    say which: the central five (all of them when there are five or fewer)."""
    if npier <= 5:
        return list(range(npier))
    a = (npier - 5) // 2
    return list(range(a, a + 5))


def pier_mean_moment(r, piers=None):
    """(time, moment averaged over the given piers, the piers): the paper's
    Fig 5, the moment about the transverse axis at the pier base of the
    streamwise force (N m)."""
    m = r.forces.pier_moment
    if m is None:
        raise ValueError("the results file holds no pier moments (no piers, or no DEM)")
    if piers is None:
        piers = five_piers(m.shape[1])
    bad = [p for p in piers if not 0 <= p < m.shape[1]]
    if bad:
        raise ValueError(f"pier index {bad} out of 0..{m.shape[1] - 1}")
    return r.forces.time, m[:, piers].mean(axis=1), list(piers)


def ice_forces(r):
    """{name: x component [nt]} of every force on the ice mass, the momentum
    rate and the residual (Fig 6), in N; 'sum' is the sum of the forces."""
    fam = r.forces.ice
    forces = [k for k in fam if k not in ("momentum_rate", "residual")]
    out = {k: fam[k][:, 0] for k in fam}
    if forces:
        out["sum"] = np.sum([fam[k][:, 0] for k in forces], axis=0)
    return out


def stage_at(r, x):
    """Stage series [nt] at chainage x, linear between the two sections
    around it (as the exporter's gauges)."""
    xs = r.sections.chainage
    st = r.flow.stage
    if st is None:
        raise ValueError("the results file holds no flow states")
    if not xs[0] <= x <= xs[-1]:
        raise ValueError(f"chainage {x} m outside the reach {xs[0]}..{xs[-1]} m")
    i = int(np.clip(np.searchsorted(xs, x) - 1, 0, len(xs) - 2))
    w = (x - xs[i]) / (xs[i + 1] - xs[i])
    return st[:, i] * (1 - w) + st[:, i + 1] * w


def fig4_series(r, offsets=FIG4_OFFSETS):
    """[(label, chainage, stage [nt])] at the paper's Fig 4 positions relative
    to the ICS (a gauge within 1.5 m of one is named; positions outside the
    reach are left out)."""
    x0 = ics_chainage(r)
    if x0 is None:
        raise ValueError("no piers: the Fig 4 positions are relative to the ICS")
    out = []
    xs = r.sections.chainage
    for off in offsets:
        x = x0 - off
        if not xs[0] <= x <= xs[-1]:
            continue
        label = f"{off:+.0f} m"
        for g in r.gauges.values():
            if abs(g.chainage - x) <= 1.5:
                label += f" ({g.name})"
        out.append((label, x, stage_at(r, x)))
    return out


def no_ice_reason(r):
    """Why there is no ice to draw (None when there is): no ice rows, or no
    section with ice in any row."""
    top, bot = r.ice.top, r.ice.bottom
    if top is None or bot is None or not len(top):
        return "the results file holds no ice states (the DEM did not run or ended before the first window)"
    has = np.isfinite(top) & np.isfinite(bot) & (top > bot + 1e-6)
    if not has.any():
        return f"none of the {len(top)} ice states has ice in any section"
    return None


def profile_rows(r, times):
    """Ice rows nearest to each requested time (s): [(row, t_row)], in the
    order asked, duplicates dropped."""
    ti = r.ice.time
    rows = []
    for t in times:
        k = int(np.argmin(np.abs(ti - t)))
        if k not in [a for a, _ in rows]:
            rows.append((k, float(ti[k])))
    return rows


def default_times(r, n=4):
    """n times spread over the ice rows (first and last included)."""
    ti = r.ice.time
    if ti is None or not len(ti):
        return []
    return list(np.linspace(ti[0], ti[-1], n))


def plan_extent(x, pad=10.0, keep=()):
    """x range of a plan view: the floes (x, m) with a pad, widened to hold
    the chainages in keep (piers, barrier) when they are near."""
    lo, hi = float(np.min(x)), float(np.max(x))
    for k in keep:
        if k is not None and lo - 60 <= k <= hi + 60:
            lo, hi = min(lo, k), max(hi, k)
    return lo - pad, hi + pad


def release_snapshot(r):
    """The snapshot at the barrier's release (the first one at or after it),
    else the first snapshot: the paper's Fig 2 (initial ice conditions)."""
    t = r.attrs.get("barrier_removed_at")
    ts = r.floes.time
    if t is not None and np.isfinite(t) and len(ts):
        after = np.nonzero(ts >= t - 1e-9)[0]
        if len(after):
            return int(after[0])
    return 0


def _floe_volume(r, k):
    """Mean volume of a floe (m3): the ice in the reach over the floe count at
    ice row k (the DEM's count nearest in time)."""
    n = r.dem.nfloes
    if n is None or not len(n):
        return np.nan
    kd = int(np.argmin(np.abs(r.energy.time - r.ice.time[k]))) if r.energy.time is not None else -1
    nf = float(n[kd])
    return float(np.nansum(r.ice.volume[k])) / nf if nf > 0 else np.nan


def jam_at(r, t, cover=0.5):
    """The accumulation at ice row nearest t: head and toe (first and last
    section whose ice covers at least `cover` of the width), its ice in floes,
    and the head loss through it (stage one section above the head less the
    stage one section below the toe, flow row nearest t). None when no
    section is so covered."""
    k = int(np.argmin(np.abs(r.ice.time - t)))
    c = r.ice.coverage[k]
    on = np.nonzero(np.isfinite(c) & (c >= cover))[0]
    if not len(on):
        return None
    xs = r.sections.chainage
    h, e = int(on[0]), int(on[-1])
    a, b = max(h - 1, 0), min(e + 1, len(xs) - 1)
    kf = int(np.argmin(np.abs(r.flow.time - t)))
    st = r.flow.stage[kf]
    vol = float(np.nansum(r.ice.volume[k, h:e + 1]))
    return {"time": float(r.ice.time[k]), "head": float(xs[h]), "toe": float(xs[e]),
            "floes": vol / _floe_volume(r, k), "x_above": float(xs[a]), "x_below": float(xs[b]),
            "stage_above": float(st[a]), "stage_below": float(st[b]),
            "head_loss": float(st[a] - st[b])}


def first_ice_below(r, x, t0):
    """First ice time at or after t0 with ice (volume > 0) in a section at or
    below chainage x (None if never)."""
    xs = r.sections.chainage
    cols = xs >= x
    rows = np.nonzero((r.ice.time >= t0 - 1e-9) & (np.nansum(r.ice.volume[:, cols], axis=1) > 0))[0]
    return float(r.ice.time[rows[0]]) if len(rows) else None


def ice_at_piers(r, x_ics, upstream=25.0, row=-1):
    """(ice within `upstream` m above the ICS and 5 m below it, in floes of
    the mean volume; the number of piers whose force along x at the same time
    exceeds 1 kN), at ice row `row`."""
    xs = r.sections.chainage
    cols = (xs >= x_ics - upstream) & (xs <= x_ics + 5.0)
    k = row % len(r.ice.time)
    held = float(np.nansum(r.ice.volume[k, cols])) / _floe_volume(r, k)
    kf = int(np.argmin(np.abs(r.forces.time - r.ice.time[k])))
    loaded = int(np.sum(r.forces.piers[kf, :, 0] > 1e3))
    return held, loaded


def wave_arrival(t, stage, t0, rise):
    """The positive wave at a gauge: after t0 the stage's lowest value, then
    the first time it stands `rise` above it (None if it never does); with the
    highest stage after that."""
    m = np.nonzero(t >= t0 - 1e-9)[0]
    if not len(m):
        return None
    tt, ss = t[m], stage[m]
    kl = int(np.argmin(ss))
    up = np.nonzero(ss[kl:] >= ss[kl] + rise)[0]
    if not len(up):
        return None
    ka = kl + int(up[0])
    kh = kl + int(np.argmax(ss[kl:]))
    return {"t_low": float(tt[kl]), "low": float(ss[kl]), "t": float(tt[ka]),
            "t_high": float(tt[kh]), "high": float(ss[kh])}
