#!/usr/bin/python3
"""Speed against error of the coupled system (launch/bench.sh report, suggest).

  speed_error.py report [--quick] [--out DIR] [--work DIR] [--cases default,release]
      runs every case's reference, its seed ensemble and its knob ladders
      through launch/run.sh, compares each run with the reference and writes
      DIR/speed-vs-error.md, DIR/speed-vs-error.csv and the work-precision
      figures DIR/speed-vs-error-GROUP.png (DIR: docs/ of the repository).
  speed_error.py suggest SCENE --tolerance 5% [--csv FILE] [--quantity Q ...]
      reads the CSV and prints the cheapest benchmarked setting whose errors
      on the scene kind's quantities are all within the tolerance.

The cases, the reference, the error of each quantity and the ensemble floor
are described in the page the report writes (page_method below)."""
import argparse
import csv
import math
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMMAND = "launch/bench.sh report"

# ---------------------------------------------------------------- the cases
# base: the scene the case derives from (relative to the repository);
# edit(sc): what the case changes in it; ladders: knob -> values (the
# baseline of every other knob is the base scene's own setting).
CASES = {
    "default": {
        "kind": "ice run",
        "title": "the default scene (launch/scenes/default.yaml): 350 floes released on the clock "
                 "at 5 s, a jam at 9 piers, Preissmann flow",
        "base": "launch/scenes/default.yaml",
        "duration": 60.0, "quick_duration": 10.0,
        # --quick: 60 floes instead of 350, a sparse pack whose floes touch each other
        # rarely, so that the window's own error stands out of the ice's chaos
        "quick_floes": 60,
    },
    "release": {
        "kind": "release",
        "title": "a reduced Cazenovia release (tests/coupling/release_short.yaml with a row of "
                 "3 piers at 90 m): 120 floes placed at rest behind a barrier at 60 m, released "
                 "at 15 s, finite-volume flow",
        "base": "tests/coupling/release_short.yaml",
        # released on the clock, once the pack has settled on the barrier: the time the
        # equilibrium criterion (release: equilibrium) fires depends on the window and the
        # step, and runs that release different jams at different times do not compare
        "duration": 50.0, "quick_duration": 25.0, "remove_at": 15.0,
    },
}

# The reference of every case: the tightest settings of the ladders.
# The flow's sections stay the case's: the Preissmann model refuses the
# default scene at 1.5 m (the pack's toe makes the flow supercritical there),
# so the dx knob is a difference from the reference's 3 m, not a convergence.
REFERENCE = {"window": 0.01, "dem_dt": 0.001}
# --quick: only the window is tightened, so that a window run differs from the
# reference in its window alone (the convergence check of tests/coupling/test_speed_error.sh)
QUICK_REFERENCE = {"window": 0.02}
ENSEMBLE = 4          # perturbed members of the reference (quick: 2)
PERTURBATION = 0.001  # m/s, as launch/ensemble.sh

# knob -> (label, ladder, quick ladder); values per case where they differ
KNOBS = [
    ("window", "coupling window (gauss-seidel)", [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0], [0.1, 0.5]),
    ("jacobi", "coupling window (jacobi)", [0.02, 0.05, 0.1, 0.2, 0.5], [0.1]),
    ("implicit", "coupling window (implicit, tolerance 1e-3)", [0.1, 0.2, 0.5, 1.0], [0.5]),
    ("adaptive", "adaptive window (tolerance)", [0.03, 0.01, 0.003, 0.001], [0.01]),
    ("dem_dt", "DEM step ice.numerics.dt", [0.001, 0.002, 0.004, 0.008], []),
    ("model", "flow model", ["preissmann", "diffusive", "fv"], []),
    # the default reach, 249 m, divides into 3 m sections but not 6 m ones
    ("dx", "flow section spacing channel.spacing", {"default": [1.5, 3.0], "release": [1.5, 3.0, 6.0]}, []),
    ("fv_dx", "finite-volume flow, its spacing", {"default": [1.5, 3.0], "release": []}, []),
    ("flow_dt", "flow step flow.dt (Preissmann, diffusive)", [0.1, 0.05, 0.02], []),
    ("floes", "floe count (same ice volume)", {"default": [175, 350, 700], "release": [60, 120, 240, 480]}, []),
]
IMPLICIT_TOLERANCE = 1e-3
ADAPTIVE_BOUNDS = (0.02, 1.0)  # s: the adaptive window's min and max

# quantity -> (group, what it is compared with, text)
QUANTITIES = {
    "stage_max": ("stage", "reference", "stage, max error over time (worst gauge) / the gauge's mean depth"),
    "stage_rms": ("stage", "reference", "stage, RMS error over time (worst gauge) / the gauge's mean depth"),
    "discharge_ics": ("discharge", "reference", "discharge at the pier row, max error / mean discharge there"),
    "ice_front": ("front", "reference", "ice front (95th percentile of the ice volume along the reach), "
                  "max error / the distance the reference front travels"),
    "pier_peak": ("piers", "ensemble mean", "peak total ice force on the piers / its ensemble mean"),
    "pier_peak_worst": ("piers", "ensemble mean", "peak force on each pier, worst pier / the largest pier's "
                        "ensemble-mean peak"),
    "pier_impulse": ("piers", "ensemble mean", "impulse of the total pier force / its ensemble mean"),
    "pier_impulse_worst": ("piers", "ensemble mean", "impulse on each pier, worst pier / the largest pier's "
                           "ensemble-mean impulse"),
    "energy_budget": ("energy", "budget", "largest relative energy-budget error of the run (/energy/error; "
                      "not against the reference)"),
}
GROUPS = {"stage": "stage at the gauges", "discharge": "discharge through the ICS",
          "front": "ice front position", "piers": "ice forces on the piers", "energy": "energy budget"}
TARGETS = (0.01, 0.05, 0.10)
CSV_COLUMNS = ["case", "kind", "run", "knob", "value", "scheme", "window_s", "dem_dt_s", "flow_model",
               "dx_m", "flow_dt_s", "floes", "knob_tolerance", "reach_m", "duration_s", "wall_s",
               "windows", "load1", "status", "quantity", "against", "error", "floor"]
