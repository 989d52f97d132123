#!/usr/bin/env python3
"""Write cazenovia_survey.csv: a synthetic natural channel shaped like the
reach of the paper (Daly & Hopkins; Lever et al. 2000, Cazenovia Creek ICS).

The surveyed sections of the real reach are not public. This channel keeps what
the paper gives (830 m long, bed slope 0.001, room for nine 1.5 m piers at 5.2 m
spacing near the downstream end) and adds what a natural reach has: a width that
varies along the channel, asymmetric banks, a thalweg that wanders across, and
small bed irregularities. Deterministic (no randomness): re-running the script
gives the same file.

Sections every 30 m, 15 points each, y increasing from the right bank to the
left bank. Columns: chainage (m from the upstream end), y (m), z (m).
"""
import math

LENGTH = 830.0
SLOPE = 0.001
Z_DOWN = 100.0       # bed at the downstream end, m
BANK = 5.0           # bank height above the thalweg, m
NPTS = 15


def section(x):
    s = x / LENGTH
    # bottom width 40..50 m, narrowing slightly towards the ICS
    b = 45.0 + 4.0 * math.sin(2.0 * math.pi * 1.5 * s) - 3.0 * s
    m_right = 2.0 + 0.6 * math.sin(2.0 * math.pi * s + 0.7)   # bank side slopes
    m_left = 2.0 + 0.6 * math.cos(2.0 * math.pi * 1.3 * s)
    shift = 2.5 * math.sin(2.0 * math.pi * 2.0 * s)            # thalweg wander
    zb = Z_DOWN + SLOPE * (LENGTH - x)
    pts = []
    yr = -0.5 * b - m_right * BANK
    yl = 0.5 * b + m_left * BANK
    for k in range(NPTS):
        t = k / (NPTS - 1)
        y = yr + (yl - yr) * t
        if y < -0.5 * b:
            z = zb + (-0.5 * b - y) / m_right
        elif y > 0.5 * b:
            z = zb + (y - 0.5 * b) / m_left
        else:
            # a shallow dish, deepest at the thalweg, 0.4 m deeper than the toes
            u = (y - shift) / (0.5 * b)
            z = zb + 0.4 * min(1.0, u * u) - 0.4
        # bed irregularity, a few cm
        z += 0.05 * math.sin(0.37 * x + 1.3 * k)
        pts.append((y, z))
    return pts


def main():
    with open("cazenovia_survey.csv", "w") as f:
        f.write("chainage,y,z\n")
        n = int(round(LENGTH / 30.0))
        for i in range(n + 1):
            x = LENGTH * i / n
            for y, z in section(x):
                f.write(f"{x:.3f},{y:.3f},{z:.4f}\n")


if __name__ == "__main__":
    main()
