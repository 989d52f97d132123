"""icejam-export's CSV tables and summary.json's peak table against the results
file they come from:

    /usr/bin/python3 check_tables.py RESULTS.h5 CSV_DIR SUMMARY.json T1,T2,...

- gauges.csv: each gauge's stage and discharge equal the flow's section
  values interpolated linearly in chainage at the gauge (numpy.interp here,
  not the writer's ij_interp_weight), within 1e-9 of the value (the two
  interpolations round differently);
- piers.csv: one row per force row and pier, the force components and the
  moment exactly those of /forces/piers and /forces/pier_moment, `force_N`
  their Euclidean norm (1e-12 relative), the pier positions those of
  /structure/pier_position;
- profiles.csv: at each requested time the flow row nearest it, every
  section's bed, stage, discharge and ice bottom/top exactly the file's;
- windows.csv: one row per window, end, length and estimate exactly those of
  /coupling, the start their difference;
- summary.json `peaks`: per pier the largest |force| and |moment| and their
  times, per gauge the highest stage and its time, recomputed here from the
  file (exact: the same values picked), and exit codes and counters integers.
"""
import csv
import json
import sys

import h5py
import numpy as np


def fail(msg):
    print("FAIL", msg)
    sys.exit(1)


def rows(path):
    with open(path, newline="") as fh:
        r = list(csv.reader(fh))
    return r[0], np.array([[float(v) for v in row] for row in r[1:]])


def main():
    h5, d, summ, times = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
    f = h5py.File(h5, "r")
    x = f["sections/chainage"][()]
    t = f["flow/time"][()]
    H, Q = f["flow/stage"][()], f["flow/discharge"][()]

    head, g = rows(f"{d}/gauges.csv")
    if not np.array_equal(g[:, 0], t):
        fail("gauges.csv times are not /flow/time")
    names = sorted(f["gauges"])
    if len(head) != 1 + 2 * len(names):
        fail(f"gauges.csv has {len(head)} columns for {len(names)} gauges")
    for k, name in enumerate(names):
        gx = float(f["gauges"][name].attrs["chainage"])
        want_h = np.array([np.interp(gx, x, row) for row in H])
        want_q = np.array([np.interp(gx, x, row) for row in Q])
        if head[1 + 2 * k] != f"{name}.stage_m" or head[2 + 2 * k] != f"{name}.discharge_m3/s":
            fail(f"gauges.csv column names {head[1 + 2 * k: 3 + 2 * k]}")
        eh = np.abs(g[:, 1 + 2 * k] - want_h).max()
        eq = np.abs(g[:, 2 + 2 * k] - want_q).max()
        if eh > 1e-9 or eq > 1e-9 * max(1.0, np.abs(want_q).max()):
            fail(f"gauge {name}: stage off by {eh:.3g} m, discharge by {eq:.3g} m3/s")
    print(f"ok   gauges.csv: {len(names)} gauges x {len(t)} rows = linear interpolation "
          f"of the sections (max stage error {eh:.2g} m)")

    head, p = rows(f"{d}/piers.csv")
    tf, F, M = f["forces/time"][()], f["forces/piers"][()], f["forces/pier_moment"][()]
    pos = f["structure/pier_position"][()]
    npier = F.shape[1]
    if p.shape[0] != len(tf) * npier:
        fail(f"piers.csv has {p.shape[0]} rows, want {len(tf)} x {npier}")
    p = p.reshape(len(tf), npier, -1)
    if not (np.array_equal(p[:, 0, 0], tf) and np.array_equal(p[0, :, 1], np.arange(npier))
            and np.array_equal(p[:, :, 4:7], F) and np.array_equal(p[:, :, 8], M)
            and np.array_equal(p[0, :, 2:4], pos[:, :2])):
        fail("piers.csv differs from /forces/piers, /forces/pier_moment, /structure/pier_position")
    norm = np.sqrt((F ** 2).sum(axis=2))
    if np.abs(p[:, :, 7] - norm).max() > 1e-12 * max(1.0, norm.max()):
        fail("piers.csv force_N is not |F|")
    print(f"ok   piers.csv: {npier} piers x {len(tf)} rows, components, |F| and moment "
          f"(largest |F| {norm.max():.4g} N)")

    head, pr = rows(f"{d}/profiles.csv")
    want = [float(v) for v in times.split(",")]
    n = len(x)
    if pr.shape[0] != n * len(want):
        fail(f"profiles.csv has {pr.shape[0]} rows, want {len(want)} x {n}")
    ti, ib, itop = f["ice/time"][()], f["ice/bottom"][()], f["ice/top"][()]
    zb = f["sections/z_bed"][()]
    for k, tw in enumerate(want):
        blk = pr[k * n:(k + 1) * n]
        r = int(np.argmin(np.abs(t - tw)))
        ri = int(np.argmin(np.abs(ti - t[r])))
        cols = [np.full(n, t[r]), x, zb, H[r], ib[ri], itop[ri], Q[r]]
        for c, want_c in enumerate(cols):
            if not np.array_equal(blk[:, c], want_c):
                fail(f"profiles.csv at t = {tw} s: column {head[c]} differs from the file")
    print(f"ok   profiles.csv: {len(want)} times x {n} sections, bed, stage, ice, discharge")

    head, wc = rows(f"{d}/windows.csv")
    ct, cw, ce = f["coupling/time"][()], f["coupling/window"][()], f["coupling/error"][()]
    if not (head == ["start_s", "end_s", "window_s", "error"] and wc.shape == (len(ct), 4)
            and np.array_equal(wc[:, 1], ct) and np.array_equal(wc[:, 2], cw)
            and np.array_equal(wc[:, 3], ce) and np.array_equal(wc[:, 0], ct - cw)):
        fail("windows.csv differs from /coupling/time, /coupling/window, /coupling/error")
    print(f"ok   windows.csv: {len(ct)} windows, start, end, length and estimate")

    s = json.load(open(summ))
    for k, v in s.get("exit_codes", {}).items():
        if type(v) is not int:
            fail(f"summary.json exit code {k}: {v!r} is not an integer")
    for svc, c in s["counts"].items():
        if isinstance(c, dict):
            for key in ("ok", "ended", "last_step", "resends"):
                if key in c and type(c[key]) is not int:
                    fail(f"summary.json counts.{svc}.{key} = {c[key]!r} is not an integer")
    pk = s["peaks"]
    for pp in range(npier):
        kF, kM = int(np.argmax(norm[:, pp])), int(np.argmax(np.abs(M[:, pp])))
        row = pk["piers"][pp]
        if (row["pier"] != pp or row["peak_force_N"] != norm[kF, pp]
                or row["peak_force_time_s"] != tf[kF]
                or row["peak_moment_Nm"] != abs(M[kM, pp]) or row["peak_moment_time_s"] != tf[kM]):
            fail(f"summary.json peak of pier {pp}: {row}, want |F| {norm[kF, pp]} at {tf[kF]} s, "
                 f"|M| {abs(M[kM, pp])} at {tf[kM]} s")
    for row in pk["gauges"]:
        st = f["gauges"][row["gauge"]]["stage"][()]
        k = int(np.argmax(st))
        if row["max_stage_m"] != st[k] or row["max_stage_time_s"] != t[k]:
            fail(f"summary.json gauge {row}: want {st[k]} m at {t[k]} s")
    if len(pk["gauges"]) != len(names):
        fail("summary.json peaks: not every gauge")
    print(f"ok   summary.json: peaks of {npier} piers and {len(names)} gauges with their times; "
          "integer codes and counters")


if __name__ == "__main__":
    main()