# the quantities suggest judges a setting on, per scene kind
SUGGEST_QUANTITIES = {
    "flow": ["stage_max", "stage_rms", "discharge_ics"],
    "ice run": ["stage_max", "stage_rms", "discharge_ics", "ice_front", "pier_peak", "pier_impulse"],
    "release": ["stage_max", "stage_rms", "discharge_ics", "ice_front", "pier_peak", "pier_impulse"],
}


def die(msg, code=1):
    sys.stderr.write("speed_error.py: %s\n" % msg)
    sys.exit(code)


# ------------------------------------------------------------------ scenes
def load_yaml(path):
    import yaml  # Debian's python3-yaml (launch/lib.sh installs it)

    with open(path) as f:
        sc = yaml.safe_load(f)
    if not isinstance(sc, dict):
        die("%s is not a scene (a map of keys)" % path, 2)
    return sc


def case_scene(name, quick):
    """The case's base scene as a dict, with what the case changes."""
    c = CASES[name]
    path = os.path.join(ROOT, c["base"])
    sc = load_yaml(path)
    ch = sc.get("channel") or {}
    if isinstance(ch.get("survey"), str) and not os.path.isabs(ch["survey"]):
        ch["survey"] = os.path.abspath(os.path.join(os.path.dirname(path), ch["survey"]))
    if name == "release":
        st = sc["structure"]
        st["pier_row"] = {"count": 3, "chainage": 90, "spacing": 3.0, "diameter": 1.0, "height": 4}
        st["barrier"] = {"chainage": st["barrier"]["chainage"], "remove_at": CASES[name]["remove_at"]}
    sc["time"]["duration"] = c["quick_duration" if quick else "duration"]
    if quick and c.get("quick_floes"):
        sc["ice"]["pack"]["count"] = c["quick_floes"]
    return sc


def baseline(sc):
    """The base scene's own setting of every knob."""
    ice = sc.get("ice") or {}
    flow = sc.get("flow") or {}
    return {"scheme": (sc.get("coupling") or {}).get("scheme", "gauss-seidel"),
            "window": float(sc["time"]["dt_couple"]),
            "dem_dt": float((ice.get("numerics") or {}).get("dt", 0.004)),
            "model": flow.get("model", "preissmann"),
            "dx": float(sc["channel"].get("spacing", 3.0)),
            "flow_dt": None, "floes": int(ice["pack"]["count"]),
            "diameter": float((ice.get("floe") or {}).get("diameter", 2.6)),
            "tolerance": None, "adaptive": False}


def setting_for(base, knob, value):
    """The setting of one knob run: the baseline with one knob changed."""
    s = dict(base)
    if knob == "window":
        s["window"] = value
        s["scheme"] = "gauss-seidel"
    elif knob == "jacobi":
        s["window"] = value
        s["scheme"] = "jacobi"
    elif knob == "implicit":
        s["window"] = value
        s["scheme"] = "implicit"
        s["tolerance"] = IMPLICIT_TOLERANCE
    elif knob == "adaptive":
        # windows of whole base windows (time.dt_couple) from the smallest
        # bound up: the base window is that bound
        s["adaptive"] = True
        s["tolerance"] = value
        s["window"] = ADAPTIVE_BOUNDS[0]
        s["scheme"] = "gauss-seidel"
    elif knob == "dem_dt":
        s["dem_dt"] = value
    elif knob == "model":
        s["model"] = value
    elif knob == "dx":
        s["dx"] = value
    elif knob == "fv_dx":
        s["model"] = "fv"
        s["dx"] = value
    elif knob == "flow_dt":
        if s["model"] == "fv":
            return None  # the finite-volume model sets its own sub-steps (fv.cfl)
        s["flow_dt"] = value if abs(value - s["window"]) > 1e-12 else None
    elif knob == "floes":
        s["floes"] = int(value)
        # the same ice volume: thickness kept, the diameter scaled; the DEM step with it
        # (the contact's stable step goes with sqrt(m), m with d^2 at one thickness:
        # the same margin below it, docs/scene-ice.md numerics.dt_fraction)
        s["diameter"] = base["diameter"] * math.sqrt(base["floes"] / float(value))
        s["dem_dt"] = round(base["dem_dt"] * min(1.0, s["diameter"] / base["diameter"]), 6)
    return s


def setting_key(s):
    return tuple(sorted((k, (round(v, 9) if isinstance(v, float) else v)) for k, v in s.items()))


def apply_setting(sc, s):
    import copy

    sc = copy.deepcopy(sc)
    t = sc["time"]
    t["dt_couple"] = s["window"]
    t.pop("output_interval", None)    # every window: peaks and impulses need them all
    t.pop("snapshot_interval", None)  # no floe snapshots: the ice front comes from /ice/volume
    co = sc.setdefault("coupling", {})
    co["scheme"] = s["scheme"]
    if s["scheme"] == "implicit":
        co["implicit"] = {"tolerance": s["tolerance"]}
    if s["adaptive"]:
        co["window"] = {"adaptive": True, "tolerance": s["tolerance"],
                        "min": ADAPTIVE_BOUNDS[0], "max": ADAPTIVE_BOUNDS[1]}
        # windows land on output times: rows every base window would hold
        # every window at the base one, so the rows are ADAPTIVE_BOUNDS[1]
        # apart (the pier peaks of these runs are means over that time)
        t["output_interval"] = ADAPTIVE_BOUNDS[1]
    sc["ice"].setdefault("numerics", {})["dt"] = s["dem_dt"]
    sc["ice"]["pack"]["count"] = s["floes"]
    sc["ice"].setdefault("floe", {})["diameter"] = round(s["diameter"], 6)
    fl = sc.setdefault("flow", {})
    fl["model"] = s["model"]
    if s["flow_dt"]:
        fl["dt"] = s["flow_dt"]
    else:
        fl.pop("dt", None)
    sc["channel"]["spacing"] = s["dx"]
    return sc


def write_scene(sc, path, note):
    import yaml

    with open(path, "w") as f:
        f.write("# %s (written by tools/speed_error.py)\n" % note)
        yaml.safe_dump(sc, f, sort_keys=False, default_flow_style=None)


def build_dir():
    return os.environ.get("ICEJAM_BUILD_DIR", os.path.join(ROOT, "build"))


