"""qbal: the charge a Lorentz-force spacecraft needs to hold its orbit against solar radiation pressure.

NumPy arrays in, dicts of arrays out, with the units in every name: km, deg and C/kg at this edge,
SI inside the C++ library. See docs/python.md.

- evaluate(a_km, e, i_deg, h_deg, g_deg, **settings): the peak balancing charges of many orbits.
- Problem(**fields), Problem.from_toml(path): an optimization problem (docs/problems.md).
- optimize(problem): the orbit of the box that needs the least peak charge, as a Summary.
- feasible_map(problem, x=..., y=...), feasible_region(problem, vary=...), limits(problem): maps,
  feasible intervals along one element, and the charge-limit study.

Bad input raises InputError (a ValueError with `field`, `value` and `allowed`); a solver that finds
no usable orbit raises SolverError.
"""
from __future__ import annotations

import enum
import os
import textwrap
from dataclasses import dataclass, field as _dataclass_field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core

InputError = _core.InputError
SolverError = _core.SolverError
Problem = _core.Problem
technology_limit_C_kg: float = _core.technology_limit_C_kg
pipeline_names: List[str] = list(_core.pipeline_names)

__all__ = [
    "ChargeStatus", "PointStatus", "InputError", "SolverError", "Problem", "Summary", "evaluate", "optimize",
    "feasible_map", "feasible_region", "limits", "technology_limit_C_kg", "pipeline_names",
]

ChargeStatus = enum.IntEnum("ChargeStatus", [(name, code) for code, name in enumerate(_core.charge_status_names)])
ChargeStatus.__doc__ = """Why a charge is undefined, as the status arrays of evaluate() hold it (uint8 codes).

ok: defined; circular_orbit: e = 0, q_g unbounded (~1/e); equatorial_orbit: i = 0 or 180 deg, the node
undefined; no_authority: the Lorentz rate per unit charge vanishes, no charge can balance the element;
dependent_rates, uncertified: a held set's charge profile cannot hold it here (the objective's statuses)."""
PointStatus = enum.IntEnum("PointStatus", [(name, code) for code, name in enumerate(_core.point_status_names)])
PointStatus.__doc__ = """Why a map cell is infeasible other than by its charge (feasible_map()'s `status`):
ok, circular_orbit, equatorial_orbit, no_authority, dependent_rates, uncertified, perigee_too_low."""


def _fields_doc(evaluate_only: bool) -> str:
    return "\n".join(textwrap.fill(f"{name}: {doc}", 100, initial_indent="    ", subsequent_indent="        ")
                     for name, doc, in_evaluate in _core.fields if in_evaluate or not evaluate_only)


def _from_toml(path: Union[str, os.PathLike]) -> Problem:
    """Reads and checks a problem file (km, deg; schema in docs/problems.md). Raises InputError with
    `field` (the dotted key, e.g. 'orbit.e'), `value`, `allowed`, `file` and `line`."""
    return _core.Problem.load(str(path))


def _from_toml_text(text: str, source: str = "<string>") -> Problem:
    """The same as from_toml, from the text of a problem file; `source` names it in messages."""
    return _core.Problem.parse(text, source)


def _problem_repr(problem: Problem) -> str:
    elements = ", ".join(f"{key}={_range_text(problem.range(key))}" for key in _ELEMENT_KEYS)
    return (f"Problem(name={problem.name!r}, model={problem.model!r}, dipole={problem.dipole!r}, "
            f"shadow={problem.shadow!r}, srp_accel_m_s2={problem.srp_accel_m_s2!r}, "
            f"sun_longitude_deg={problem.sun_longitude_deg!r}, {elements}, objective={problem.objective!r}, "
            f"q_max_C_kg={problem.q_max_C_kg!r}, "
            f"perigee_altitude_min_km={problem.perigee_altitude_min_km!r}, pipeline={problem.pipeline!r}, "
            f"seed={problem.seed!r})")


def _range_text(lo_hi: Tuple[float, float]) -> str:
    lo, hi = lo_hi
    return repr(lo) if lo == hi else repr((lo, hi))


