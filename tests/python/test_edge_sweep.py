"""Every numeric argument of qbal.evaluate and every numeric field of qbal.Problem across the edges
of its domain and of the doubles, the values tests/cli/edge_values.hpp sweeps for the CLI: zero of
both signs, the subnormal 5e-324, 1e-300, 1e300, the largest finite double, and each bound of the
documented domain plus and minus one ulp. Each call returns finite numbers or named statuses, or
raises qbal.InputError naming the argument; never another exception, never a crash."""
import math
import sys

import numpy as np
import pytest

import qbal

BIG = sys.float_info.max
EARTH_RADIUS_KM = 6378.137


def edge_values(bounds):
    values = [0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e-300, 1e300, -1e300, BIG, -BIG]
    for b in bounds:
        values += [b, math.nextafter(b, -BIG), math.nextafter(b, BIG)]
    return values


LEO = dict(a_km=7100.0, e=0.05, i_deg=45.0, h_deg=40.0, g_deg=63.0)

# The settings both take, with the bounds of their domains (docs/problems.md).
PLANET_CONSTANTS = {
    "srp_accel_m_s2": [0.0, 1.0],
    "mu_km3_s2": [1e-20, 1e20],
    "dipole_T_km3": [1e-20, 1e20],
    "earth_rotation_rad_s": [0.0, 1e20],
    "obliquity_deg": [0.0, 90.0],
    "sun_longitude_deg": [0.0, 360.0],
}

# qbal.evaluate's numeric arguments and keywords, with the bounds of their documented domains.
EVALUATE_ARGUMENTS = {
    "a_km": [0.0, 1e9, EARTH_RADIUS_KM / (1 - 0.05)],
    "e": [0.0, 1.0, 1e-12, 1 - EARTH_RADIUS_KM / 7100.0],
    "i_deg": [0.0, 90.0, 180.0],
    "h_deg": [360.0],
    "g_deg": [360.0],
    **PLANET_CONSTANTS,
    "earth_radius_km": [0.0, 1e9, 7100.0 * (1 - 0.05)],
    "q_max_C_kg": [0.0],
}


# The perigee limit a(1 - e) >= R_E + perigee_altitude_min_km joins these: a refusal of one may
# name another (the box's a, or the limit).
PERIGEE_RELATION = {"a_km", "e", "earth_radius_km", "perigee_altitude_min_km"}


def evaluate_cases():
    for name, bounds in EVALUATE_ARGUMENTS.items():
        for value in edge_values(bounds):
            yield name, value
            if name == "sun_longitude_deg":
                for window in ((0.0, value), (value, 360.0)):
                    yield name, window


def faults_of_result(result):
    """What is wrong with qbal.evaluate's result: a charge that is neither finite nor NaN with a
    status saying why it cannot be defined."""
    faults = []
    for key, status_key in (("peak_q_h_C_kg", "q_h_status"), ("peak_q_g_C_kg", "q_g_status"), ("peak_q_C_kg", "q_status")):
        value, ok = float(result[key]), int(result[status_key]) == int(qbal.ChargeStatus.ok)
        if (ok and not math.isfinite(value)) or (not ok and not math.isnan(value)):
            faults.append(f"{key} = {value} with {status_key} {int(result[status_key])}")
    return faults


def faults_of_refusal(error, name, value):
    """What is wrong with an InputError for `name` = `value`: another field named, or a value echoed
    other than as passed (repr for a pair, the shortest form for a number, as qbal prints them)."""
    faults = []
    # An element's field carries its index for arrays ('e[2, 3]'); a single orbit's is the name.
    if error.field != name and not error.field.startswith(name + "["):
        faults.append(f"names {error.field!r}")
    # A number as qbal prints it (shortest round trip, no ".0"); a range as qbal writes one, LO:HI.
    def shown(x):
        return repr(float(x)).removesuffix(".0")
    typed = f"{shown(value[0])}:{shown(value[1])}" if isinstance(value, tuple) else shown(value)
    if error.value != typed and not (isinstance(value, tuple) and error.value == f"[{typed.replace(':', ', ')}]"):
        faults.append(f"echoes {error.value!r}, not {typed!r}")
    return faults