def supported(sc, s, work, label):
    """Whether the build accepts the knob's keys: the DEM's scene check on the case's scene."""
    p = os.path.join(work, "probe-%s.yaml" % label)
    write_scene(apply_setting(sc, s), p, "probe of the keys of knob %s" % label)
    r = subprocess.run([os.path.join(build_dir(), "dem_service", "icejam-dem"), "--scene", p, "--check",
                        "--quiet"], capture_output=True, text=True)
    if r.returncode != 0:
        msg = (r.stderr or r.stdout).strip().splitlines()
        # the probe's own path (a scratch file) is no part of the message
        return False, msg[0].replace(p, os.path.basename(p)) if msg else "refused (exit %d)" % r.returncode
    return True, ""


# -------------------------------------------------------------------- runs
def load_avg():
    try:
        with open("/proc/loadavg") as f:
            return [float(x) for x in f.read().split()[:3]]
    except OSError:
        return [float("nan")] * 3


REUSE = False  # --reuse: a run whose folder holds the same scene, finished ok, is not run again


def run_scene(scene, out, restart=None):
    """launch/run.sh SCENE --out OUT [--restart CKPT]; (ok, message, load1 at the start)."""
    import json

    with open(scene) as f:
        text = f.read()
    mark = out + ".done.json"
    if REUSE and os.path.exists(mark):
        with open(mark) as f:
            done = json.load(f)
        if done.get("scene") == text and done.get("restart") == restart:
            return True, "", done["load1"]
    env = dict(os.environ, IJ_RUN_NO_BUILD="1", ICEJAM_BUILD_DIR=build_dir())
    cmd = ["bash", os.path.join(ROOT, "launch", "run.sh"), scene, "--out", out]
    if restart:
        cmd += ["--restart", restart]
    load1 = load_avg()[0]
    if os.path.exists(mark):
        os.remove(mark)
    with open(out + ".out", "w") as log:
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env).returncode
    if rc == 0:
        with open(mark, "w") as f:
            json.dump({"scene": text, "restart": restart, "load1": load1}, f)
        return True, "", load1
    why = ""
    with open(out + ".out") as f:
        lines = [ln.strip() for ln in f if ln.strip()]
    for ln in lines:
        if ": error: " in ln:   # the first error a service or the launcher reports
            why = ln.split(": error: ", 1)[1]
            break
    why = why or (lines[-1] if lines else "exit %d" % rc)
    # no path of this machine in the page: the run's folder goes
    return False, why.replace(os.path.dirname(out) + "/", ""), load1


class Run:
    """What the comparison needs of one run's results.h5."""

    def __init__(self, d, ics):
        import h5py
        import numpy as np

        with h5py.File(os.path.join(d, "results.h5"), "r") as f:
            self.release = float(f.attrs.get("barrier_removed_at", float("nan")))
            self.wall = max(float(f["run/" + s].attrs["wall_seconds"]) for s in ("flow", "dem")
                            if "run/" + s in f)
            # the windows the run took (/coupling/window: one row per window,
            # adaptive or fixed), else the base windows
            self.windows = (int(f["coupling/window"].shape[0]) if "coupling/window" in f
                            else int(f.attrs["nsteps"]))
            self.dt_couple = float(f.attrs["dt_couple"])
            x = f["sections/chainage"][()]
            zb = f["sections/z_bed"][()]
            self.t_flow = f["flow/time"][()]
            self.gauges = {}
            for g in f["gauges"]:
                xg = float(f["gauges/" + g].attrs["chainage"])
                self.gauges[g] = (f["gauges/%s/stage" % g][()], float(np.interp(xg, x, zb)))
            q = f["flow/discharge"][()]
            self.q_ics = np.array([np.interp(ics, x, row) for row in q])
            self.t_ice = f["ice/time"][()]
            self.front = np.array([front(x, v) for v in f["ice/volume"][()]])
            self.t_f = f["forces/time"][()]
            fp = f["forces/piers"][()] if "forces/piers" in f else np.zeros((len(self.t_f), 0, 3))
            self.e_err = f["energy/error"][()] if "energy/error" in f else np.zeros(0)
        self.dt_f = np.diff(np.concatenate([[self.t_f[0] - self.dt_couple], self.t_f])) if len(self.t_f) \
            else np.zeros(0)
        self.tot = np.sqrt((fp.sum(axis=1) ** 2).sum(axis=1))  # |total force on the piers| [nt] N
        self.each = np.sqrt((fp ** 2).sum(axis=2))            # |force on each pier| [nt, npier] N

    def scalars(self, span):
        """Peak and impulse of the total and of each pier's force over the windows that end
        inside span (lo, hi)."""
        import numpy as np

        k = (self.t_f > span[0] + 1e-9) & (self.t_f <= span[1] + 1e-9)
        if not k.any():
            z = np.zeros(self.each.shape[1])
            return 0.0, 0.0, z, z
        dt = self.dt_f[k]
        return (float(np.max(self.tot[k])), float(np.sum(self.tot[k] * dt)), self.each[k].max(axis=0),
                (self.each[k] * dt[:, None]).sum(axis=0))


def front(x, v):
    """Chainage below which 95 % of the ice volume lies (linear between sections)."""
    import numpy as np

    c = np.cumsum(v)
    if not len(c) or c[-1] <= 0:
        return float("nan")
    c = c / c[-1]
    k = int(np.searchsorted(c, 0.95))
    if k == 0:
        return float(x[0])
    return float(x[k - 1] + (0.95 - c[k - 1]) / (c[k] - c[k - 1]) * (x[k] - x[k - 1]))


def series_error(t, y, tr, yr, span):
    """Max and RMS of y - yr at the times of y inside the reference's rows and span."""
    import numpy as np

    lo, hi = max(tr[0], span[0]), min(tr[-1], span[1])
    ok = (t >= lo - 1e-9) & (t <= hi + 1e-9) & np.isfinite(y)
    if not ok.any():
        return float("nan"), float("nan")
    d = y[ok] - np.interp(t[ok], tr, yr)
    d = d[np.isfinite(d)]
    return float(np.max(np.abs(d))), float(np.sqrt(np.mean(d * d)))


