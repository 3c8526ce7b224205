"""rwiv: rain-wind induced vibration of bridge stay cables, from Python.

The physics and numerics are rwiv-core (Rust); this package converts, calls and
wraps. Units are SI throughout: m, s, N, kg, rad (angles in the tables are in
degrees, as in their files).

    >>> import rwiv
    >>> p = rwiv.Params()
    >>> p.cable.tension              # T [N], the paper's Table 1
    1147000.0
    >>> p.simulation.duration_s = 5.0
    >>> r = rwiv.simulate(p, 9.0, control="passive")
    >>> r.t.shape, r.displacement.shape
    ((251,), (251, 49))

Main entry points: :class:`Params`, :func:`simulate`, :func:`sweep`,
:func:`linearize`, :func:`modal`, :func:`design_modal_controller`, :class:`Model`
(the nonlinear right-hand side for any Python integrator) and
:func:`rwiv.distributed.sweep` (Dask).
"""

from __future__ import annotations

import copy
import json
import os
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from . import _rwiv

__all__ = [
    "Params",
    "Simulation",
    "Model",
    "simulate",
    "sweep",
    "linearize",
    "modal",
    "design_modal_controller",
    "CASES",
]

#: The control cases: bare cable, optimal viscous damper, active modal control.
CASES = ("none", "passive", "active")

_DEFAULTS: dict[str, dict[str, Any]] = json.loads(_rwiv.default_params_json())


class _Section:
    """One parameter section (``cable``, ``wind``, ...): attribute access to its
    fields; unknown names are refused so that a typo cannot pass silently."""

    __slots__ = ("_name", "_values")

    def __init__(self, name: str, values: Mapping[str, Any]):
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, key: str) -> Any:
        values = object.__getattribute__(self, "_values")
        if key in values:
            return values[key]
        raise AttributeError(f"{self._name} has no field {key!r}; fields: {', '.join(values)}")

    def __setattr__(self, key: str, value: Any) -> None:
        if key not in self._values:
            raise AttributeError(f"{self._name} has no field {key!r}; fields: {', '.join(self._values)}")
        if isinstance(value, np.generic):
            value = value.item()
        self._values[key] = value

    def __dir__(self) -> list[str]:
        return list(self._values)

    def __getstate__(self):
        return (self._name, self._values)

    def __setstate__(self, state):
        object.__setattr__(self, "_name", state[0])
        object.__setattr__(self, "_values", dict(state[1]))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Section) and self._values == other._values

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self._values.items())
        return f"{self._name}({inner})"


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if v != v:
            return "nan"
        if v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot pass {type(v).__name__} {v!r} as a parameter value")


def _to_toml(d: Mapping[str, Mapping[str, Any]]) -> str:
    """Parameters as TOML text, the transport to rwiv-core: unlike JSON it keeps
    NaN and infinities, so core's validation can name the field that has one."""
    lines = []
    for section, values in d.items():
        if not isinstance(values, Mapping):
            raise ValueError(f"parameters: `{section}` = {values!r} is not a section (expected [{section}] with fields)")
        lines.append(f"[{section}]")
        for key, value in values.items():
            if value is not None:
                lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


def _table_arg(table: Any) -> Any:
    """None, CSV text (a path is read here), or a 2-D float array."""
    if table is None:
        return None
    if isinstance(table, (str, os.PathLike)):
        with open(table, encoding="utf-8") as f:
            return f.read()
    return np.asarray(table, dtype=np.float64)


