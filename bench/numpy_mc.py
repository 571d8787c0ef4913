#!/usr/bin/env python3
"""A vectorised NumPy implementation of qcar's Monte Carlo at one design,
used only as a speed baseline for `qcar bench` (README, Performance).

The same work as `qcar eval JOB --mc N` at the nominal design, one thread:
the road on the time grid, N Latin-hypercube samples of the 7 uncertain
variables, N Newmark (average acceleration) simulations advanced together
as arrays (the textbook (u, v, a) form with a per-sample inverse of the
effective stiffness), the ISO 2631-1 Wk filter (four bilinear biquads) and
the maximum working space with the static deflection. Sample 0 is replaced
by the mean values, and its a_w / ws_max are printed so that the
implementation can be checked against `qcar eval` on the same road.

Run with Debian's python3-numpy:  /usr/bin/python3 bench/numpy_mc.py
"""
import argparse
import json
import math
import time

import numpy as np


def wk_biquads(dt):
    """Annex A Wk sections as (b0, b1, b2, a1, a2), bilinear at fs = 1/dt."""
    w = lambda f: 2 * math.pi * f
    w1, w2, w3, w4, w5, w6 = w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35)
    q4, q5, q6 = 0.63, 0.91, 0.91
    g = (w5 / w6) ** 2
    sections = [
        ((0, 0, 1), (w1 * w1, math.sqrt(2) * w1, 1)),
        ((1, 0, 0), (1, math.sqrt(2) / w2, 1 / w2**2)),
        ((1, 1 / w3, 0), (1, 1 / (q4 * w4), 1 / w4**2)),
        ((g, g / (q5 * w5), g / w5**2), (1, 1 / (q6 * w6), 1 / w6**2)),
    ]
    k = 2.0 / dt
    out = []
    for b, a in sections:
        nb = (b[0] + b[1] * k + b[2] * k * k, 2 * b[0] - 2 * b[2] * k * k, b[0] - b[1] * k + b[2] * k * k)
        na = (a[0] + a[1] * k + a[2] * k * k, 2 * a[0] - 2 * a[2] * k * k, a[0] - a[1] * k + a[2] * k * k)
        out.append((nb[0] / na[0], nb[1] / na[0], nb[2] / na[0], na[1] / na[0], na[2] / na[0]))
    return out


def norm_ppf(u):
    # Acklam-free: Halley refinement on math.erfc, vectorised through np.vectorize
    # would be slow; numpy has no erfcinv, so use the relation with math.erf inverse
    # via a rational guess and two Newton steps on the CDF.
    t = np.sqrt(-2.0 * np.log(np.minimum(u, 1 - u)))
    x = t - (2.515517 + 0.802853 * t + 0.010328 * t * t) / (1 + 1.432788 * t + 0.189269 * t * t + 0.001308 * t**3)
    x = np.where(u < 0.5, -x, x)
    erf = np.vectorize(math.erf)
    for _ in range(2):
        e = 0.5 * (1 + erf(x / math.sqrt(2))) - u
        d = e * math.sqrt(2 * math.pi) * np.exp(0.5 * x * x)
        x = x - d / (1 + 0.5 * x * d)
    return x


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=10000)
    ap.add_argument("--job", help="a job with explicit road.lines (e.g. the reference vector)")
    args = ap.parse_args()
    n = args.samples
    dt, T, v, m1, g = 1e-3, 5.0, 20.0, 75.5, 9.81
    N = round(T / dt)
    t0 = time.perf_counter()

    if args.job:
        lines = json.load(open(args.job))["road"]["lines"]
        ln = np.array([l["n"] for l in lines]); amp = np.array([l["amplitude"] for l in lines])
        ph = np.array([l["phase"] for l in lines])
    else:
        m = 1000
        dn = (2.83 - 0.011) / m
        ln = 0.011 + (np.arange(m) + 0.5) * dn
        amp = np.sqrt(256e-6 * (ln / 0.1) ** -2 * dn)
        ph = 2 * np.pi * np.random.default_rng(1).random(m)
    t = np.arange(N + 1) * dt
    arg = 2 * np.pi * np.outer(t * v, ln) + ph
    xi = np.sin(arg) @ amp
    om = 2 * np.pi * ln * v
    xid = np.cos(arg) @ (amp * om)

    rng = np.random.default_rng(1)
    mu = np.array([730, 75, 175500, 2500, 100000, 1250, 30000.0])
    sd = np.array([37.5, 6.25, 1250, 0.04 * 2500, 0.04 * 100000, 0.04 * 1250, 0.04 * 30000])
    u01 = (np.argsort(rng.random((7, n)), axis=1).T + rng.random((n, 7))) / n
    X = mu + sd * norm_ppf(u01)
    X[0] = mu
    ms, mc, kp1, css, kss, cs1, ks1 = X.T

    M = np.stack([np.full(n, m1), ms, mc], 1)
    K = np.zeros((n, 3, 3)); C = np.zeros((n, 3, 3))
    K[:, 0, 0] = kp1 + ks1; K[:, 0, 1] = K[:, 1, 0] = -ks1; K[:, 1, 1] = ks1 + kss
    K[:, 1, 2] = K[:, 2, 1] = -kss; K[:, 2, 2] = kss
    C[:, 0, 0] = cs1; C[:, 0, 1] = C[:, 1, 0] = -cs1; C[:, 1, 1] = cs1 + css
    C[:, 1, 2] = C[:, 2, 1] = -css; C[:, 2, 2] = css
    c0, c1, c2 = 4 / dt**2, 4 / dt, 2 / dt
    Kh = K + c2 * C + c0 * np.einsum("ni,ij->nij", M, np.eye(3))
    Ki = np.linalg.inv(Kh)
    s = (ms + mc) * g / ks1
    u = np.zeros((n, 3)); vel = np.zeros((n, 3)); a = np.zeros((n, 3))
    a[:, 0] = kp1 * xi[0] / m1
    bq = wk_biquads(dt)
    z1 = [np.zeros(n) for _ in bq]; z2 = [np.zeros(n) for _ in bq]
    acc = np.zeros(n); wmax = np.abs(s)

    def wk(y):
        for i, (b0, b1, b2, a1, a2) in enumerate(bq):
            o = b0 * y + z1[i]
            z1[i] = b1 * y - a1 * o + z2[i]
            z2[i] = b2 * y - a2 * o
            y = o
        return y

    y = wk(a[:, 2]); acc += y * y
    for k in range(1, N + 1):
        rhs = M * (c0 * u + c1 * vel + a) + np.einsum("nij,nj->ni", C, c2 * u + vel)
        rhs[:, 0] += kp1 * xi[k]
        un = np.einsum("nij,nj->ni", Ki, rhs)
        an = c0 * (un - u) - c1 * vel - a
        vel = vel + 0.5 * dt * (a + an)
        u, a = un, an
        np.maximum(wmax, np.abs(u[:, 1] - u[:, 0] - s), out=wmax)
        y = wk(a[:, 2]); acc += y * y
    aw = np.sqrt(acc / (N + 1))
    el = time.perf_counter() - t0
    print(json.dumps({"samples": n, "seconds": round(el, 3), "us_per_sample": round(el / n * 1e6, 1),
                      "nominal_aw": float(aw[0]), "nominal_ws_max": float(wmax[0]),
                      "aw_mean": float(aw.mean()), "ws_mean": float(wmax.mean())}))


if __name__ == "__main__":
    main()