def errors(r, ref, ens, span):
    """quantity -> relative error of run r (see QUANTITIES) over the times of span; ref the
    reference, ens the ensemble (the reference and its members) for the chaotic scalars."""
    import numpy as np

    e = {}
    smax, srms = [], []
    for g, (h, zb) in ref.gauges.items():
        if g not in r.gauges:
            continue
        depth = float(np.mean(h - zb))
        m, s = series_error(r.t_flow, r.gauges[g][0], ref.t_flow, h, span)
        e["stage_max:" + g] = m / depth
        e["stage_rms:" + g] = s / depth
        smax.append(m / depth)
        srms.append(s / depth)
    e["stage_max"] = max(smax)
    e["stage_rms"] = max(srms)
    qn = float(np.mean(np.abs(ref.q_ics)))
    e["discharge_ics"] = series_error(r.t_flow, r.q_ics, ref.t_flow, ref.q_ics, span)[0] / qn
    inspan = (ref.t_ice >= span[0] - 1e-9) & (ref.t_ice <= span[1] + 1e-9) & np.isfinite(ref.front)
    fr = ref.front[inspan]
    travel = max(float(fr.max() - fr.min()) if len(fr) else 0.0, 3.0)
    e["ice_front"] = series_error(r.t_ice, r.front, ref.t_ice, ref.front, span)[0] / travel
    rs = r.scalars(span)
    es = [m.scalars(span) for m in ens]
    pbar = float(np.mean([x[0] for x in es]))
    ibar = float(np.mean([x[1] for x in es]))
    e["pier_peak"] = abs(rs[0] - pbar) / pbar if pbar > 0 else 0.0
    e["pier_impulse"] = abs(rs[1] - ibar) / ibar if ibar > 0 else 0.0
    pe = np.mean([x[2] for x in es], axis=0)
    ie = np.mean([x[3] for x in es], axis=0)
    worst_p = worst_i = 0.0
    for j in range(len(pe)):
        ep = abs(rs[2][j] - pe[j]) / pe.max() if pe.max() > 0 else 0.0
        ei = abs(rs[3][j] - ie[j]) / ie.max() if ie.max() > 0 else 0.0
        e["pier_peak:%d" % (j + 1)] = ep
        e["pier_impulse:%d" % (j + 1)] = ei
        worst_p, worst_i = max(worst_p, ep), max(worst_i, ei)
    e["pier_peak_worst"] = worst_p
    e["pier_impulse_worst"] = worst_i
    e["energy_budget"] = float(np.max(np.abs(r.e_err))) if len(r.e_err) else float("nan")
    return e


def against(q):
    return QUANTITIES[q.split(":")[0]][1]


def fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "%.6g" % v
    return str(v)


def describe(s, base):
    """What a setting changes from the baseline, in scene keys."""
    parts = []
    if s["scheme"] != base["scheme"] or s["window"] != base["window"]:
        parts.append("window %g s %s" % (s["window"], s["scheme"]))
    if s["scheme"] == "implicit":
        parts.append("implicit tolerance %g" % s["tolerance"])
    if s["adaptive"]:
        parts.append("adaptive window, tolerance %g" % s["tolerance"])
    if s["dem_dt"] != base["dem_dt"]:
        parts.append("DEM dt %g s" % s["dem_dt"])
    if s["model"] != base["model"]:
        parts.append(s["model"])
    if s["dx"] != base["dx"]:
        parts.append("dx %g m" % s["dx"])
    if s["flow_dt"]:
        parts.append("flow dt %g s" % s["flow_dt"])
    if s["floes"] != base["floes"]:
        parts.append("%d floes of %.2f m" % (s["floes"], s["diameter"]))
    return ", ".join(parts) or "baseline"


