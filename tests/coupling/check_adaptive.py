#!/usr/bin/python3
"""Checks of adaptive coupling windows (tests/coupling/test_adaptive.sh;
docs/model.md, "The coupling window").

  check_adaptive.py law RESULTS.h5 SCENE.yaml [N]
      the windows in /coupling are the controller's law applied to the
      logged estimates (written here again from docs/model.md, not from the
      C code; fixed windows: every one dt_couple), and every estimate of a
      window whose start and end are both output rows equals the one
      recomputed from the stored flow and ice states with the scales of the
      first flow row (with fixed windows and a row per window: all of them;
      at least N of them, default 3)
  check_adaptive.py wave RESULTS.h5 SCENE.yaml T_WAVE T_PEAK
      quiet open water before T_WAVE gets windows of coupling.window.max,
      the rising limb [T_WAVE, T_PEAK] windows of min
  check_adaptive.py same A.h5 B.h5
      every dataset of the two files byte for byte (a rerun)
  check_adaptive.py accuracy ADAPTIVE.h5 REFERENCE.h5 SCENE.yaml T_JAM
      at the scene's tolerance, the gauge stage within tol h_ref of the
      fixed-window reference, the total pier force from T_JAM (the jam
      pressed on the piers) within 2 tol of it, and fewer windows
Exit 1 with every failure listed."""
import math
import sys

import h5py
import numpy as np
import yaml

fails = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        fails.append(what)


def window_keys(scene):
    s = yaml.safe_load(open(scene))
    dt = s["time"]["dt_couple"]
    w = s.get("coupling", {}).get("window", {})
    if not w.get("adaptive", False):  # fixed windows: every one is dt_couple
        w = {"tolerance": 0.0, "min": dt, "max": dt}
    return s, dt, dict(tol=w["tolerance"], mn=round(w.get("min", dt) / dt), mx=round(w["max"] / dt),
                       safety=w.get("safety", 0.9), shrink=w.get("shrink", 0.2),
                       grow=w.get("grow", 2.0))


def landing(s, dt):
    """Strides (output, snapshot, checkpoint) and event steps (hydrograph
    breakpoints after 0, a barrier's clock release), in base windows."""
    t = s["time"]
    strides = [round(t.get("output_interval", dt) / dt), round(t.get("snapshot_interval", 0) / dt),
               round(s.get("checkpoint", {}).get("interval", 0) / dt)]
    events = set()
    up = s["flow"]["upstream"]
    for row in up.get("hydrograph", []):
        if row[0] > 0:
            events.add(math.floor(row[0] / dt + 1e-9))
    bar = s.get("structure", {}).get("barrier", {})
    if "remove_at" in bar and bar.get("release", "clock") == "clock":
        events.add(math.floor(bar["remove_at"] / dt + 1e-9))
    return [x for x in strides if x > 0], sorted(events)


