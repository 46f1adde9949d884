# Types of the package qbal (python/qbal/__init__.py and the extension qbal._core).
import enum
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Number = Union[float, int]
_Element = Union[_Number, Tuple[_Number, _Number]]
_ArrayLike = npt.ArrayLike

technology_limit_C_kg: float
pipeline_names: List[str]

class InputError(ValueError):
    field: str
    value: str
    allowed: str
    file: str  # only for problem files
    line: int  # only for problem files

class SolverError(RuntimeError):
    summary: "Summary"  # when optimize() found no usable orbit

class ChargeStatus(enum.IntEnum):
    ok = 0
    circular_orbit = 1
    equatorial_orbit = 2
    no_authority = 3
    dependent_rates = 4
    uncertified = 5

class PointStatus(enum.IntEnum):
    ok = 0
    circular_orbit = 1
    equatorial_orbit = 2
    no_authority = 3
    dependent_rates = 4
    uncertified = 5
    perigee_too_low = 6

class Problem:
    def __init__(
        self,
        *,
        a_km: _Element,
        e: _Element,
        i_deg: _Element,
        h_deg: _Element,
        g_deg: _Element,
        name: str = ...,
        model: str = ...,
        dipole: str = ...,
        shadow: str = ...,
        srp_accel_m_s2: _Number = ...,
        sun_longitude_deg: _Element = ...,
        mu_km3_s2: _Number = ...,
        dipole_T_km3: _Number = ...,
        earth_rotation_rad_s: _Number = ...,
        obliquity_deg: _Number = ...,
        earth_radius_km: _Number = ...,
        q_max_C_kg: _Number = ...,
        objective: str = ...,
        perigee_altitude_min_km: _Number = ...,
        pipeline: str = ...,
        seed: int = ...,
    ) -> None: ...
    @staticmethod
    def from_toml(path: Union[str, os.PathLike]) -> "Problem": ...
    @staticmethod
    def from_toml_text(text: str, source: str = ...) -> "Problem": ...
    name: str
    source: str
    model: str
    dipole: str
    shadow: str
    srp_accel_m_s2: float
    sun_longitude_deg: Tuple[float, float]
    objective: str
    q_max_C_kg: float
    perigee_altitude_min_km: float
    pipeline: str
    seed: int
    def range(self, key: str) -> Tuple[float, float]: ...

class Summary:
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
    runs: List[Dict[str, Any]]
    verification: Dict[str, Any]
    def to_dict(self) -> Dict[str, Any]: ...

def evaluate(
    a_km: _ArrayLike,
    e: _ArrayLike,
    i_deg: _ArrayLike,
    h_deg: _ArrayLike,
    g_deg: _ArrayLike,
    *,
    out: Optional[Dict[str, np.ndarray]] = ...,
    sun_longitude_deg: _Element = ...,
    srp_accel_m_s2: _Number = ...,
    model: str = ...,
    dipole: str = ...,
    shadow: str = ...,
    q_max_C_kg: _Number = ...,
    mu_km3_s2: _Number = ...,
    dipole_T_km3: _Number = ...,
    earth_rotation_rad_s: _Number = ...,
    obliquity_deg: _Number = ...,
    earth_radius_km: _Number = ...,
) -> Dict[str, np.ndarray]: ...
def optimize(problem: Problem, pipeline: Optional[str] = ..., seed: Optional[int] = ...) -> Summary: ...
def feasible_map(
    problem: Problem,
    x: str = ...,
    y: str = ...,
    nx: int = ...,
    ny: int = ...,
    x_range: Optional[Tuple[_Number, _Number]] = ...,
    y_range: Optional[Tuple[_Number, _Number]] = ...,
) -> Dict[str, Any]: ...
def feasible_region(
    problem: Problem,
    vary: str = ...,
    range: Optional[Tuple[_Number, _Number]] = ...,
    scan_points: int = ...,
    relative_tolerance: float = ...,
) -> Dict[str, Any]: ...
def limits(
    problem: Problem,
    q_max_C_kg: Tuple[_Number, _Number] = ...,
    steps: int = ...,
    log_spacing: bool = ...,
    samples: int = ...,
    pipeline: Optional[str] = ...,
    seed: Optional[int] = ...,
) -> Dict[str, Any]: ...
