#!/usr/bin/env python3
"""Harmonics of a run's history.csv (the structure's force and a probe, per sample).

    python3 docs/tools/harmonics.py RUN/history.csv T0 T1 F

For each column after the time, over T0 <= t <= T1 seconds: the least-squares fit
a + b cos(2 pi k F t) + c sin(2 pi k F t) for k = 1, 2, 3, printed as the mean a and the
amplitude hypot(b, c), and the strongest single frequency (1 Hz steps, 20 to 2000 Hz)
of what is left after the three harmonics. Take T1 - T0 a whole number of periods 1/F.
The standard library only (no numpy), so it runs wherever lbrmt's tests do.
"""

import cmath
import math
import sys


def read(path, t0, t1):
    with open(path) as f:
        names = f.readline().strip().split(",")[2:]
        rows = [list(map(float, line.split(","))) for line in f if line.strip()]
    rows = [r for r in rows if t0 <= r[1] <= t1]
    if len(rows) < 8:
        sys.exit(f"{path}: {len(rows)} samples in [{t0}, {t1}] s, 8 or more needed")
    return names, [r[1] for r in rows], [[r[2 + c] for r in rows] for c in range(len(names))]


def solve(a, b):
    """a x = b for a small dense system, by Gaussian elimination with pivoting."""
    n = len(b)
    m = [row[:] + [v] for row, v in zip(a, b)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        for r in range(n):
            if r != i:
                k = m[r][i] / m[i][i]
                m[r] = [x - k * y for x, y in zip(m[r], m[i])]
    return [m[i][n] / m[i][i] for i in range(n)]


def fit(t, x, f):
    """Mean, then (amplitude of harmonic k, cos and sin coefficients) for k = 1..3."""
    cols = [[1.0] * len(t)]
    for k in (1, 2, 3):
        w = 2 * math.pi * k * f
        cols += [[math.cos(w * s) for s in t], [math.sin(w * s) for s in t]]
    a = [[sum(p * q for p, q in zip(ci, cj)) for cj in cols] for ci in cols]
    b = [sum(p * q for p, q in zip(ci, x)) for ci in cols]
    c = solve(a, b)
    residual = [v - sum(ck * col[i] for ck, col in zip(c, cols)) for i, v in enumerate(x)]
    return c[0], [math.hypot(c[1 + 2 * k], c[2 + 2 * k]) for k in range(3)], residual


def strongest(t, r):
    """The frequency (Hz) and amplitude of the largest component of r, 20 to 2000 Hz."""
    n = len(t)
    best = (0.0, 0.0)
    for f in range(20, 2001):
        s = sum(v * cmath.exp(-2j * math.pi * f * u) for v, u in zip(r, t))
        best = max(best, (2 * abs(s) / n, float(f)))
    return best[1], best[0]


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    path, t0, t1, f = sys.argv[1], *map(float, sys.argv[2:])
    names, t, columns = read(path, t0, t1)
    print(f"{len(t)} samples over {t[0]:.4f}-{t[-1]:.4f} s, F = {f} Hz")
    for name, x in zip(names, columns):
        mean, amps, residual = fit(t, x, f)
        freq, amp = strongest(t, residual)
        print(
            f"{name}: mean {mean:.6g}; amplitude at F {amps[0]:.4g}, 2F {amps[1]:.4g}, "
            f"3F {amps[2]:.4g}; left over, strongest {amp:.3g} at {freq:.0f} Hz"
        )


if __name__ == "__main__":
    main()
