"""The results files against docs/outputs.md's table of names, so the two
cannot drift apart:

    /usr/bin/python3 check_names.py DOCS/outputs.md KIND FILE.h5 [KIND FILE.h5 ...]

KIND is a letter of the table's `in` column: C (exporter of a coupled run),
R (flow replay), F (flow standalone), D (DEM standalone). For each file:
every name the table marks KIND is present (a `NAME` in it matches at least
one group), the file holds no dataset the table does not mark KIND, each
dataset's `units` attribute is the table's unit, counters are integers, every
dataset of a timed group has its group's `time` attached as the dimension
scale of its dimension 0, the `time` datasets say what their first row is,
and `/` carries the provenance attributes. Exit 0 or 1 (every failure listed).
"""
import re
import sys

import h5py
import numpy as np

PROVENANCE = ("scene", "program", "version", "flow_model", "scene_path", "scene_hash", "seed",
              "command_line")
# group -> the time dataset that times its datasets (docs/outputs.md, "Time")
SCALE = [(r"^/flow/", "/flow/time"), (r"^/gauges/[^/]+/", "/flow/time"),
         (r"^/ice/", "/ice/time"), (r"^/forces/", "/forces/time"), (r"^/dem/", "/forces/time"),
         (r"^/energy/", "/energy/time"), (r"^/floes/", "/floes/time"),
         (r"^/coupling/", "/coupling/time")]


def doc_table(path):
    """[(regex, unit, kinds, name, integer)] from the results table (the one with
    an `in` column); a dataset is an integer one when its meaning says int64."""
    rows = []
    header = None
    for line in open(path, encoding="utf-8"):
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
        if not cells:
            header = None
            continue
        if cells[:5] == ["name", "shape", "unit", "in", "meaning"]:
            header = cells
            continue
        if header is None or set(cells[0]) <= set("- "):
            continue
        names = re.findall(r"`(/[^`]+)`", cells[0])
        units = [u.strip() for u in cells[2].split(",")] if "," in cells[2] else [cells[2]]
        if len(units) != 1 and len(units) != len(names):
            raise SystemExit(f"{path}: row {cells[0]}: {len(names)} names, {len(units)} units")
        for k, name in enumerate(names):
            rx = "^" + re.escape(name).replace("NAME", "[^/]+") + "$"
            rows.append((rx, units[k] if len(units) > 1 else units[0], cells[3], name,
                         "int64" in cells[4]))
    if not rows:
        raise SystemExit(f"{path}: no table with the columns name | shape | unit | in | meaning")
    return rows


def datasets(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__("/" + n, o) if isinstance(o, h5py.Dataset) else None)
    return out


def check_file(rows, kind, path):
    bad = []
    with h5py.File(path, "r") as f:
        ds = datasets(f)
        want = [r for r in rows if kind in r[2]]
        for rx, unit, _, name, _ in want:
            hit = [n for n in ds if re.match(rx, n)]
            if not hit:
                bad.append(f"{name}: documented for {kind}, missing")
        for n, d in ds.items():
            doc = [r for r in rows if re.match(r[0], n)]
            if not doc:
                bad.append(f"{n}: not in docs/outputs.md")
                continue
            rx, unit, kinds, _, integer = doc[0]
            if kind not in kinds:
                bad.append(f"{n}: documented for {kinds} only, found in a {kind} file")
            u = d.attrs.get("units")
            u = u.decode() if isinstance(u, bytes) else u
            if u != unit:
                bad.append(f"{n}: units {u!r}, the docs say {unit!r}")
            if integer and d.dtype != np.int64:
                bad.append(f"{n}: a counter stored as {d.dtype}")
            if not integer and d.dtype != np.float64:
                bad.append(f"{n}: stored as {d.dtype}, not float64")
            if n.endswith("/time") and n.count("/") == 2 and n.split("/")[1] in (
                    "flow", "ice", "forces", "energy", "floes", "coupling"):
                if "rows" not in d.attrs:
                    bad.append(f"{n}: no 'rows' attribute")
                continue
            for grp, tname in SCALE:
                if re.match(grp, n) and tname in f:
                    if d.shape[0] != f[tname].shape[0]:
                        bad.append(f"{n}: {d.shape[0]} rows, {tname} has {f[tname].shape[0]}")
                    elif len(d.dims[0]) != 1 or d.dims[0][0].name != tname:
                        bad.append(f"{n}: dimension 0 has no time scale {tname}")
                    break
        for a in PROVENANCE:
            if a not in f.attrs:
                bad.append(f"/: provenance attribute '{a}' missing")
    return bad


def main():
    if len(sys.argv) < 4 or len(sys.argv) % 2:
        raise SystemExit(__doc__)
    rows = doc_table(sys.argv[1])
    fails = 0
    for kind, path in zip(sys.argv[2::2], sys.argv[3::2]):
        bad = check_file(rows, kind, path)
        for b in bad:
            print(f"FAIL {path} ({kind}): {b}")
        if not bad:
            print(f"ok {path} ({kind}): every documented name, unit, scale and provenance")
        fails += len(bad)
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
