#!/usr/bin/python3
"""Checks of a coupled run's results.h5 (tests/coupling/test_real.sh).

  check_run.py balance RESULTS.h5 SCHEME   water mass, ice impulse, ice momentum, jam
  check_run.py same A.h5 B.h5               bit-identical results (loss vs no loss)
  check_run.py replay RUN.h5 REPLAY.h5      open-loop replay reproduces the flow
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
             "forces/piers", "forces/pier_moment", "energy/kinetic", "floes/position"]
    for n in names:
        x, y = fa[n][()], fb[n][()]
        check(x.shape == y.shape and np.array_equal(x, y, equal_nan=True),
              f"{n} identical {x.shape}")


def replay(run, rep):
    fa, fb = h5py.File(run, "r"), h5py.File(rep, "r")
    # Same model, scene, ice and schedule: the replay must give the recorded
    # flow bit for bit (the coupled run itself is one replay of its own ice).
    ta, tb = fa["flow/time"][()], fb["flow/time"][()]
    check(np.array_equal(ta, tb), f"replay times match ({len(ta)} rows)")
    for n in ("flow/stage", "flow/discharge"):
        x, y = fa[n][()], fb[n][()]
        check(x.shape == y.shape and np.array_equal(x, y), f"replay {n} identical")


if __name__ == "__main__":
    {"balance": balance, "same": same, "replay": replay}[sys.argv[1]](*sys.argv[2:])
    sys.exit(1 if fails else 0)