_ELEMENT_KEYS = ("a_km", "e", "i_deg", "h_deg", "g_deg")
Problem.from_toml = staticmethod(_from_toml)
Problem.from_toml_text = staticmethod(_from_toml_text)
Problem.__repr__ = _problem_repr
Problem.__doc__ = f"""An optimization problem: law set, environment, the box of orbits, objective and limits.

Problem(**fields) takes these keywords (units in the names; an element is a number, fixed, or a
pair (lo, hi), free) and checks the whole problem with the library's one validation, as a problem
file is checked; InputError names the field:
{_fields_doc(False)}
Problem.from_toml(path) reads a problem file instead (docs/problems.md).
Read back: name, model, dipole, shadow, srp_accel_m_s2, sun_longitude_deg (lo, hi), range(key) -> (lo, hi),
objective (its key, as in every output), q_max_C_kg, perigee_altitude_min_km, pipeline, seed.
The keyword minimize of earlier releases is refused: its InputError (field minimize) says to write objective= instead."""


def _as_float64(name: str, value: Any) -> np.ndarray:
    """A float64 view of `value` (no copy when it already is float64), or InputError."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        _core.raise_input_error(name, repr(value), "a number or an array of numbers")
        raise  # unreachable: raise_input_error raises


def evaluate(a_km: Any, e: Any, i_deg: Any, h_deg: Any, g_deg: Any, *, out: Optional[Dict[str, np.ndarray]] = None,
             **settings: Any) -> Dict[str, np.ndarray]:
    arrays = [_as_float64(name, value) for name, value in zip(_ELEMENT_KEYS, (a_km, e, i_deg, h_deg, g_deg))]
    try:
        views = np.broadcast_arrays(*arrays)
    except ValueError:
        shapes = ", ".join(f"{name} {a.shape}" for name, a in zip(_ELEMENT_KEYS, arrays))
        _core.raise_input_error("a_km, e, i_deg, h_deg, g_deg", shapes, "shapes that broadcast together")
    return _core.evaluate(views, settings, out)


evaluate.__doc__ = f"""The peak balancing charges of orbits over a window of the sun's longitude.

Arguments (arrays of any shape, or numbers; they broadcast as NumPy arithmetic does; integers are
converted, float64 arrays are read in place, whatever their strides):
    a_km: semi-major axis (km); e: eccentricity in [0, 1); i_deg: inclination (deg, 0..180);
    h_deg: longitude of the ascending node (deg); g_deg: argument of perigee (deg).
Keyword settings (units in the names):
{_fields_doc(True)}

Returns a dict of arrays of the broadcast shape:
    peak_q_h_C_kg, peak_q_g_C_kg: max over the window of |q_h| and |q_g| (C/kg), the charge per unit
        mass that cancels SRP's drift of the node h and of the perigee g;
    peak_q_C_kg: the larger of the two;
    q_h_status, q_g_status, q_status: ChargeStatus codes (uint8); where one is not ok the charge is
        NaN and the status says why (e = 0, i = 0 or 180 deg, no Lorentz authority);
    feasible: peak_q_C_kg <= q_max_C_kg;
    shadow_fraction (only with shadow='cylindrical' or 'conical'): the fraction of the period with
        SRP off at the window's first date (time-weighted, 0..1).
With a shadow the peaks are those of `qbal eval --shadow`: the constant charges balancing the secular
SRP drift over the lit arcs (secular Lorentz law), maximized over the window numerically
(shadow_peak.hpp); model must then be 'secular'.
out: a dict returned by an earlier call of the same shape; its arrays are written in place and
    returned, as NumPy's out= does (in a loop this spares the first touch of fresh pages).
The secular law set runs on the vectorized batch path on all cores with the GIL released; the other
law sets and a shadow run orbit by orbit, on all cores too. Raises InputError naming the element, e.g. field 'e[2, 3]' for a
NaN or an e >= 1 at index (2, 3), or the setting.

