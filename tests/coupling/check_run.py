#!/usr/bin/python3
"""Checks of a coupled run's results.h5 (tests/coupling/test_real.sh).

  check_run.py balance RESULTS.h5 SCHEME   water mass, ice impulse, ice momentum, jam
  check_run.py same A.h5 B.h5               bit-identical results (loss vs no loss)
  check_run.py replay RUN.h5 REPLAY.h5      open-loop replay reproduces the flow
  check_run.py release RESULTS.h5 BARRIER_X FLOW_TOL FORCE_TOL SETTLE
                                            the barrier went on the equilibrium
                                            criterion, recomputed from the output
  check_run.py front FV.h5 PM.h5 PM_ERROR B M RHO_I/RHO_W T_RELEASE
                                            a fast ice run (test_fast_front.sh):
                                            fv runs it, the four-point model
                                            refuses where and when it turns
                                            transcritical
"""
import sys

import h5py
import numpy as np

fails = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        fails.append(what)


def balance(path, scheme):
    f = h5py.File(path, "r")
    dt = float(f.attrs["dt_couple"])
    # 1. Water mass: V(t) - V(0) = integral of Q_up - integral of Q_down. The
    # flow model keeps both sides with the same theta rule, so they agree to
    # rounding; 1e-9 of the reach volume allows for Newton's tolerance on
    # ~100 windows and nothing else (a lost or double-counted window of inflow,
    # ~2.5 m^3, would be 1e-3 of it).
    V = f["flow/water_volume"][()]
    net = (f["flow/inflow_volume"][()] - f["flow/inflow_volume"][0]) - (
        f["flow/outflow_volume"][()] - f["flow/outflow_volume"][0])
    err = np.abs((V - V[0]) - net).max()
    check(err <= 1e-9 * V[0], f"water mass closes: max |dV - (in - out)| = {err:.3g} m^3 "
          f"(tol {1e-9 * V[0]:.3g})")
    # 2. Impulse, window by window: what the water gave the ice in window k
    # through the drag source of its momentum equation (flow side: -sum_i
    # drag_i dt of the ice it applied) equals the water drag (eq 6) the ice
    # received (DEM side: window mean times dt). The porous force is not in
    # it: the flow takes it from the water through its seepage friction. Gauss-Seidel: the flow's window k uses the ice of window k;
    # jacobi: of window k-1 (the initial ice, drag 0, for k = 0). Both sides
    # are sums of the same doubles in another order: relative 1e-9.
    J = f["flow/ice_impulse"][()][1:]                  # windows 0..N-1
    Fw = f["forces/ice/drag"][()][:, 0] * dt
    if scheme == "jacobi":
        want = np.concatenate([[0.0], Fw[:-1]])
    else:
        want = Fw
    scale = np.abs(Fw).max()
    d = np.abs(J - want).max()
    check(scale > 0 and d <= 1e-9 * scale,
          f"impulse water->ice = ice<-water every window ({scheme}): max diff {d:.3g} N s "
          f"of {scale:.3g}")
    # The DEM's section drag (what the flow receives) sums to its force diagnostics.
    drag = f["ice/drag"][()][1:].sum(axis=1)
    d2 = np.abs(drag + Fw / dt).max()
    check(d2 <= 1e-9 * scale / dt, f"sum of section drag = -(water drag on the ice): {d2:.3g} N")
    # 3. Ice momentum: sum of forces - rate of change of momentum (the DEM's
    # residual) stays below 1e-6 of the largest force (contact forces
    # are exchanged in equal and opposite pairs; anything else would show).
    res = np.abs(f["forces/ice/residual"][()]).max()
    big = max(np.abs(f["forces/ice/" + k][()]).max() for k in ("piers", "bed", "pressure"))
    check(res <= 1e-6 * big, f"ice momentum balance residual {res:.3g} N (largest force {big:.3g} N)")
    # 4. The floes reach the piers and jam: ice on the piers pushes downstream.
    fp = f["forces/piers"][()][:, :, 0].sum(axis=1)
    check(fp.max() > 1e4, f"ice loads the piers: peak {fp.max():.3g} N along x")