# ------------------------------------------------------------------ report
def report(a):
    t0 = time.time()
    load0 = load_avg()
    out = os.path.abspath(a.out)
    work = os.path.abspath(a.work or os.path.join(ROOT, "runs", "speed-vs-error"))
    os.makedirs(out, exist_ok=True)
    os.makedirs(work, exist_ok=True)
    cases = [c for c in a.cases.split(",") if c]
    for c in cases:
        if c not in CASES:
            die("unknown case '%s' (%s)" % (c, ", ".join(CASES)), 2)
    refset = QUICK_REFERENCE if a.quick else REFERENCE
    nens = 2 if a.quick else ENSEMBLE
    rows, notes, results = [], [], {}
    for cname in cases:
        c = CASES[cname]
        sc = case_scene(cname, a.quick)
        base = baseline(sc)
        ref_s = dict(base, **refset)
        ics = float(((sc.get("structure") or {}).get("pier_row") or {}).get("chainage",
                                                                             sc["channel"]["length"]))
        span = (-float("inf"), float("inf"))  # the whole run is compared
        cdir = os.path.join(work, cname)
        os.makedirs(cdir, exist_ok=True)
        # the reference, with a checkpoint at the barrier's release for the members
        rsc = apply_setting(sc, ref_s)
        rsc["checkpoint"] = {"at_release": True}
        rpath = os.path.join(cdir, "reference.yaml")
        write_scene(rsc, rpath, "case %s: the reference" % cname)
        print("report: %s: the reference (%s)" % (cname, describe(ref_s, base)), flush=True)
        rout = os.path.join(cdir, "reference")
        ok, why, load1 = run_scene(rpath, rout)
        if not ok:
            die("case %s: the reference failed: %s (see %s.out)" % (cname, why, rout))
        ref = Run(rout, ics)
        ck = sorted(d for d in os.listdir(os.path.join(rout, "checkpoints")) if d.startswith("step_"))
        if not ck:
            die("case %s: the reference wrote no checkpoint at the release" % cname)
        ckpt = os.path.join(rout, "checkpoints", ck[0])
        members = []
        for k in range(1, nens + 1):
            msc = dict(rsc, seed=int(rsc.get("seed", 1)) + 100 + k,
                       checkpoint={"restart_perturbation": PERTURBATION})
            mpath = os.path.join(cdir, "member-%d.yaml" % k)
            write_scene(msc, mpath, "case %s: ensemble member %d" % (cname, k))
            print("report: %s: ensemble member %d of %d (restart from %s)" % (cname, k, nens, ck[0]),
                  flush=True)
            mout = os.path.join(cdir, "member-%d" % k)
            mok, mwhy, _ = run_scene(mpath, mout, ckpt)
            if not mok:
                die("case %s: ensemble member %d failed: %s (see %s.out)" % (cname, k, mwhy, mout))
            members.append(Run(mout, ics))
        ens = [ref] + members
        # the floor: the largest error of an ensemble member (time series: against the
        # reference; chaotic scalars: any member's, the reference's too, against the mean)
        floor = {}
        for m in ens:
            for q, v in errors(m, ref, ens, span).items():
                if m is ref and against(q) != "ensemble mean":
                    continue
                if against(q) == "budget":
                    continue
                floor[q] = max(floor.get(q, 0.0), v)
        runs = [("reference", "", ref_s, ref, "ok", "", load1)]
        seen = {setting_key(ref_s): "reference"}
        for knob, label, ladder, qladder in KNOBS:
            values = qladder if a.quick else (ladder[cname] if isinstance(ladder, dict) else ladder)
            if not values:
                continue
            probe = setting_for(base, knob, values[0])
            if probe is None:
                continue
            if knob in ("implicit", "adaptive"):
                yes, why = supported(sc, probe, cdir, knob)
                if not yes:
                    n = "%s: knob '%s' skipped: this build refuses its scene keys (%s)" % (cname, knob, why)
                    print("report: " + n, flush=True)
                    notes.append(n)
                    continue
            for v in values:
                s = setting_for(base, knob, v)
                if s is None:
                    continue
                key = setting_key(s)
                name = "%s-%s" % (knob, v)
                if key in seen:
                    # the same setting already ran (the baseline is on every ladder)
                    prev = [r for r in runs if r[0] == seen[key]][0]
                    runs.append((name, knob, s, prev[3], prev[4], prev[5], prev[6], seen[key]))
                    continue
                seen[key] = name
                p = os.path.join(cdir, name + ".yaml")
                write_scene(apply_setting(sc, s), p, "case %s: knob %s = %s" % (cname, knob, v))
                print("report: %s: %s = %s" % (cname, knob, v), flush=True)
                o = os.path.join(cdir, name)
                ok, why, load1 = run_scene(p, o)
                if ok:
                    runs.append((name, knob, s, Run(o, ics), "ok", "", load1))
                else:
                    print("report: %s: %s = %s failed: %s" % (cname, knob, v, why), flush=True)
                    runs.append((name, knob, s, None, "failed", why, load1))
        results[cname] = {"base": base, "ref": ref_s, "runs": runs, "floor": floor, "ens": ens,
                          "ckpt": ck[0], "sc": sc, "span": span}
        for entry in runs:
            name, knob, s, r, status, why, load1 = entry[:7]
            errs = errors(r, ref, ens, span) if r else {}
            value = "" if knob == "" else (s["tolerance"] if knob == "adaptive" else
                                           {"window": s["window"], "jacobi": s["window"],
                                            "implicit": s["window"], "dem_dt": s["dem_dt"],
                                            "model": s["model"], "dx": s["dx"], "fv_dx": s["dx"],
                                            "flow_dt": s["flow_dt"] or s["window"],
                                            "floes": s["floes"]}[knob])
            common = {"case": cname, "kind": c["kind"], "run": name, "knob": knob or "reference",
                      "value": fmt(value), "scheme": s["scheme"], "window_s": fmt(s["window"]),
                      "dem_dt_s": fmt(s["dem_dt"]), "flow_model": s["model"], "dx_m": fmt(s["dx"]),
                      "flow_dt_s": fmt(s["flow_dt"] or s["window"]), "floes": s["floes"],
                      "knob_tolerance": fmt(s["tolerance"]), "reach_m": fmt(float(sc["channel"]["length"])),
                      "duration_s": fmt(float(sc["time"]["duration"])),
                      "wall_s": "%.3f" % r.wall if r else "", "windows": r.windows if r else "",
                      "load1": "%.2f" % load1, "status": status if status == "ok" else "failed: " + why}
            qs = errs.keys() if r else [q for q in QUANTITIES]
            for q in qs:
                rows.append(dict(common, quantity=q, against=against(q),
                                 error="%.6g" % errs[q] if r else "",
                                 floor="%.6g" % floor.get(q, 0.0) if against(q) != "budget" else ""))
    with open(os.path.join(out, "speed-vs-error.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_COLUMNS)
        w.writeheader()
        w.writerows(rows)
    figs = figures(results, out)
    page(results, out, figs, notes, a.quick, t0, load0)
    print("report: %s/speed-vs-error.md, speed-vs-error.csv and %d figures in %.0f s" %
          (out, len(figs), time.time() - t0), flush=True)


def figures(results, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    cases = list(results)
    for g, gtitle in GROUPS.items():
        qs = [q for q in QUANTITIES if QUANTITIES[q][0] == g]
        fig, axs = plt.subplots(len(qs), len(cases), figsize=(6.4 * len(cases), 4.2 * len(qs)),
                                squeeze=False)
        for j, cname in enumerate(cases):
            R = results[cname]
            for i, q in enumerate(qs):
                ax = axs[i][j]
                ref_wall = R["runs"][0][3].wall
                ax.axhline(ref_wall, color="k", ls=":", lw=1, label="reference (%.1f s)" % ref_wall)
                fl = R["floor"].get(q, 0.0)
                lines = []
                for knob, label, _, _ in KNOBS:
                    pts = []
                    for e in R["runs"]:
                        if e[1] != knob or e[3] is None:
                            continue
                        err = errors(e[3], R["ens"][0], R["ens"], R["span"])[q]
                        if math.isfinite(err):
                            pts.append((e[0].split("-", 1)[1], err, e[3].wall))
                    if pts:
                        lines.append((label, pts))
                xs = [p[1] for _, pts in lines for p in pts if p[1] > 0] + ([fl] if fl > 0 else [])
                lo = max(1e-4, min(xs + [1e-2]) / 3)   # an error of 0 is drawn at the left edge
                hi = max(1.0, 2 * max(xs + [0.5]))
                for label, pts in lines:
                    ln, = ax.plot([max(p[1], lo) for p in pts], [p[2] for p in pts], "o-", ms=4, label=label)
                    for v, x, y in pts:
                        ax.annotate(v, (max(x, lo), y), fontsize=6, color=ln.get_color(),
                                    xytext=(3, 2), textcoords="offset points")
                if fl > 0:
                    ax.axvspan(lo, fl, color="0.85", zorder=0,
                               label="below the ensemble spread (%.2g): not resolvable" % fl)
                for tgt in TARGETS:
                    ax.axvline(tgt, color="0.6", lw=0.6, ls="--")
                ax.set_xlim(lo, hi)
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.set_xlabel(q + " (relative error; 0 at the left edge)")
                ax.set_ylabel("wall time (s)")
                ax.set_title("%s: %s" % (cname, q), fontsize=9)
                ax.grid(True, which="both", alpha=0.3)
                ax.legend(fontsize=6, loc="best")
        fig.suptitle("work-precision: %s (generated by %s)" % (gtitle, COMMAND), fontsize=10)
        fig.tight_layout()
        n = "speed-vs-error-%s.png" % g
        fig.savefig(os.path.join(out, n), dpi=80)
        plt.close(fig)
        names.append(n)
    return names


def cheapest(R, q, tgt):
    fl = R["floor"].get(q, 0.0)
    if against(q) != "budget" and tgt < fl:
        return "not resolvable (ensemble spread %.2g %%)" % (100 * fl)
    best = None
    for e in R["runs"][1:]:
        if e[3] is None or (len(e) > 7):
            continue
        err = errors(e[3], R["ens"][0], R["ens"], R["span"])[q]
        if math.isfinite(err) and err <= tgt and (best is None or e[3].wall < best[2]):
            best = (describe(e[2], R["base"]), err, e[3].wall)
    if best is None:
        return "no run"
    return "%s (%.2g %%, %.1f s)" % (best[0], 100 * best[1], best[2])


def page(results, out, figs, notes, quick, t0, load0):
    import platform

    load1 = load_avg()
    cpu = ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = [ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")][0]
    except (OSError, IndexError):
        pass
    L = []
    L.append("<!-- generated by `%s`%s (tools/speed_error.py): do not edit by hand -->" %
             (COMMAND, " --quick" if quick else ""))
    L.append("# Speed against error: the coupled system")
    L.append("")
    L.append("Generated by `%s%s` (tools/speed_error.py), never edited by hand: "
             "the page, `speed-vs-error.csv` and the figures come from one run of the command. "
             "`launch/bench.sh suggest SCENE --tolerance 5%%` reads the CSV and suggests a setting." %
             (COMMAND, " --quick" if quick else ""))
    L.append("")
    L.append("**Machine:** %d cores, %s, %s %s; load average %.2f / %.2f / %.2f (1, 5, 15 min) at the "
             "start, %.2f / %.2f / %.2f at the end (the machine is shared: the wall times carry its "
             "load; each run's 1-min load at its start is in the CSV). The command ran %.0f s." %
             ((os.cpu_count() or 0), cpu or "unknown CPU", platform.system(), platform.release(),
              load0[0], load0[1], load0[2], load1[0], load1[1], load1[2], time.time() - t0))
    L.append("")
    L += page_method(results, quick)
    for n in notes:
        L.append("- **Skipped:** " + n)
    if notes:
        L.append("")
    for cname, R in results.items():
        c = CASES[cname]
        base = R["base"]
        L.append("## Case `%s`: %s" % (cname, c["title"]))
        L.append("")
        L.append("Baseline (every knob run changes one setting from it): window %g s %s, DEM dt %g s, "
                 "%s, dx %g m, flow dt = window, %d floes of %.2f m, %g s simulated. Reference: %s. "
                 "Ensemble: the reference and %d members restarted from its checkpoint at the release "
                 "(`%s`), each with its own seed and every floe's velocity perturbed by up to %g m/s "
                 "(`checkpoint.restart_perturbation`)." %
                 (base["window"], base["scheme"], base["dem_dt"], base["model"], base["dx"], base["floes"],
                  base["diameter"], float(R["sc"]["time"]["duration"]), describe(R["ref"], base),
                  len(R["ens"]) - 1, R["ckpt"], PERTURBATION))
        if cname == "release":
            L.append("")
            L.append("The barrier goes on the clock (`structure.barrier.remove_at: %g`), once the pack "
                     "has settled on it, rather than at equilibrium (`release: equilibrium`): the time "
                     "that criterion fires depends on the window and the step, and runs that "
                     "release different jams at different times do not compare." % c["remove_at"])
        L.append("")
        L.append("Cheapest run within 1 %, 5 % and 10 % error (its error and wall time); "
                 "\"not resolvable\": the target is below the ensemble spread, so no run can be "
                 "said to meet it; \"no run\": none of the runs did.")
        L.append("")
        L.append("| quantity | floor (spread) | 1 % | 5 % | 10 % |")
        L.append("| --- | --- | --- | --- | --- |")
        for q in QUANTITIES:
            fl = "-" if against(q) == "budget" else "%.2g %%" % (100 * R["floor"].get(q, 0.0))
            L.append("| %s | %s | %s |" % (q, fl, " | ".join(cheapest(R, q, t) for t in TARGETS)))
        L.append("")
        L.append("Every run (errors in %; wall time: the slower service's own wall time, from "
                 "`/run/flow`, `/run/dem` of results.h5):")
        L.append("")
        head = ["stage_max", "stage_rms", "discharge_ics", "ice_front", "pier_peak",
                "pier_impulse", "energy_budget"]
        L.append("| run | setting | wall (s) | windows | release (s) | " + " | ".join(head) + " |")
        L.append("| --- | --- | --- | --- | --- | " + " | ".join("---" for _ in head) + " |")
        for e in R["runs"]:
            name, knob, s, r, status, why = e[:6]
            if len(e) > 7:
                continue
            if r is None:
                L.append("| %s | %s | failed: %s | | | %s |" % (name, describe(s, base), why.replace("|", "/"),
                                                            " | ".join("" for _ in head)))
                continue
            er = errors(r, R["ens"][0], R["ens"], R["span"])
            L.append("| %s | %s | %.2f | %d | %.2f | %s |" % (name, describe(s, base), r.wall, r.windows,
                                                             r.release,
                                                             " | ".join("%.2g" % (100 * er[q]) for q in head)))
        L.append("")
    L.append("## Figures")
    L.append("")
    L.append("Work-precision diagrams, one per quantity group: error on the x axis, wall time on "
             "the y axis, log-log, one line per knob (each point labelled with the knob's value); the "
             "grey band is below the ensemble spread (not resolvable), the dashed lines are 1, 5 and "
             "10 %, the dotted line the reference's wall time. An error of exactly 0 is drawn at the left edge.")
    L.append("")
    for n in figs:
        L.append("![%s](%s)" % (n, n))
        L.append("")
    with open(os.path.join(out, "speed-vs-error.md"), "w") as f:
        f.write("\n".join(L).rstrip() + "\n")


def page_method(results, quick):
    L = ["## Method", ""]
    L.append("Each case runs a **reference** at the tightest settings (%s), then one run per value of each knob, every other knob at "
             "the case's baseline (its base scene's settings). Every run goes through `launch/run.sh` "
             "and writes a row every window (peaks and impulses need every window). A restart may not "
             "change the window, the step, the model or the floes (`ij_scene_restart_hash`, "
             "docs/scene.md), so each knob run runs its case from t = 0, preparation included; the "
             "ensemble members restart from the reference's checkpoint at the release, so the "
             "preparation of the ensemble runs once." %
             ("coupling window %g s; with --quick only the window is tightened" % QUICK_REFERENCE["window"]
              if quick else "coupling window %g s, DEM step %g s; the flow's sections those of the "
              "case (the Preissmann model refuses the default scene at 1.5 m: the pack's toe makes "
              "the flow supercritical there), so the dx runs measure the difference from 3 m, not "
              "a converged error" % (REFERENCE["window"], REFERENCE["dem_dt"])))
    L.append("")
    L.append("**Errors** (relative, so that 1 %, 5 %, 10 % mean one thing for every quantity):")
    L.append("")
    for q, (g, ag, text) in QUANTITIES.items():
        L.append("- `%s`: %s; against the %s." % (q, text, ag))
    L.append("")
    L.append("Time series are compared at the run's own output times, the reference interpolated "
             "linearly in time between its rows (its rows are at least as fine); the pier forces are "
             "the window means of results.h5 `/forces/piers`, their impulse the sum of |F| times the "
             "window. The CSV also holds every gauge (`stage_max:NAME`) and every pier "
             "(`pier_peak:J`).")
    L.append("")
    L.append("**Chaos and the floor.** The ice run is chaotic: two runs that differ by a 1 mm/s "
             "perturbation of the floe velocities at the release (far below the flow's speed) end with "
             "different pier-force peaks. The peaks and impulses are therefore compared with the mean "
             "of the ensemble (the reference and its perturbed members), and every quantity has a "
             "**floor**: the largest error of an ensemble member (the time series against the "
             "reference, the peaks and impulses against the mean). An error below the floor is not "
             "resolvable: such a run cannot be told from the reference, and a target below it is "
             "reported as not resolvable rather than met. The floor is the largest of %d members, "
             "which share everything before the release (the pack pressed on the barrier is "
             "chaotic too, and a knob run differs from the reference from t = 0): a small sample, "
             "a lower bound of the spread." % (len(next(iter(results.values()))["ens"]) - 1)
             if results else "")
    L.append("")
    L.append("**Knobs:** " + "; ".join("%s (%s)" % (label, ", ".join(
        str(v) for v in (ladder if not isinstance(ladder, dict) else
                         sorted(set(sum(ladder.values(), [])))))) for _, label, ladder, _ in KNOBS) +
        ". The floe count keeps the ice volume: the thickness stays, the diameter scales with "
        "1/sqrt(count), and so does the DEM step below the baseline's (the contact's stable step "
        "goes with sqrt(m), m with d^2: the same margin); the flow's floe size of eq 5 (`flow.floe`) stays the Table 1 floe, so only "
        "the DEM's discretisation of the ice changes. `implicit` (`coupling.scheme: implicit`, "
        "`coupling.implicit.tolerance`) and `adaptive` (`coupling.window: {adaptive, tolerance, min "
        "%g, max %g}`, on base windows `time.dt_couple` = min, rows every max: windows land on "
        "output times, so the adaptive runs' pier peaks are means over max) run only when the "
        "build accepts their keys (the DEM's scene check); otherwise the page says they were "
        "skipped." % ADAPTIVE_BOUNDS)
    L.append("")
    return L


# ----------------------------------------------------------------- suggest
def parse_tolerance(text):
    t = text.strip()
    try:
        if t.endswith("%"):
            v = float(t[:-1]) / 100.0
        else:
            v = float(t)
            if v >= 1:
                raise ValueError
    except ValueError:
        die("--tolerance '%s': give a percentage (5%%) or a fraction below 1 (0.05)" % text, 2)
    if not (v > 0):
        die("--tolerance '%s' must be above 0" % text, 2)
    return v


def scene_kind(sc):
    if "ice" not in sc:
        return "flow"
    st = sc.get("structure") or {}
    b = st.get("barrier") if isinstance(st, dict) else None
    pack = (sc["ice"] or {}).get("pack") or {}
    if isinstance(b, dict) and (b.get("release") == "equilibrium" or pack.get("prepare") == "rest"):
        return "release"
    return "ice run"


def suggest(a):
    tol = parse_tolerance(a.tolerance)
    sc = load_yaml(a.scene)
    kind = scene_kind(sc)
    csvp = a.csv or os.path.join(ROOT, "docs", "speed-vs-error.csv")
    try:
        with open(csvp, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        die("cannot read %s: %s (run launch/bench.sh report first)" % (csvp, e.strerror))
    if not rows or any(c not in rows[0] for c in CSV_COLUMNS):
        die("%s is not a speed-vs-error table (columns %s)" % (csvp, ", ".join(CSV_COLUMNS)))
    # the benchmarked case of the scene's kind (a flow alone: the ice-run case's flow quantities)
    ckind = "ice run" if kind == "flow" else kind
    rows = [r for r in rows if r["kind"] == ckind]
    if not rows:
        die("%s has no case of kind '%s' (scene %s)" % (csvp, ckind, a.scene))
    qs = a.quantity or SUGGEST_QUANTITIES[kind]
    for q in qs:
        if not any(r["quantity"] == q for r in rows):
            die("%s has no quantity '%s' (%s)" % (csvp, q, ", ".join(sorted(set(r["quantity"] for r in rows
                                                                                  if ":" not in r["quantity"])))), 2)
    floors = {}
    runs = {}
    for r in rows:
        if r["quantity"] in qs and r["floor"]:
            floors[r["quantity"]] = float(r["floor"])
        if r["knob"] == "reference" or not r["status"] == "ok" or r["quantity"] not in qs:
            continue
        if kind == "flow" and r["knob"] in ("dem_dt", "floes"):
            continue  # knobs of the ice
        runs.setdefault(r["run"], {"row": r, "err": {}})["err"][r["quantity"]] = float(r["error"])
    # a quantity whose ensemble spread exceeds the tolerance cannot tell one setting from
    # another: asked for by name, that is an error; among the kind's defaults, it is left
    # out of the judgement and named in the caveats
    below = [q for q in qs if floors.get(q, 0.0) > tol]
    spread = ", ".join("%s %.2g %%" % (q, 100 * floors[q]) for q in below)
    if below and (a.quantity or len(below) == len(qs)):
        die("no setting reaches %g %% on %s: the ensemble spread there is %s (a single run's value "
            "varies that much with a 1 mm/s perturbation of the floes, whatever the setting: errors "
            "below it are not resolvable, docs/speed-vs-error.md); ask for %.2g %% or more, or run an "
            "ensemble (launch/ensemble.sh)" % (100 * tol, ", ".join(below), spread,
                                               100 * (max if a.quantity else min)(floors[q] for q in below)))
    qs = [q for q in qs if q not in below]
    for v in runs.values():
        v["err"] = {q: e for q, e in v["err"].items() if q in qs}
    cands = [(max(v["err"].values()), float(v["row"]["wall_s"]), n, v) for n, v in runs.items()
             if len(v["err"]) == len(qs)]
    if not cands:
        die("%s holds no finished run of kind '%s'" % (csvp, ckind))
    ok = [c for c in cands if c[0] <= tol]
    if not ok:
        best = min(cands)
        die("no benchmarked setting reaches %g %% on %s: the best, %s, has %.2g %% (on %s); "
            "the reference itself is the only tighter setting measured" %
            (100 * tol, ", ".join(qs), best[2], 100 * best[0], max(best[3]["err"], key=best[3]["err"].get)))
    err, wall, name, v = min(ok, key=lambda c: (c[1], c[0]))
    r = v["row"]
    lines = ["suggestion for %s (%s; from %s, case %s, %s s simulated):" %
             (a.scene, kind, os.path.relpath(csvp) if not os.path.isabs(a.csv or "") else csvp,
              r["case"], r["duration_s"])]
    lines.append("  flow.model: %s, channel.spacing: %s m%s" %
                 (r["flow_model"], r["dx_m"], "" if r["flow_dt_s"] == r["window_s"] else
                  ", flow.dt: %s s" % r["flow_dt_s"]))
    adaptive = r["knob"] == "adaptive"
    lines.append("  time.dt_couple: %s s, coupling.scheme: %s%s%s" %
                 (r["window_s"], r["scheme"],
                  ", coupling.implicit.tolerance: %s" % r["knob_tolerance"] if r["scheme"] == "implicit" else "",
                  ", coupling.window: {adaptive: true, tolerance: %s, min: %g, max: %g}" %
                  ((r["knob_tolerance"],) + ADAPTIVE_BOUNDS) if adaptive else ""))
    if kind != "flow":
        lines.append("  ice.numerics.dt: %s s (benchmarked with %s floes)" % (r["dem_dt_s"], r["floes"]))
    lines.append("  expected error: " + ", ".join("%s %.2g %%" % (q, 100 * v["err"][q]) for q in qs) +
                 " (largest %.2g %%, the target %g %%)" % (100 * err, 100 * tol))
    lines.append("  measured wall time: %.2f s for the benchmark case (run %s, 1-min load %s)" %
                 (wall, name, r["load1"]))
    cav = []
    if below:
        cav.append("not judged, their ensemble spread exceeds %g %%: %s (a single run's value is that "
                   "uncertain whatever the setting; launch/ensemble.sh gives its statistics)" %
                   (100 * tol, spread))
    if kind == "flow":
        cav.append("the scene has no ice: the benchmark is a coupled case, its flow errors include the ice's")
    else:
        n = ((sc["ice"] or {}).get("pack") or {}).get("count")
        if isinstance(n, (int, float)) and n > 0:
            ratio = float(n) / float(r["floes"])
            if ratio > 2 or ratio < 0.5:
                cav.append("the scene has %d floes, the benchmark %s: the errors and the wall time "
                           "scale with the floe count" % (n, r["floes"]))
    length = float((sc.get("channel") or {}).get("length", 0) or 0)
    if length > 0:
        ratio = length / float(r["reach_m"])
        if ratio > 2 or ratio < 0.5:
            cav.append("the scene's reach is %g m, the benchmark's %s m" % (length, r["reach_m"]))
    model = (sc.get("flow") or {}).get("model", "preissmann")
    if model != r["flow_model"]:
        cav.append("the scene runs flow.model %s; the suggestion is %s" % (model, r["flow_model"]))
    dur = float((sc.get("time") or {}).get("duration", 0) or 0)
    if dur > 0 and dur / float(r["duration_s"]) > 2:
        cav.append("the scene runs %g s, the benchmark %s s: errors may grow over a longer run" %
                   (dur, r["duration_s"]))
    lines.append("  this is a suggestion from the benchmark's measured errors, not a guarantee for this scene"
                 + ("; caveats: " + "; ".join(cav) if cav else ""))
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("report")
    r.add_argument("--quick", action="store_true", help="short runs, few knobs (minutes; for tests)")
    r.add_argument("--out", default=os.path.join(ROOT, "docs"))
    r.add_argument("--work", help="folder of the runs (default runs/speed-vs-error)")
    r.add_argument("--cases", default=",".join(CASES))
    r.add_argument("--reuse", action="store_true",
                   help="keep the runs of WORK that finished ok with the same scene (their wall "
                        "times are those measured then; to redraw the page and figures)")
    s = sub.add_parser("suggest")
    s.add_argument("scene")
    s.add_argument("--tolerance", required=True)
    s.add_argument("--csv")
    s.add_argument("--quantity", action="append")
    a = ap.parse_args()
    if a.cmd == "report":
        global REUSE
        REUSE = a.reuse
        report(a)
    else:
        suggest(a)


if __name__ == "__main__":
    main()