@pytest.mark.parametrize("model", ["secular", "paper", "quadrature"])
def test_every_evaluate_argument_at_every_edge_returns_finite_numbers_or_raises_naming_it(model):
    results = refusals = 0
    failures = []
    for name, value in evaluate_cases():
        args = dict(LEO)
        settings = {"model": model}
        if name in args:
            args[name] = value
        else:
            settings[name] = value
        try:
            result = qbal.evaluate(*args.values(), **settings)
        except qbal.InputError as error:
            refusals += 1
            if name in PERIGEE_RELATION and error.field == "a_km":
                continue
            failures += [f"{name}={value!r}: {f}: {error}" for f in faults_of_refusal(error, name, value)]
            continue
        results += 1
        failures += [f"{name}={value!r}: {f}" for f in faults_of_result(result)]
    assert not failures, "\n".join(failures)
    assert results > 100
    assert refusals > 50


# qbal.Problem's numeric fields: leo_least_peak.toml's problem, one field swept at a time (an
# element as a fixed value and as either end of its range).
PROBLEM = dict(a_km=(6878.0, 7378.0), e=(0.001, 0.1), i_deg=45.0, h_deg=(0.0, 360.0), g_deg=(0.0, 360.0),
               srp_accel_m_s2=9.2e-5, sun_longitude_deg=(0.0, 360.0), q_max_C_kg=0.03, perigee_altitude_min_km=300.0,
               objective="larger_single_element_charge")
PROBLEM_FIELDS = {
    "a_km": [0.0, 1e9, (EARTH_RADIUS_KM + 300) / (1 - 0.001)],
    "e": [0.0, 1.0, 1 - (EARTH_RADIUS_KM + 300) / 7378.0],
    "i_deg": [0.0, 90.0, 180.0],
    "h_deg": [0.0, 360.0],
    "g_deg": [0.0, 360.0],
    **PLANET_CONSTANTS,
    "earth_radius_km": [0.0, 1e9, 7378.0 * (1 - 0.001) - 300],
    "q_max_C_kg": [0.0],
    "perigee_altitude_min_km": [0.0, 7378.0 * (1 - 0.001) - EARTH_RADIUS_KM],
}

def problem_cases():
    for name, bounds in PROBLEM_FIELDS.items():
        ranged = isinstance(PROBLEM.get(name), tuple)
        for value in edge_values(bounds):
            yield name, value
            if ranged:
                for pair in ((PROBLEM[name][0], value), (value, PROBLEM[name][1])):
                    yield name, pair


def test_every_problem_field_at_every_edge_builds_and_optimizes_or_raises_naming_it():
    results = refusals = 0
    failures = []
    for name, value in problem_cases():
        fields = dict(PROBLEM, **{name: value})
        try:
            summary = qbal.optimize(qbal.Problem(**fields))
        except qbal.InputError as error:
            refusals += 1
            if name in PERIGEE_RELATION and error.field in ("a_km", "perigee_altitude_min_km"):
                continue
            failures += [f"{name}={value!r}: {f}: {error}" for f in faults_of_refusal(error, name, value)]
            continue
        except qbal.SolverError as error:
            # A box with no usable orbit (e = 0: q_g unbounded) is a named outcome, as the CLI's
            # status infeasible; a "please report" is not.
            if not str(error).startswith("no usable orbit") or "please report" in str(error):
                failures.append(f"{name}={value!r}: SolverError: {error}")
            results += 1
            continue
        except Exception as error:  # noqa: BLE001 (the contract: InputError or a result, nothing else)
            failures.append(f"{name}={value!r}: {type(error).__name__}: {error}")
            continue
        results += 1
        numbers = [summary.objective_C_kg, summary.peak_q_C_kg, summary.peak_q_h_C_kg, summary.peak_q_g_C_kg,
                   *summary.orbit.values()]
        if not all(x is None or math.isfinite(x) for x in numbers):
            failures.append(f"{name}={value!r}: a non-finite number in {summary}")
    assert not failures, "\n".join(failures)
    assert results > 100
    assert refusals > 100


def test_the_seed_at_every_edge_is_taken_or_raises_naming_it():
    for value in [0, 1, 2**63 - 1, 2**63, -1, -(2**63), 1.0, *edge_values([])]:
        try:
            qbal.Problem(**dict(PROBLEM, seed=value))
        except qbal.InputError as error:
            assert error.field == "seed", (value, str(error))