def same(a, b):
    fa, fb = h5py.File(a, "r"), h5py.File(b, "r")
    names = ["flow/stage", "flow/discharge", "ice/bottom", "ice/porosity", "ice/drag",
             "forces/piers", "forces/pier_moment", "energy/kinetic", "floes/position",
             "forces/time", "forces/ice/drag", "energy/error", "dem/nfloes", "dem/ncontacts"]
    for n in names:
        x, y = fa[n][()], fb[n][()]
        check(x.shape == y.shape and np.array_equal(x, y, equal_nan=True),
              f"{n} identical {x.shape}")
    # Every diagnostic row is there in both (the DEM re-sends lost ones on
    # the flow's request): one row per window, at output_interval = dt_couple.
    for f, name in ((fa, a), (fb, b)):
        want = int(f.attrs["nsteps"])
        for n in ("forces/time", "energy/time", "dem/nfloes"):
            check(len(f[n]) == want, f"{name}: {n} has {len(f[n])} rows of {want}")


def replay(run, rep):
    fa, fb = h5py.File(run, "r"), h5py.File(rep, "r")
    # Same model, scene, ice and schedule: the replay must give the recorded
    # flow bit for bit (the coupled run itself is one replay of its own ice).
    ta, tb = fa["flow/time"][()], fb["flow/time"][()]
    check(np.array_equal(ta, tb), f"replay times match ({len(ta)} rows)")
    for n in ("flow/stage", "flow/discharge"):
        x, y = fa[n][()], fb[n][()]
        check(x.shape == y.shape and np.array_equal(x, y), f"replay {n} identical")


def release(path, barrier_x, flow_tol, force_tol, settle):
    """The equilibrium release (dem_service/dem_release.h), recomputed from
    the flow and force output (one row per coupling window) rather than taken
    from the DEM's log: at the removal time t_r the discharge of the first
    section at or below the barrier is within flow_tol of the inflow (section
    0), now and as a mean over the last settle/2 seconds; the barrier force
    changed by at most force_tol between the two halves of the last settle
    seconds; one window earlier the criterion did not hold (it released at
    the first chance); afterwards the barrier carries nothing and the
    accumulation moves downstream."""
    barrier_x, flow_tol, force_tol, settle = map(float, (barrier_x, flow_tol, force_tol, settle))
    f = h5py.File(path, "r")
    dt = float(f.attrs["dt_couple"])
    why = f.attrs["barrier_release"]
    why = why.decode() if isinstance(why, bytes) else str(why)
    tr = float(f.attrs["barrier_removed_at"])
    check(why == "equilibrium" and np.isfinite(tr), f"released on the criterion: {why} at t = {tr} s")
    if not np.isfinite(tr):
        return
    x = f["sections/chainage"][()]
    toe = int(np.argmax(x >= barrier_x)) if (x >= barrier_x).any() else len(x) - 1
    tq, Q = f["flow/time"][()], f["flow/discharge"][()]
    tf, Fb = f["forces/time"][()], f["forces/ice/barrier"][()][:, 0]
    check(np.allclose(np.diff(tq), dt) and np.allclose(np.diff(tf), dt),
          "flow and force output every window (output_interval = dt_couple)")
    h = int(round(settle / dt / 2))

    def criterion(t):
        """(flow now, flow mean, force) at the check before the window that starts at t"""
        k = int(np.argmin(np.abs(tq - t)))
        r = Q[:, toe] / Q[:, 0]
        now = abs(r[k] - 1)
        mean = abs(r[k - h + 1:k + 1].mean() - 1) if k + 1 >= h else np.inf
        # force windows that ended by t: the last 2h of them, older and newer half
        j = int(np.argmin(np.abs(tf - t)))
        if j + 1 < 2 * h or abs(tf[j] - t) > 1e-6:
            return now, mean, np.inf
        old, new = Fb[j - 2 * h + 1:j - h + 1].mean(), Fb[j - h + 1:j + 1].mean()
        return now, mean, abs(new - old) / abs(new)

    now, mean, dforce = criterion(tr)
    eps = 1e-12  # the DEM used these very doubles (the flow messages): only the sums' rounding
    check(now <= flow_tol + eps, f"toe discharge at t_r within {flow_tol:.0%} of the inflow: "
          f"{now:.4%} (section {toe}, chainage {x[toe]} m)")
    check(mean <= flow_tol + eps, f"its mean over the last {h} windows within {flow_tol:.0%}: {mean:.4%}")
    check(dforce <= force_tol + eps, f"barrier force settled: halves differ by {dforce:.4%} "
          f"(tol {force_tol:.0%})")
    b = criterion(tr - dt)
    check(b[0] > flow_tol or b[1] > flow_tol or b[2] > force_tol,
          f"one window earlier the criterion did not hold: {b[0]:.4%}, {b[1]:.4%}, {b[2]:.4%}")
    before, after = Fb[tf <= tr + 1e-9], Fb[tf > tr + 1e-9]
    check(before[-1] < 0 and np.all(after == 0),
          f"the barrier held the jam ({before[-1]:.3g} N) and carries nothing after t_r")
    ts, P = f["floes/time"][()], f["floes/position"][()][:, :, 0]
    front = np.array([np.nanpercentile(p, 95) for p in P])
    lead = np.nanmax(P[ts <= tr + 1e-9])
    check(lead < barrier_x, f"before t_r every floe centre upstream of the barrier: {lead:.2f} m")
    f0 = front[ts <= tr + 1e-9][-1]
    f1 = front[ts > tr + 1e-9].max() if (ts > tr + 1e-9).any() else f0
    check(f1 - f0 > 10.0, f"the front (95 % of the floe chainages) runs downstream after the "
          f"release: {f0:.1f} -> {f1:.1f} m")