Example (the paper's LEO case over a whole year):
    >>> r = qbal.evaluate(7100, 0.05, 45, 40, 63, sun_longitude_deg=(0, 360))
    >>> float(r["peak_q_C_kg"])   # C/kg
    0.00755143826172...
"""


@dataclass(frozen=True)
class Summary:
    """The result of optimize(): the orbit of the box that needs the least peak charge.

    status: how the run that gave the orbit ended ('converged', 'roundoff_limited', ...);
    usable: the orbit meets the perigee limit and its objective is defined; feasible: usable and the
    objective's peak <= q_max; orbit: {a_km, e, i_deg, h_deg, g_deg}; objective ('switched:h+g', ...) and
    objective_C_kg (C/kg, None where undefined, objective_status says why); peak_q_C_kg,
    peak_q_h_C_kg, peak_q_g_C_kg: the exact peaks over the sun window (C/kg); srp_drift_vanishes:
    the least charge is a zero of the SRP drift at a single date (at most 1e-6 of srp_scale_C_kg, the
    objective's own peak over a full year at that orbit), so it is zero and the value noise;
    runs_agreeing: the polish runs that reached the least peak (within 1e-6, or the noise floor); constraints: one dict
    per constraint (name, units, value, limit, active, satisfied); pipeline, seed, evaluations,
    gradients, wall_time_s (s); runs: one dict per solver run; verification: the objective
    re-evaluated with the quadrature law set (objective_C_kg, difference_C_kg, relative_difference).
    """

    status: str
    usable: bool
    feasible: bool
    message: str
    orbit: Dict[str, float]
    objective: str
    objective_C_kg: Optional[float]
    objective_status: str
    peak_q_C_kg: Optional[float]
    peak_q_h_C_kg: Optional[float]
    peak_q_g_C_kg: Optional[float]
    peak_q_status: str
    peak_q_h_status: str
    peak_q_g_status: str
    srp_scale_C_kg: Optional[float]
    srp_drift_vanishes: bool
    runs_agreeing: int
    constraints: List[Dict[str, Any]]
    pipeline: str
    seed: int
    evaluations: int
    gradients: str
    wall_time_s: float
    runs: List[Dict[str, Any]] = _dataclass_field(repr=False)
    verification: Dict[str, Any] = _dataclass_field(repr=False)

    def to_dict(self) -> Dict[str, Any]:
        """Every field, as plain Python values (JSON-ready)."""
        return {name: getattr(self, name) for name in self.__dataclass_fields__}

    def __repr__(self) -> str:
        orbit = ", ".join(f"{key} = {value:.10g}" for key, value in self.orbit.items())
        charge = "undefined" if self.objective_C_kg is None else f"{self.objective_C_kg:.6e} C/kg"
        verdict = "FEASIBLE" if self.feasible else "usable, above q_max" if self.usable else "NOT USABLE"
        if self.srp_drift_vanishes:
            verdict += " (SRP drift vanishes here: the least charge is zero at this date)"
        return (f"<qbal.Summary {verdict}: least {self.objective} = {charge} at {orbit}; "
                f"status {self.status}, pipeline {self.pipeline}, seed {self.seed}, "
                f"{self.evaluations} evaluations in {self.wall_time_s:.3g} s>")


def _summary(values: Dict[str, Any]) -> Summary:
    return Summary(**values)


def optimize(problem: Problem, pipeline: Optional[str] = None, seed: Optional[int] = None) -> Summary:
    """The orbit of the problem's box that needs the least peak charge (C/kg).

    pipeline and seed override the problem's ('auto', 'ipopt', an NLopt algorithm such as
    'LD_SLSQP', or 'GLOBAL+LOCAL'; see pipeline_names). Returns a Summary; a result above q_max is
    a Summary with feasible False, not an error. Raises InputError for a problem or pipeline the
    library refuses, and SolverError (with the Summary as its `summary`) when no run found a usable
    orbit (the perigee limit unmet, or the objective undefined).
    """
    summary = _summary(_core.optimize(problem, pipeline, seed))
    if not summary.usable:
        error = SolverError(f"no usable orbit: {summary.message} (status {summary.status})")
        error.summary = summary
        raise error
    return summary


def _axis_range(problem: Problem, key: str, given: Optional[Tuple[float, float]], field: str) -> Tuple[float, float]:
    if given is not None:
        lo, hi = given
        return float(lo), float(hi)
    lo, hi = problem.range(key)
    if lo == hi:
        _core.raise_input_error(field, "None", f"a range (lo, hi): {key} is fixed at {lo!r} in the problem")
    return lo, hi


def feasible_map(problem: Problem, x: str = "e", y: str = "g_deg", nx: int = 101, ny: int = 91,
                 x_range: Optional[Tuple[float, float]] = None,
                 y_range: Optional[Tuple[float, float]] = None) -> Dict[str, Any]:
    """The exact peak charges over a grid of two orbit elements, the other three at the reference
    point (fixed elements at their value, free ones at the middle of their range).

    x, y: element keys ('a_km', 'e', 'i_deg', 'h_deg', 'g_deg'); nx, ny: grid points (>= 2), ends
    included; x_range, y_range: (lo, hi) in the element's unit (default: its range in the problem,
    which must then be free). Returns a dict: 'x', 'y' (the keys), the axis values under their keys
    (e.g. 'e', 'g_deg'), and arrays of shape (ny, nx): objective_peak_C_kg, the peak of the problem's
    objective with its shadow (C/kg), by which feasible (bool) and margin (<= 0 exactly where feasible)
    judge the cell; peak_q_h_C_kg, peak_q_g_C_kg, peak_q_C_kg, the constant charges' peaks, always lit
    (C/kg; every charge NaN where undefined, `status` says why: PointStatus codes); 'reference' the
    non-axis elements.
    """
    x_lo, x_hi = _axis_range(problem, x, x_range, "x_range")
    y_lo, y_hi = _axis_range(problem, y, y_range, "y_range")
    return _core.feasible_map(problem, x, x_lo, x_hi, int(nx), y, y_lo, y_hi, int(ny))


def feasible_region(problem: Problem, vary: str = "e", range: Optional[Tuple[float, float]] = None,  # noqa: A002
                    scan_points: int = 2001, relative_tolerance: float = 1e-12) -> Dict[str, Any]:
    """The intervals of one element in which the problem is feasible (the objective's peak charge
    within q_max and the perigee above its limit), the other elements at the reference point.

    vary: the element key; range: (lo, hi) in its unit (default: its range in the problem).
    Boundaries are root-found to relative_tolerance after a scan of scan_points. Returns a dict:
    'vary', 'range', 'reference' and 'intervals', a list of {lo_<key>, lo_kind, hi_<key>, hi_kind}
    with kinds 'range_end', 'charge_limit', 'perigee_limit' or 'undefined'.
    """
    lo_hi = None if range is None else (float(range[0]), float(range[1]))
    return _core.feasible_region(problem, vary, lo_hi, int(scan_points), float(relative_tolerance))


def limits(problem: Problem, q_max_C_kg: Tuple[float, float] = (1e-5, 0.1), steps: int = 40,
           log_spacing: bool = True, samples: int = 20000, pipeline: Optional[str] = None,
           seed: Optional[int] = None) -> Dict[str, Any]:
    """How the technology limit q_max shapes the problem (docs/limits.md): one optimization, and
    the feasible fraction of the box from `samples` seeded uniform draws, for each of `steps`
    values of q_max from q_max_C_kg[0] to [1] (C/kg, geometric when log_spacing).

    Returns a dict: arrays q_max_C_kg, feasible, fraction, fraction_standard_error,
    fraction_lower, fraction_upper (95% Clopper-Pearson), the list role ('slack', 'binding',
    'blocks', 'no_usable_optimum'), optimum (a Summary), least_sampled_peak_C_kg,
    sample_beats_optimum, samples, seed.
    """
    lo, hi = q_max_C_kg
    out = _core.limits(problem, float(lo), float(hi), int(steps), bool(log_spacing), int(samples), pipeline, seed)
    out["optimum"] = _summary(out["optimum"])
    return out
