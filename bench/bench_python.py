#!/usr/bin/env python3
"""qbal.evaluate against a plain NumPy implementation of the same secular laws (docs/python.md).

Both compute, for N orbits, the peaks over a whole year of sun longitude of |q_h| and |q_g|, the
charges per unit mass that cancel SRP's drift of the node and of the perigee (include/qbal/
srp_laws.hpp, lorentz_laws.hpp, peak.hpp: over a full year the peak of c cos th + s sin th is
hypot(c, s)). The population is the one the C++ benchmarks draw (tests/support/random_orbits.hpp):
a 6700..45000 km, e 1e-3..0.8, i 1..179 deg, any h and g, the perigee above ground.

    /usr/bin/python3 bench/bench_python.py [--orbits 1000000] [--repeats 5] [--check]

Run with the package importable (after `bash scripts/qbal.sh run`, or PYTHONPATH=build/ci/python).
--check exits with status 1 when qbal.evaluate is below 5e7 evaluations/s or less than 15 times
as fast as NumPy.
"""
import argparse
import os
import sys
import time

import numpy as np

import qbal

TARGET_PER_S = 5e7
TARGET_RATIO = 15.0

# The library's defaults (include/qbal/environment.hpp), SI.
MU_M3_S2 = 3.986e14
DIPOLE_T_M3 = 8.0e15
EARTH_ROTATION_RAD_S = np.pi / (12.0 * 3600.0)
OBLIQUITY_RAD = np.deg2rad(23.439)
EARTH_RADIUS_M = 6378137.0
SRP_ACCEL_M_S2 = 9.2e-5
DIPOLE_SIGN = -1.0  # 'earth': m = -z


def population(count, seed=1):
    """Orbits (km, deg) drawn uniformly, redrawn where the perigee is under the surface."""
    rng = np.random.default_rng(seed)
    out = [np.empty(0) for _ in range(5)]
    while out[0].size < count:
        u = rng.random((5, count))
        a_km, e = 6700.0 + 38300.0 * u[0], 1e-3 + 0.799 * u[1]
        keep = a_km * 1e3 * (1.0 - e) >= EARTH_RADIUS_M
        draw = (a_km, e, 1.0 + 178.0 * u[2], 360.0 * u[3], 360.0 * u[4])
        out = [np.concatenate([o, d[keep]]) for o, d in zip(out, draw)]
    return [np.ascontiguousarray(o[:count]) for o in out]


def numpy_peaks(a_km, e, i_deg, h_deg, g_deg):
    """Peak |q_h| and |q_g| (C/kg) over a whole year, written out in NumPy."""
    a = a_km * 1e3
    i, h, g = np.deg2rad(i_deg), np.deg2rad(h_deg), np.deg2rad(g_deg)
    si, ci, sh, ch, sg, cg = np.sin(i), np.cos(i), np.sin(h), np.cos(h), np.sin(g), np.cos(g)
    eta = np.sqrt(1.0 - e * e)
    n = np.sqrt(MU_M3_S2 / (a * a * a))
    ce, se = np.cos(OBLIQUITY_RAD), np.sin(OBLIQUITY_RAD)
    # S(th) = (cos th, cos eps sin th, sin eps sin th); P toward perigee, W the orbit normal.
    sp_cos, sp_sin = cg * ch - sg * sh * ci, ce * (cg * sh + sg * ch * ci) + se * sg * si
    sw_cos, sw_sin = sh * si, ce * (-ch * si) + se * ci
    h_scale = 1.5 * SRP_ACCEL_M_S2 * e * sg / (n * a * eta * si)
    g_scale = 1.5 * SRP_ACCEL_M_S2 * eta / (n * a * e)
    hdot_cos, hdot_sin = h_scale * sw_cos, h_scale * sw_sin
    gdot_cos, gdot_sin = g_scale * sp_cos - ci * hdot_cos, g_scale * sp_sin - ci * hdot_sin
    cos_2g = cg * cg - sg * sg
    k = DIPOLE_SIGN * DIPOLE_T_M3 / (a * a * a)
    w = EARTH_ROTATION_RAD_S / n
    lorentz_h = k * (-1.0 / eta**3 + w * (ci / eta) * (1.0 - (1.0 - eta) / (1.0 + eta) * cos_2g))
    lorentz_g = k * (3.0 * ci / eta**3 - (w / eta) * (ci * ci + (ci * ci * (eta * eta - eta - 1.0) + eta)
                                                     / (1.0 + eta) ** 2 * cos_2g))
    return np.hypot(hdot_cos, hdot_sin) / np.abs(lorentz_h), np.hypot(gdot_cos, gdot_sin) / np.abs(lorentz_g)


def best_time(function, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orbits", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args()

    orbits = population(args.orbits)
    qbal_s, result = best_time(lambda: qbal.evaluate(*orbits, sun_longitude_deg=(0, 360)), args.repeats)
    reused_s, _ = best_time(lambda: qbal.evaluate(*orbits, sun_longitude_deg=(0, 360), out=result), args.repeats)
    numpy_s, (q_h, q_g) = best_time(lambda: numpy_peaks(*orbits), max(1, args.repeats // 2))

    # Same laws: the two agree to rounding wherever the charges are defined.
    ok = result["q_status"] == qbal.ChargeStatus.ok
    worst = max(np.max(np.abs(result["peak_q_h_C_kg"][ok] / q_h[ok] - 1.0)),
                np.max(np.abs(result["peak_q_g_C_kg"][ok] / q_g[ok] - 1.0)))
    qbal_rate, numpy_rate = args.orbits / qbal_s, args.orbits / numpy_s
    print(f"orbits: {args.orbits}, cores: {os.cpu_count()}, defined: {np.count_nonzero(ok)}")
    print(f"qbal.evaluate: {qbal_s * 1e3:.2f} ms, {qbal_rate:.3g} evaluations/s (target >= {TARGET_PER_S:.0e})")
    print(f"  with out=:   {reused_s * 1e3:.2f} ms, {args.orbits / reused_s:.3g} evaluations/s (outputs reused)")
    print(f"numpy:         {numpy_s * 1e3:.2f} ms, {numpy_rate:.3g} evaluations/s")
    print(f"speed-up: {qbal_rate / numpy_rate:.1f}x (target >= {TARGET_RATIO:.0f}x); "
          f"largest relative difference: {worst:.2e}")
    if worst > 1e-9:
        print("the two implementations disagree", file=sys.stderr)
        return 1
    if args.check and (qbal_rate < TARGET_PER_S or qbal_rate / numpy_rate < TARGET_RATIO):
        print("below target", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