def zigzag(Q):
    """Section-to-section oscillation of each row of Q [nt, n]: d_i = Q_i -
    (Q_{i-1} + Q_{i+1})/2 changing sign at three successive sections (a
    smooth profile, a step or a kink has at most two successive sign
    changes), amplitude the smallest |d| of the three; the row's largest,
    relative to its largest |Q|."""
    d = Q[:, 1:-1] - 0.5 * (Q[:, :-2] + Q[:, 2:])
    a, b, c = d[:, :-2], d[:, 1:-1], d[:, 2:]
    m = np.minimum(np.minimum(np.abs(a), np.abs(b)), np.abs(c)) * ((a * b < 0) & (b * c < 0))
    return m.max(axis=1) / np.abs(Q).max(axis=1)


def pore_froude(f, bw, m, ratio, e_max=0.95):
    """Froude number of each section and row, |Q| / A_w sqrt(B_w / (g A_w)),
    recomputed from the output for a trapezoid (bottom width bw, side slope
    m) with the two-layer section of docs/model.md part 2 section 3: the ice
    layer of the output (bottom, top, porosity) floats at the draft
    ratio * thickness below the stage when its bottom is above the bed (its
    bottom clamped at the bed), else stands on its elevations; A_w is the
    section's water (the open part and the voids), B_w = dA_w/dH."""
    zb = f["sections/z_bed"][()]
    n = min(len(f["flow/time"]), len(f["ice/bottom"]))
    H, Q = f["flow/stage"][-n:], f["flow/discharge"][-n:]
    b, tp = f["ice/bottom"][-n:], f["ice/top"][-n:]
    e = np.minimum(f["ice/porosity"][-n:], e_max)
    area = lambda h: (bw + m * np.maximum(h, 0)) * np.maximum(h, 0)
    width = lambda h: bw + 2 * m * np.maximum(h, 0)
    T = tp - b
    ice = T > 1e-6
    fl = ice & (b > zb)
    y = np.where(fl, H - ratio * T, b)
    dy = np.where(fl, 1.0, 0.0)
    dy = np.where(y <= zb, 0.0, dy)
    y = np.maximum(y, zb)
    u = np.where(fl, H, np.minimum(H, tp))
    du = np.where(fl | (H < tp), 1.0, 0.0)
    aig = np.where(ice, area(u - zb) - area(y - zb), 0)
    aw = area(H - zb) - (1 - e) * aig
    bwat = width(H - zb) - np.where(ice, (1 - e) * (width(u - zb) * du - width(y - zb) * dy), 0)
    return f["flow/time"][-n:], np.abs(Q) / aw * np.sqrt(bwat / (9.81 * aw))