def limit(k, n, strides, events):
    end = n
    for e in strides:
        end = min(end, (k // e + 1) * e)
    for e in events:
        if e > k:
            end = min(end, e)
            break
    return end - k


def law(path, scene, need="3"):
    s, dt, p = window_keys(scene)
    n = round(s["time"]["duration"] / dt)
    strides, events = landing(s, dt)
    f = h5py.File(path, "r")
    tend, win, err = f["/coupling/time"][:], f["/coupling/window"][:], f["/coupling/error"][:]
    k, m = 0, min(p["mn"], limit(0, n, strides, events))
    bad = []
    for j in range(len(win)):
        if round(win[j] / dt) != m or abs(tend[j] - (k + m) * dt) > 1e-9:
            bad.append("window %d: %.9g s ending at %.9g s, the law gives %d base windows from t = %g s"
                       % (j, win[j], tend[j], m, k * dt))
            break
        e = err[j]
        k += m
        if k >= n:
            break
        fac = p["grow"] if e == 0 else p["safety"] * p["tol"] / e
        fac = min(max(fac, p["shrink"]), p["grow"])
        h = p["mn"] if (e > 2 * p["tol"] or k in events) else math.floor(m * fac + 1e-9)
        m = min(max(int(h), p["mn"], 1), p["mx"])
        m = min(m, limit(k, n, strides, events))
    check(not bad and abs(tend[-1] - n * dt) < 1e-9,
          "%d windows follow the controller's law from their estimates and end at %g s%s"
          % (len(win), n * dt, (": " + bad[0]) if bad else ""))
    # the impulse exchanged over each window, of whatever length, that ends
    # on an output row: what the flow took from the water (F(t).ice_impulse,
    # -sum_i drag_i times the window it applied the ice over) equals the water
    # drag the DEM booked on the ice (its window mean times that window): the
    # same doubles summed in another order, relative 1e-9
    ft, Jw = f["/flow/time"][:], f["/flow/ice_impulse"][:]
    tt, fd = f["/forces/time"][:], f["/forces/ice/drag"][:][:, 0]
    dmax, scale, nimp = 0.0, 0.0, 0
    for i, t in enumerate(tt):
        jf, jw = np.where(np.abs(ft - t) < 1e-9)[0], np.where(np.abs(tend - t) < 1e-9)[0]
        if len(jf) and len(jw):
            want = fd[i] * win[jw[0]]
            dmax, scale, nimp = max(dmax, abs(Jw[jf[0]] - want)), max(scale, abs(want)), nimp + 1
    check(nimp > 0 and dmax <= 1e-9 * max(scale, 1e-300) or scale == 0,
          "impulse water->ice = ice<-water over %d windows ending on rows: max diff %.3g N s of %.3g"
          % (nimp, dmax, scale))
    # the estimate recomputed from the stored states where a window starts
    # and ends on output rows (flow rows: states at an instant; ice rows:
    # the window that ends there)
    ft, it = f["/flow/time"][:], f["/ice/time"][:]
    zb, width = f["/sections/z_bed"][:], f["/sections/width"][:]
    H, Q, U = f["/flow/stage"][:], f["/flow/discharge"][:], f["/flow/velocity"][:]
    bot, top = f["/ice/bottom"][:], f["/ice/top"][:]
    iv, cov = f["/ice/velocity"][:], f["/ice/coverage"][:]
    h_ref = max(np.mean(np.maximum(H[0] - zb, 0)), 1e-3)
    u_ref = max(np.max(np.abs(U[0])), 0.1 * math.sqrt(9.81 * h_ref))
    q_ref = max(np.max(np.abs(Q[0])), u_ref * h_ref * np.mean(width))
    done, worst = 0, 0.0
    for j in range(len(win)):
        a, b = tend[j] - win[j], tend[j]
        ia, ib = np.where(np.abs(ft - a) < 1e-9)[0], np.where(np.abs(ft - b) < 1e-9)[0]
        ja, jb = np.where(np.abs(it - a) < 1e-9)[0], np.where(np.abs(it - b) < 1e-9)[0]
        if not (len(ia) and len(ib) and len(ja) and len(jb)):
            continue
        ia, ib, ja, jb = ia[0], ib[0], ja[0], jb[0]
        e = max(np.max(np.abs(H[ib] - H[ia]) / h_ref), np.max(np.abs(Q[ib] - Q[ia]) / q_ref),
                np.max(np.abs(U[ib] - U[ia]) / u_ref),
                np.max(np.abs((top[jb] - bot[jb]) - (top[ja] - bot[ja])) / h_ref),
                np.max(np.abs(iv[jb] * cov[jb] - iv[ja] * cov[ja]) / u_ref))
        worst = max(worst, abs(e - err[j]) / max(abs(e), 1e-300))
        done += 1
    # the same doubles in the same operations: equal to rounding (the C code
    # divides each difference by its scale as here)
    check(done >= int(need) and worst <= 1e-12,
          "%d window estimates recomputed from the stored states (scales h_ref %.4g m, q_ref %.4g "
          "m^3/s, u_ref %.4g m/s): largest relative difference %.2g (limit 1e-12)"
          % (done, h_ref, q_ref, u_ref, worst))


def wave(path, scene, t_wave, t_peak):
    s, dt, p = window_keys(scene)
    t_wave, t_peak = float(t_wave), float(t_peak)
    f = h5py.File(path, "r")
    tend, win, err = f["/coupling/time"][:], f["/coupling/window"][:], f["/coupling/error"][:]
    start = tend - win
    mx, mn = p["mx"] * dt, p["mn"] * dt
    # steady open water: the estimate is the model's round-off, far below
    # safety tol / grow, so the law doubles the window from min up to max in
    # log2(max/min) windows (with the landings on the output times): every
    # window from 2 output intervals on is max until the wave
    out = s["time"]["output_interval"]
    quiet = (start >= 2 * out - 1e-9) & (tend <= t_wave + 1e-9)
    check(quiet.sum() >= 3 and np.all(np.abs(win[quiet] - mx) < 1e-9) and
          np.all(err[(tend <= t_wave + 1e-9)] < 1e-9),
          "quiet river: %d windows from %g to %g s all of max %g s (lengths %s), estimates below "
          "1e-9 (largest %.2g)" % (quiet.sum(), 2 * out, t_wave, mx, sorted(set(np.round(win[quiet], 6))),
                                   err[tend <= t_wave + 1e-9].max()))
    # the rising limb changes the discharge by several m^3/s per 0.1 s: an
    # estimate above 2 tol in every window, so every one is min
    rise = (start >= t_wave - 1e-9) & (tend <= t_peak + 1e-9)
    check(rise.sum() >= 5 and np.all(np.abs(win[rise] - mn) < 1e-9) and
          np.all(err[rise][1:] > p["tol"]),
          "wave: %d windows from %g to %g s all of min %g s, estimates %.3g .. %.3g (tolerance %g)"
          % (rise.sum(), t_wave, t_peak, mn, err[rise].min(), err[rise].max(), p["tol"]))


def accuracy(apath, rpath, scene, t_jam):
    s, dt, p = window_keys(scene)
    t_jam = float(t_jam)
    a, r = h5py.File(apath, "r"), h5py.File(rpath, "r")
    check(np.array_equal(a["/flow/time"][:], r["/flow/time"][:]), "the same output rows")
    H0 = r["/flow/stage"][0]
    h_ref = np.mean(np.maximum(H0 - r["/sections/z_bed"][:], 0))
    # the stage a window's lag can put wrong is at most the stage change the
    # DEM did not see over it, which the controller keeps near tol h_ref;
    # the reach damps it (friction), so it does not add up over windows
    for g in r["/gauges"]:
        d = np.abs(a["/gauges/%s/stage" % g][:] - r["/gauges/%s/stage" % g][:]).max()
        check(d <= p["tol"] * h_ref, "gauge %s: stage within %.4g m of the fixed-window reference "
              "(bound tol h_ref = %.4g m)" % (g, d, p["tol"] * h_ref))
    # the jam pressed on the piers carries the fluid force on it, drag ~ U^2:
    # a water velocity within tol makes the force within 2 tol
    tf = r["/forces/time"][:]
    sel = tf >= t_jam - 1e-9
    Fa = a["/forces/piers"][:][:, :, 0].sum(1)[sel]
    Fr = r["/forces/piers"][:][:, :, 0].sum(1)[sel]
    rel = np.abs(Fa - Fr) / np.abs(Fr)
    check(sel.sum() >= 3 and np.all(Fr > 0) and rel.max() <= 2 * p["tol"],
          "pier force from %g s (the jam on the piers, %.3g .. %.3g N): within %.3g of the "
          "reference (bound 2 tol = %g)" % (t_jam, Fr.min(), Fr.max(), rel.max(), 2 * p["tol"]))
    na, nr = len(a["/coupling/window"]), len(r["/coupling/window"])
    check(na < 0.9 * nr, "the adaptive run took %d windows, the reference %d" % (na, nr))


def same(apath, bpath):
    """Every dataset of the two results files, byte for byte."""
    fa, fb = h5py.File(apath, "r"), h5py.File(bpath, "r")
    na, nb = [], []
    fa.visititems(lambda n, o: na.append(n) if isinstance(o, h5py.Dataset) else None)
    fb.visititems(lambda n, o: nb.append(n) if isinstance(o, h5py.Dataset) else None)
    diff = [n for n in na if n in nb and fa[n][()].tobytes() != fb[n][()].tobytes()]
    check(sorted(na) == sorted(nb) and not diff and "coupling/window" in na,
          "rerun: %d datasets, /coupling included, identical byte for byte%s"
          % (len(na), (": differ " + ", ".join(diff[:5])) if diff else ""))


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    {"law": law, "wave": wave, "accuracy": accuracy, "same": same}[sys.argv[1]](*sys.argv[2:])
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