class Params:
    """Every parameter of a study, the paper's Table 1 by default.

    Sections and fields mirror the TOML config (``rwiv init``): ``cable``
    (length [m], diameter [m], tension [N], mass_per_length [kg/m],
    damping_ratio [-], elements), ``wind`` (inclination_deg, yaw_deg,
    influence_factor, air_density [kg/m^3]), ``rivulet`` (damping_ratio,
    damping_exponent, frequency_rad_s), ``damper`` (position_m, coefficient
    [N s/m] or ``"optimal"``, target_mode), ``control`` (rivulet_velocity_std
    [rad/s], modes, target_damping_ratio, target_poles, actuator_position_m,
    only_add_damping), ``initial``, ``solver`` (rtol, atol, max_steps,
    max_step_s) and ``simulation`` (duration_s, output_interval_s).

    Set fields as attributes (``p.cable.tension = 1.2e6``) or by keyword
    (``Params(cable={"tension": 1.2e6})``). The data tables default to the
    shipped calibrated surrogates; ``aero`` takes a path, CSV text or an array of
    columns ``phi_deg, cl, cd``, ``rivulet_equilibrium`` the same with
    ``u0_mps, theta0_deg``. Values are checked by rwiv-core when used (or by
    :meth:`validate`): a bad one raises ``ValueError`` naming the field.
    Instances pickle (they travel to Dask workers).
    """

    _SECTIONS = tuple(_DEFAULTS)

    def __init__(self, *, aero: Any = None, rivulet_equilibrium: Any = None, **sections: Mapping[str, Any]):
        for name in self._SECTIONS:
            object.__setattr__(self, name, _Section(name, _DEFAULTS[name]))
        self.aero = aero
        self.rivulet_equilibrium = rivulet_equilibrium
        for name, values in sections.items():
            if name not in self._SECTIONS:
                raise AttributeError(f"Params has no section {name!r}; sections: {', '.join(self._SECTIONS)}")
            section = getattr(self, name)
            for key, value in dict(values).items():
                setattr(section, key, value)

    def __setattr__(self, key: str, value: Any) -> None:
        if key in self._SECTIONS:
            raise AttributeError(f"set fields of {key!r} one by one, e.g. params.{key}.<field> = value")
        if key not in ("aero", "rivulet_equilibrium"):
            raise AttributeError(f"Params has no attribute {key!r}; sections: {', '.join(self._SECTIONS)}")
        object.__setattr__(self, key, value)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The parameters (not the tables) as nested dicts."""
        return {name: dict(getattr(self, name)._values) for name in self._SECTIONS}

    @classmethod
    def from_dict(cls, d: Mapping[str, Mapping[str, Any]], **tables: Any) -> "Params":
        return cls(**tables, **{k: v for k, v in d.items()})

    def to_toml(self) -> str:
        """The parameters as TOML, the format of ``rwiv --config``."""
        return _to_toml(self.to_dict())

    @classmethod
    def from_toml(cls, path: str | os.PathLike, **tables: Any) -> "Params":
        """Reads a TOML config (as written by ``rwiv init``); a ``[data]`` table
        with ``aero`` / ``rivulet_equilibrium`` paths (relative to the file) sets
        the tables."""
        import tomllib

        with open(path, "rb") as f:
            raw = tomllib.load(f)
        data = raw.pop("data", {}) or {}
        base = os.path.dirname(os.path.abspath(path))
        for key in ("aero", "rivulet_equilibrium"):
            if key in data and key not in tables:
                p = data[key]
                tables[key] = p if os.path.isabs(p) else os.path.join(base, p)
        unknown = set(data) - {"aero", "rivulet_equilibrium"}
        if unknown:
            raise ValueError(f"config {path}: unknown [data] keys {sorted(unknown)}")
        # Core reads the rest (unknown keys and bad types are refused there).
        d = json.loads(_rwiv.params_from_toml(_to_toml(raw)))
        return cls.from_dict(d, **tables)

    def validate(self) -> None:
        """Raises ``ValueError`` naming the first invalid field or table line."""
        _rwiv.validate(self.to_toml(), _table_arg(self.aero), _table_arg(self.rivulet_equilibrium))

    def copy(self) -> "Params":
        return copy.deepcopy(self)

    def _call_args(self) -> tuple[str, Any, Any]:
        return self.to_toml(), _table_arg(self.aero), _table_arg(self.rivulet_equilibrium)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Params):
            return NotImplemented

        def same(a: Any, b: Any) -> bool:
            if a is None or b is None:
                return a is b
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                return np.array_equal(np.asarray(a), np.asarray(b))
            return a == b

        return (
            self.to_dict() == other.to_dict()
            and same(self.aero, other.aero)
            and same(self.rivulet_equilibrium, other.rivulet_equilibrium)
        )

    def __repr__(self) -> str:
        changed = {
            name: {k: v for k, v in getattr(self, name)._values.items() if _DEFAULTS[name].get(k) != v}
            for name in self._SECTIONS
        }
        changed = {k: v for k, v in changed.items() if v}
        return f"Params({changed})" if changed else "Params(defaults)"


@dataclass
class Simulation:
    """One nonlinear simulation.

    Attributes: ``t`` [s]; ``midspan`` [m] (displacement minus static);
    ``force`` [N] (the damper's or actuator's force on the cable, 0 without one);
    ``displacement`` [m] (times x free nodes, minus static); ``rivulet_angle``
    [rad] (times x elements, relative to theta0); ``final_state``; the
    integrator's ``n_rhs``, ``n_accepted``, ``n_rejected``; ``controller``;
    ``response`` (the figures of :meth:`summary`).
    """

    t: np.ndarray
    midspan: np.ndarray
    force: np.ndarray
    displacement: np.ndarray | None
    rivulet_angle: np.ndarray | None
    final_state: np.ndarray
    n_rhs: int
    n_accepted: int
    n_rejected: int
    controller: str | None

    response: dict[str, float]

    def summary(self) -> dict[str, float]:
        """Peak, steady (last 25 %) and RMS (last 25 %) midspan response [m] and
        peak force [N], as rwiv-core computes them for ``rwiv sweep``."""
        return dict(self.response)


def simulate(params: Params, wind_speed: float, control: str = "none", full: bool = True) -> Simulation:
    """Integrates the nonlinear cable-rivulet system at mean wind speed
    ``wind_speed`` [m/s] for ``params.simulation.duration_s`` with control
    ``"none"``, ``"passive"`` (the damper of ``params.damper``) or ``"active"``
    (the modal controller of ``params.control``). ``full=False`` keeps only the
    midspan and the force."""
    js, aero, eq = params._call_args()
    d = _rwiv.simulate(js, float(wind_speed), control, full, aero, eq)
    return Simulation(
        t=d["t"],
        midspan=d["midspan"],
        force=d["force"],
        displacement=d.get("displacement"),
        rivulet_angle=d.get("rivulet_angle"),
        final_state=d["final_state"],
        n_rhs=d["n_rhs"],
        n_accepted=d["n_accepted"],
        n_rejected=d["n_rejected"],
        controller=d["controller"],
        response=d["summary"],
    )


def sweep(params: Params, wind_speeds: Iterable[float], cases: Sequence[str] = CASES) -> dict[str, np.ndarray]:
    """Runs every (wind speed [m/s], case) in parallel inside Rust. Returns the
    columns of ``rwiv sweep``'s CSV as numpy arrays: ``wind_speed_mps``,
    ``case``, ``peak_midspan_m``, ``steady_midspan_m``, ``rms_midspan_m`` [m],
    ``peak_force_n`` [N], ``n_rhs``, ``n_accepted``, ``n_rejected`` and
    ``status`` (``"ok"`` or the error; a failed point has NaN numbers)."""
    js, aero, eq = params._call_args()
    if not isinstance(wind_speeds, np.ndarray):
        wind_speeds = list(wind_speeds)
    speeds = np.ascontiguousarray(wind_speeds, dtype=np.float64).ravel()
    d = _rwiv.sweep(js, speeds, list(cases), aero, eq)
    d["case"] = np.asarray(d["case"])
    d["status"] = np.asarray(d["status"])
    return d


def linearize(params: Params, wind_speed: float, include_passive_damper: bool = False) -> dict[str, Any]:
    """The equivalent linear system (paper Eqs. 8-11) about the static state:
    ``A`` (4N-2 square), ``b`` (a unit force at the actuator node), ``f``, the
    blocks ``M``, ``C``, ``K`` (2N-1 square), ``aero_damping`` (C_a [N s/m]),
    ``aero_stiffness`` (K_a [N/rad]), ``rivulet_coupling`` (Mr_bar [1/m]),
    ``rivulet_damping`` (c_eq [1/s]), ``mean_load`` [N], ``static_state``,
    ``actuator_node`` (1-based) and ``actuator_distance_m``."""
    js, aero, eq = params._call_args()
    return _rwiv.linearize(js, float(wind_speed), include_passive_damper, aero, eq)


def modal(A: np.ndarray) -> dict[str, Any]:
    """Complex eigen-decomposition of ``A`` (any real square array, any memory
    layout): ``eigenvalues`` [1/s], ``right`` (columns Phi_j), ``left`` (columns
    Psi_j with ``left.T @ right = I``), and ``modes`` (conjugate pairs with
    frequency, damping ratio, cable/rivulet kind, cable mode number) when ``A``
    has the size of a cable-rivulet state (4N - 2), else None."""
    return _rwiv.modal(np.asarray(A, dtype=np.float64))


def design_modal_controller(params: Params, wind_speed: float) -> dict[str, Any]:
    """The active modal controller of ``params.control`` (paper Eq. 12) at one
    wind speed: ``gain`` (the row k, ``f_c = -k (z - z_s)`` [N]), ``targets``,
    ``open_loop`` and ``closed_loop`` eigenvalues (the latter recomputed from
    ``A - b k``), ``closed_loop_at_targets`` (the closed-loop eigenvalue nearest
    each target), ``max_relative_shift_of_uncontrolled``, ``modes``, ``controlled``, ``already_damped``, ``A``, ``b``."""
    js, aero, eq = params._call_args()
    return _rwiv.design_modal_controller(js, float(wind_speed), aero, eq)


class Model:
    """The assembled nonlinear model at one wind speed with its controller.

    ``model.rhs(t, z)`` is ``dz/dt`` for ``z = [u (N-1), theta (N), u', theta']``,
    so any Python integrator can integrate the same system, e.g.
    ``scipy.integrate.solve_ivp(model.rhs, (0, T), model.initial_state())``.
    """

    def __init__(self, params: Params, wind_speed: float, control: str = "none"):
        js, aero, eq = params._call_args()
        self._m = _rwiv.Model(js, float(wind_speed), control, aero, eq)

    def rhs(self, t: float, z: np.ndarray) -> np.ndarray:
        """dz/dt [SI] at time t [s]."""
        return self._m.rhs(float(t), np.asarray(z, dtype=np.float64))

    def force(self, t: float, z: np.ndarray) -> float:
        """The controller's force on the cable [N] (0 without one)."""
        return self._m.force(float(t), np.asarray(z, dtype=np.float64))

    def initial_state(self) -> np.ndarray:
        return self._m.initial_state()

    def static_state(self) -> np.ndarray:
        return self._m.static_state()

    def midspan(self, z: np.ndarray) -> float:
        """Midspan displacement minus static [m]."""
        return self._m.midspan(np.asarray(z, dtype=np.float64))

    @property
    def state_dim(self) -> int:
        return self._m.state_dim

    @property
    def cable_dofs(self) -> int:
        return self._m.cable_dofs

    @property
    def rivulet_dofs(self) -> int:
        return self._m.rivulet_dofs