def front(fv_path, pm_path, pm_error, bw, m, ratio, t_rel):
    """A fast ice run, floes at 5-6 m/s carrying the water in their voids
    (tests/coupling/fast_front.yaml):
    - the finite-volume model runs it: the water books close, the floes reach
      5 m/s, Q has no section-to-section oscillation after the release, and
      its flow turns transcritical (the pore water's Froude number, recomputed
      here, passes 1);
    - the four-point model, which cannot hold that, refuses where and shortly
      before the fv flow turns transcritical, saying where, when, why (the
      water carried by the ice) and what would help; its output up to then
      closes its books and does not oscillate either."""
    import re
    bw, m, ratio, t_rel = map(float, (bw, m, ratio, t_rel))
    zig_tol = 0.05
    fa, fb = h5py.File(fv_path, "r"), h5py.File(pm_path, "r")
    for name, f in (("fv", fa), ("preissmann", fb)):
        # water books, as in balance(): both models keep the boundary fluxes
        # with the storage's own weights, so 1e-9 of the volume is rounding
        V = f["flow/water_volume"][()]
        net = (f["flow/inflow_volume"][()] - f["flow/inflow_volume"][0]) - (
            f["flow/outflow_volume"][()] - f["flow/outflow_volume"][0])
        err = np.abs((V - V[0]) - net).max()
        check(err <= 1e-9 * V[0], f"{name}: water books close to {err:.3g} m^3 (tol {1e-9 * V[0]:.3g})")
        # Section-to-section oscillation after the release. A profile
        # without it gives 0 (no three successive sign changes of the
        # second difference); the floes' discreteness (2.6 m floes on 3 m
        # sections) leaves a floor, 1.7 % of Q in the fv run. 5 % of the
        # largest Q (6-7 m^3/s here) is an oscillation one would see.
        t = f["flow/time"][()]
        z = zigzag(f["flow/discharge"][()])[t > t_rel]
        check(z.max() <= zig_tol, f"{name}: Q oscillates from section to section by at most "
              f"{z.max():.2%} of the largest Q after the release (tol {zig_tol:.0%})")
    # the front runs fast: the 95th percentile of the floes' speeds between
    # snapshots (the leading part of the accumulation, not one floe)
    ts, P = fa["floes/time"][()], fa["floes/position"][()][:, :, 0]
    v = np.diff(P, axis=0) / np.diff(ts)[:, None]
    v95 = np.nanpercentile(v, 95, axis=1)
    check(v95.max() >= 5.0, f"fv: the floes run at 5 m/s or more: 95th percentile of their "
          f"speeds up to {v95.max():.2f} m/s, the fastest {np.nanmax(v):.2f} m/s")
    tf, fr = pore_froude(fa, bw, m, ratio)
    x = fa["sections/chainage"][()]
    # after the release (the settling pack's toe may touch critical for a
    # moment before it, which the fv model runs and the four-point one,
    # at its own slightly different stage there, does not see)
    over = (np.nanmax(fr, axis=1) > 1) & (tf > t_rel)
    check(over.any(), f"fv: the flow turns transcritical after the release (pore water Froude "
          f"number up to {np.nanmax(fr[tf > t_rel]):.2f})")
    if not over.any():
        return
    k1 = int(np.argmax(over))
    t1, x1 = tf[k1], x[int(np.nanargmax(fr[k1]))]
    print(f"     fv: Froude first above 1 at t = {t1:.2f} s, chainage {x1:.1f} m")
    err = open(pm_error).read()
    r = re.search(r"supercritical at section (\d+) \(chainage ([0-9.]+) m, depth [0-9.e+-]+ m, "
                  r"Froude ([0-9.]+)\) at t = ([0-9.]+) s", err)
    check(r is not None, "preissmann: refused as supercritical, naming section, chainage, time")
    if r is None:
        return
    i, xr, frr, tr = int(r.group(1)), float(r.group(2)), float(r.group(3)), float(r.group(4))
    check("in its voids" in err and "flow.model: fv" in err,
          "preissmann: the refusal says the moving ice carries the water and what runs it")
    # Where and when: the finite-volume flow there is near critical (pore
    # Froude number 0.75 or more within 15 m, five sections) and turns
    # transcritical within 5 s after (the front runs 25 m in that time). The
    # four-point scheme can stop up to a few seconds early: near critical
    # its section-to-section mode loses its restoring force (in proportion to
    # 1 - Fr^2), and a trough of it crosses critical depth first.
    k = int(np.argmin(np.abs(tf - tr)))
    near = np.abs(x - xr) <= 15.0
    fr_here = np.nanmax(fr[k, near])
    check(fr_here >= 0.75 and t1 - 5.0 <= tr <= t1 + 0.5,
          f"preissmann: refused at t = {tr} s, chainage {xr} m (Froude {frr}), where the fv flow "
          f"is near critical (pore Froude {fr_here:.2f} within 15 m; tol 0.75) and turns "
          f"transcritical {t1 - tr:+.1f} s later at {x1:.1f} m (tol -0.5 .. +5 s)")


def oscillation(ref_path, gs_path, imp_path):
    """Window-to-window oscillation of the water drag on the ice (x, the
    exchanged momentum, /forces/ice/drag) at a long window, gauss-seidel
    against implicit, both against a reference run at a window ten times
    shorter averaged over the long windows (the same quantity, the window
    mean). Metric: the total variation sum_k |D_k+1 - D_k| over the windows,
    relative to the reference's; and the largest difference from the
    reference, relative to its largest |D|. An explicit scheme that
    overshoots and comes back each window adds variation the reference does
    not have; the implicit scheme, which gives the DEM the water of the
    window's end, must not."""
    def load(p):
        f = h5py.File(p, "r")
        return f["forces/time"][()], f["forces/ice/drag"][()][:, 0]
    tr, dr = load(ref_path)
    tg, dg = load(gs_path)
    ti, di = load(imp_path)
    T, t_ref = tg[1] - tg[0], tr[1] - tr[0]
    m = int(round(T / t_ref))
    check(np.allclose(tg, ti) and m >= 5 and len(dr) >= m * len(dg),
          f"windows of {T:g} s against a reference of {t_ref:g} s ({m} per window)")
    ref = dr[: m * len(dg)].reshape(-1, m).mean(axis=1)
    tv = lambda d: np.abs(np.diff(d)).sum()
    big = np.abs(ref).max()
    print(f"drag (kN), reference means: {np.round(ref / 1e3, 2)}")
    print(f"            gauss-seidel:   {np.round(dg / 1e3, 2)}")
    print(f"            implicit:       {np.round(di / 1e3, 2)}")
    rg, ri = tv(dg) / tv(ref), tv(di) / tv(ref)
    eg, ei = np.abs(dg - ref).max() / big, np.abs(di - ref).max() / big
    # measured 1.77 and 0.84; 0.30 and 0.09
    check(rg > 1.4, f"gauss-seidel oscillates: total variation {rg:.2f} of the reference's (> 1.4)")
    check(ri < 1.1, f"implicit does not: total variation {ri:.2f} of the reference's (< 1.1)")
    check(ei < 0.5 * eg, f"implicit closer to the reference: largest difference {ei:.3f} of the "
          f"largest drag, gauss-seidel's {eg:.3f} (less than half)")


if __name__ == "__main__":
    {"balance": balance, "same": same, "replay": replay, "release": release,
     "front": front, "oscillation": oscillation}[sys.argv[1]](*sys.argv[2:])
    sys.exit(1 if fails else 0)
