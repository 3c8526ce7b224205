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

Parameters are typed: ``p.cable.tension = "big"`` raises ``TypeError`` naming
``cable.tension``; out-of-range values (NaN included) raise ``ValueError``
naming the field when used or on :meth:`Params.validate`.

Main entry points: :class:`Params`, :class:`Model` (assembled once at one wind
speed: ``simulate``, ``linearize``, ``design_modal_controller``, ``rhs``),
:func:`simulate`, :func:`sweep`, :func:`linearize`, :func:`modal`,
:func:`design_modal_controller`, :func:`design_controller` (modal, LQR or a
given gain; full state or a Kalman observer) and :func:`rwiv.distributed.sweep`
(Dask).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from typing import Any, Iterable, Iterator, NamedTuple, Sequence

import numpy as np

from . import _rwiv
from ._rwiv import (
    CableParams,
    ControlParams,
    DamperParams,
    InitialParams,
    LinearSystem,
    Params,
    RivuletParams,
    SemiactiveParams,
    SimulationParams,
    SolverParams,
    TurbulenceParams,
    WindParams,
)

__version__: str = _rwiv.__version__

__all__ = [
    "__version__",
    "Params",
    "CableParams",
    "WindParams",
    "RivuletParams",
    "DamperParams",
    "ControlParams",
    "InitialParams",
    "SolverParams",
    "SimulationParams",
    "SemiactiveParams",
    "TurbulenceParams",
    "Model",
    "LinearSystem",
    "Simulation",
    "SweepResult",
    "Mode",
    "ModalDecomposition",
    "ModalDesign",
    "ControllerDesign",
    "simulate",
    "sweep",
    "wind_field",
    "linearize",
    "modal",
    "design_modal_controller",
    "design_controller",
    "damper_curve",
    "device_test",
    "stability",
    "tune",
    "TunedController",
    "bridge",
    "BridgeResult",
    "CASES",
    "CONTROL_CASES",
    "SWEEP_SCHEMA",
    "DamperCurve",
    "EquivalentPoint",
    "CurvePoint",
    "Optimum",
    "StabilityDiagram",
    "TrackedMode",
    "Band",
]

#: The default control cases: bare cable, optimal viscous damper, active
#: modal control.
CASES = ("none", "passive", "active")

#: Every case a point can run, in report order: also ``"semiactive"`` (the MR
#: damper of ``params.semiactive``), ``"tuned"`` (the fixed-order controller of
#: ``params.tuned``) and ``"devices"`` (the devices of ``params.devices``,
#: ``[[device]]``).
CONTROL_CASES: tuple[str, ...] = tuple(_rwiv.CONTROL_CASES)


def _summary_repr(name: str, items: list[tuple[str, Any]]) -> str:
    """``Name(key=value, ...)`` of scalar summaries (arrays as their shape)."""
    def show(v: Any) -> str:
        if isinstance(v, np.ndarray):
            return f"<{v.dtype} array {'x'.join(map(str, v.shape))}>"
        if isinstance(v, float):
            return f"{v:.6g}"
        return repr(v)

    return f"{name}(" + ", ".join(f"{k}={show(v)}" for k, v in items) + ")"


def _summary_html(name: str, items: list[tuple[str, Any]]) -> str:
    """The same summary as a small HTML table, for notebooks."""
    import html

    rows = "".join(
        f"<tr><th style='text-align:left'>{html.escape(k)}</th><td style='text-align:left'>{html.escape(_summary_repr('', [(k, v)])[len(k) + 2:-1])}</td></tr>"
        for k, v in items
    )
    return f"<div><strong>{html.escape(name)}</strong><table>{rows}</table></div>"


@dataclass(frozen=True)
class Simulation:
    """One nonlinear simulation.

    ``t`` [s]; ``midspan`` [m] (displacement minus static); ``force`` [N] (the
    damper's or actuator's force on the cable, 0 without one); ``demand`` [N]
    (the control law's force before the actuator's limit and lag);
    ``displacement`` [m] (times x free nodes, minus static), ``velocity``
    [m/s] (times x free nodes), ``rivulet_angle`` [rad] (times x elements,
    relative to theta0) and ``rivulet_rate`` [rad/s], None with
    ``full=False``; ``final_state``; the integrator's ``n_rhs``,
    ``n_accepted``, ``n_rejected``, ``n_solves`` (linear solves of ROS34PW2, 0
    for DOPRI5) and ``method`` (the one used, ``"dopri5"`` or ``"ros34pw2"``;
    ``params.solver.method`` chooses); ``controller`` (its description, None
    for the bare cable); ``warnings`` (the controller's, e.g. a stiff
    observer; each was also a ``UserWarning`` before the run); ``response`` (the figures of :meth:`summary`).

    Like scipy's ``OdeResult``: ``status`` (0: reached the end time; a run
    that fails raises instead), ``success`` and ``message`` (which also says
    when the response has not settled). ``wind_speed`` [m/s], ``case``,
    ``params``, ``node_x`` and ``element_x`` [m] (positions from the lower
    support) label the record; :meth:`to_xarray` makes a Dataset of it. With
    several force ports (the ``devices`` case, e.g. a damper near each
    support), ``force`` and ``demand`` are the first port's and
    ``more_forces`` [N] (times x further ports) holds the others.
    ``channels`` holds a device's own records by name (the semi-active MR
    damper's ``command_v`` [V], ``dissipated_energy_j`` [J], the energy it has
    taken out of the cable, ``electrical_power_w`` [W] and ``capacity_n`` [N],
    the largest force it could give at that instant); empty otherwise.
    """

    t: np.ndarray
    midspan: np.ndarray
    force: np.ndarray
    demand: np.ndarray
    displacement: np.ndarray | None
    rivulet_angle: np.ndarray | None
    velocity: np.ndarray | None
    rivulet_rate: np.ndarray | None
    final_state: np.ndarray
    n_rhs: int
    n_accepted: int
    n_rejected: int
    n_solves: int
    method: str
    controller: str | None
    response: dict[str, float] = field(repr=False)
    wind_speed: float | None = None
    case: str | None = None
    params: "Params | None" = field(default=None, repr=False)
    node_x: np.ndarray | None = field(default=None, repr=False)
    element_x: np.ndarray | None = field(default=None, repr=False)
    warnings: list[str] = field(default_factory=list, repr=False)
    status: int = 0
    message: str = ""
    more_forces: np.ndarray | None = field(default=None, repr=False)
    channels: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    @property
    def success(self) -> bool:
        return self.status >= 0

    def _summary_items(self) -> list[tuple[str, Any]]:
        r = self.response
        return [
            ("case", self.case),
            ("wind_speed", self.wind_speed),
            ("duration_s", float(self.t[-1] - self.t[0]) if len(self.t) else 0.0),
            ("samples", len(self.t)),
            ("peak_midspan_m", r.get("peak_midspan_m")),
            ("steady_midspan_m", r.get("steady_midspan_m")),
            ("peak_force_n", r.get("peak_force_n")),
            ("settled", r.get("settled")),
            ("method", self.method),
            ("full", self.displacement is not None),
            ("controller", self.controller),
        ]

    def __repr__(self) -> str:
        return _summary_repr("Simulation", self._summary_items())

    def _repr_html_(self) -> str:
        return _summary_html("rwiv Simulation", self._summary_items() + [("message", self.message)])

    @classmethod
    def _from(
        cls,
        d: dict[str, Any],
        params: "Params | None" = None,
        wind_speed: float | None = None,
        case: str | None = None,
        node_x: np.ndarray | None = None,
        element_x: np.ndarray | None = None,
    ) -> "Simulation":
        summary = d["summary"]
        message = f"The simulation reached its end time, t = {d['t'][-1]:g} s ({d['method']})."
        note = summary.pop("unsettled_note", None)
        if note:
            message += f" {note[0].upper()}{note[1:]}; simulate longer."
        return cls(
            t=d["t"],
            midspan=d["midspan"],
            force=d["force"],
            demand=d["demand"],
            displacement=d.get("displacement"),
            rivulet_angle=d.get("rivulet_angle"),
            velocity=d.get("velocity"),
            rivulet_rate=d.get("rivulet_rate"),
            final_state=d["final_state"],
            n_rhs=d["n_rhs"],
            n_accepted=d["n_accepted"],
            n_rejected=d["n_rejected"],
            n_solves=d["n_solves"],
            method=d["method"],
            controller=d["controller"],
            warnings=list(d.get("warnings", [])),
            more_forces=d.get("more_forces"),
            channels=dict(d.get("channels", {})),
            response=summary,
            wind_speed=wind_speed,
            case=case,
            params=params,
            node_x=node_x,
            element_x=element_x,
            status=0,
            message=message,
        )

    def to_xarray(self) -> Any:
        """The record as an ``xarray.Dataset``: coordinates ``time`` [s],
        ``node_x`` and ``element_x`` [m]; variables ``midspan``, ``force``,
        ``demand`` and (with a full record) ``displacement``, ``velocity``,
        ``rivulet_angle``, ``rivulet_rate``, each with its unit; attributes:
        every parameter (``cable.tension``, ...), the wind speed, the case,
        the integrator and its statistics, the settling verdict and the rwiv
        version. Save it with ``ds.to_netcdf(path)``."""
        try:
            import xarray as xr
        except ImportError as e:
            raise ImportError(
                "Simulation.to_xarray needs xarray: pip install rwiv[xarray] (or pip install xarray)"
            ) from e
        data = {
            "midspan": (("time",), self.midspan, {"units": "m", "long_name": "midspan displacement minus static"}),
            "force": (("time",), self.force, {"units": "N", "long_name": "force of the damper or actuator on the cable"}),
            "demand": (("time",), self.demand, {"units": "N", "long_name": "control law's force before the actuator's limit and lag"}),
        }
        full = {
            "displacement": ("node_x", "m", "nodal displacement minus static"),
            "velocity": ("node_x", "m/s", "nodal velocity"),
            "rivulet_angle": ("element_x", "rad", "rivulet angle relative to theta0"),
            "rivulet_rate": ("element_x", "rad/s", "rivulet angular velocity"),
        }
        for name, (dim, unit, long_name) in full.items():
            v = getattr(self, name)
            if v is not None:
                data[name] = (("time", dim), v, {"units": unit, "long_name": long_name})
        coords: dict[str, Any] = {"time": ("time", self.t, {"units": "s"})}
        # Scalar coordinates: runs at several speeds or cases xr.concat along
        # a new dimension ("wind_speed" or "case") without extra work.
        coords["wind_speed"] = ((), float("nan") if self.wind_speed is None else float(self.wind_speed), {"units": "m/s", "long_name": "mean wind speed U0"})
        coords["case"] = ((), self.case or "")
        if self.node_x is not None:
            coords["node_x"] = ("node_x", self.node_x, {"units": "m", "long_name": "free node from the lower support"})
        if self.element_x is not None:
            coords["element_x"] = ("element_x", self.element_x, {"units": "m", "long_name": "element midpoint from the lower support"})
        import datetime

        attrs: dict[str, Any] = {
            # CF global attributes.
            "Conventions": "CF-1.10",
            "title": f"rwiv simulation: case {self.case or '?'} at U0 = {self.wind_speed} m/s",
            "source": f"rwiv {__version__} (rain-wind induced vibration of a stay cable, nonlinear FE cable-rivulet model)",
            "history": f"{datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}: rwiv.simulate",
            "rwiv_version": __version__,
            "wind_speed_mps": float("nan") if self.wind_speed is None else float(self.wind_speed),
            "case": self.case or "",
            "controller": self.controller or "",
            "method": self.method,
            "n_rhs": int(self.n_rhs),
            "n_accepted": int(self.n_accepted),
            "n_rejected": int(self.n_rejected),
            "n_solves": int(self.n_solves),
            "status": int(self.status),
            "message": self.message,
        }
        for k, v in self.response.items():
            attrs[f"summary.{k}"] = int(v) if isinstance(v, bool) else v
        if self.params is not None:
            # The whole config, so that Params.from_dataset(ds) gives it back.
            attrs["rwiv_config"] = self.params.to_toml()
            for name in ("aero", "rivulet_equilibrium"):
                text = _table_text(getattr(self.params, name), name)
                if text is not None:
                    attrs[f"rwiv_{name}_csv"] = text
            for section, fields in self.params.to_dict().items():
                for k, v in fields.items():
                    # netCDF attributes are numbers or strings.
                    if v is None:
                        v = "none"
                    elif isinstance(v, bool):
                        v = int(v)
                    elif not isinstance(v, (int, float, str)):
                        v = repr(v)
                    attrs[f"{section}.{k}"] = v
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def summary(self) -> dict[str, float]:
        """Peak, steady (last 25 %) and RMS (last 25 %) midspan response [m],
        peak force [N], ``envelope_ratio`` (last quarter's envelope over the
        quarter before) and ``settled``, as rwiv-core computes them for
        ``rwiv sweep``."""
        return dict(self.response)


#: The columns of a sweep, in the order of ``rwiv sweep``'s CSV (rwiv-core's list).
SWEEP_COLUMNS: tuple[str, ...] = tuple(_rwiv.SWEEP_COLUMNS)
#: ``(name, kind, unit)`` of each sweep column, core's one schema: kind
#: ``float`` (NaN where a point did not run), ``count`` (-1), ``flag``
#: (False; its ``status`` says why) or ``text`` ("").
SWEEP_SCHEMA: tuple[tuple[str, str, str], ...] = tuple(tuple(c) for c in _rwiv.SWEEP_SCHEMA)


@dataclass(frozen=True)
class SweepResult:
    """The rows of a sweep as columns (numpy arrays), as in ``rwiv sweep``'s
    CSV: ``wind_speed_mps``, ``case``, ``peak_midspan_m``,
    ``steady_midspan_m``, ``rms_midspan_m`` [m], ``peak_force_n`` [N],
    ``n_rhs``, ``n_accepted``, ``n_rejected`` (int64; -1 for a failed point),
    ``linear_max_real_part_per_s`` (the largest real part of the eigenvalues
    of the linear system the point ran: positive where linear theory expects
    growth), ``settled`` (bool: the envelope of the last 25 % of the record is
    within 5 % of that of the 25 % before, or the response died out; False
    for a transient or a failed point), ``rms_force_n`` (applied force over
    the last 25 %) and ``peak_demand_n`` [N] (the control law's demand before
    the actuator's limit and lag), ``saturated_fraction`` (of the output
    samples at which the demand exceeded ``control.force_limit_n``),
    ``method`` (the integrator of the point) and ``n_solves`` (its linear
    solves), and ``status`` (``"ok"`` or the error;
    a failed point has NaN figures).
    ``result["case"]`` reads a column by name."""

    wind_speed_mps: np.ndarray
    case: np.ndarray
    peak_midspan_m: np.ndarray
    steady_midspan_m: np.ndarray
    rms_midspan_m: np.ndarray
    peak_force_n: np.ndarray
    n_rhs: np.ndarray
    n_accepted: np.ndarray
    n_rejected: np.ndarray
    linear_max_real_part_per_s: np.ndarray
    settled: np.ndarray
    rms_force_n: np.ndarray
    peak_demand_n: np.ndarray
    saturated_fraction: np.ndarray
    method: np.ndarray
    n_solves: np.ndarray
    status: np.ndarray
    #: In a turbulent wind: each row's realisation (int64) and the fraction
    #: of its last quarter above ``turbulence.exceedance_m``; None otherwise.
    seed: np.ndarray | None = None
    above_fraction: np.ndarray | None = None
    #: With ``seeds``: the statistics over the seeds per (wind speed, case),
    #: as columns (see :meth:`statistics_frame`).
    statistics: dict[str, Any] | None = field(default=None, repr=False)

    def statistics_frame(self) -> Any:
        """The statistics over the realisations as a ``pandas.DataFrame``,
        one row per (wind speed, case): the mean and the spread (the sample
        standard deviation over the seeds) of the RMS, the peak, the steady
        amplitude, the peak factor and the fraction of time above
        ``turbulence.exceedance_m``, with ``seeds``, ``ok``, ``unsettled`` and
        ``status`` (the columns of ``rwiv sweep --seeds``' CSV)."""
        if self.statistics is None:
            raise ValueError("no statistics: run rwiv.sweep with seeds= in a turbulent wind")
        import pandas as pd

        return pd.DataFrame(self.statistics)

    def to_xarray(self) -> Any:
        """The figures as an ``xarray.Dataset`` over ``wind_speed`` and
        ``case``, and ``seed`` for a sweep over realisations (NaN where a
        point did not run); ``status`` as a text variable."""
        import xarray as xr

        speeds = np.unique(self.wind_speed_mps)
        cases = list(dict.fromkeys(self.case.tolist()))
        dims: list[str] = ["wind_speed", "case"]
        coords: dict[str, Any] = {"wind_speed": ("wind_speed", speeds, {"units": "m/s"}), "case": cases}
        seeds: list[int] = []
        if self.seed is not None:
            seeds = sorted(set(int(v) for v in self.seed))
            dims.append("seed")
            coords["seed"] = seeds
        shape = tuple(len(coords[d][1]) if d == "wind_speed" else len(coords[d]) for d in dims)
        iu = np.searchsorted(speeds, self.wind_speed_mps)
        ic = np.array([cases.index(c) for c in self.case], dtype=np.int64)
        index: tuple[np.ndarray, ...] = (iu, ic)
        if self.seed is not None:
            index = index + (np.array([seeds.index(int(v)) for v in self.seed], dtype=np.int64),)
        data: dict[str, Any] = {}
        names = [(n, u) for n, kind, u in SWEEP_SCHEMA if kind == "float" and n != "wind_speed_mps"]
        if self.above_fraction is not None:
            names.append(("above_fraction", ""))
        for name, unit in names:
            v = np.full(shape, np.nan)
            v[index] = np.where(self.status == "ok", getattr(self, name), np.nan)
            data[name] = (dims, v, {"units": unit} if unit else {})
        st = np.full(shape, "not run", dtype=object)
        st[index] = self.status
        data["status"] = (dims, st)
        return xr.Dataset(data, coords=coords)

    def __getitem__(self, column: str) -> np.ndarray:
        if column in ("seed", "above_fraction") and getattr(self, column) is not None:
            return getattr(self, column)
        if column not in SWEEP_COLUMNS:
            raise KeyError(f"no column {column!r}; columns: {', '.join(SWEEP_COLUMNS)}")
        return getattr(self, column)

    def keys(self) -> tuple[str, ...]:
        return SWEEP_COLUMNS

    @property
    def success(self) -> np.ndarray:
        """Per row: True where ``status`` is ``"ok"``."""
        return self.status == "ok"

    def to_pandas(self) -> Any:
        """The table as a ``pandas.DataFrame`` (columns as in ``rwiv sweep``'s
        CSV) with proper dtypes: ``case`` and ``method`` categorical, the
        counters as nullable ``Int64`` (``<NA>`` for a failed point, not -1),
        ``settled`` as nullable ``boolean``, the figures as float64 (NaN for a
        failed point) and ``status`` as string."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError(
                "SweepResult.to_pandas needs pandas: pip install rwiv[pandas] (or pip install pandas)"
            ) from e
        ok = self.status == "ok"
        cols: dict[str, Any] = {}
        for name, kind, _unit in SWEEP_SCHEMA:
            v = getattr(self, name)
            if name in ("case", "method"):
                cols[name] = pd.Categorical(np.where(ok, v, None) if name == "method" else v)
            elif kind == "count":
                cols[name] = pd.array(np.where(ok, v, 0), dtype="Int64")
                cols[name][~ok] = pd.NA
            elif kind == "flag":
                s = pd.array(v.astype(bool), dtype="boolean")
                s[~ok] = pd.NA
                cols[name] = s
            elif kind == "text":
                cols[name] = pd.array(v, dtype="string")
            else:
                cols[name] = np.asarray(v, dtype=np.float64)
        if self.seed is not None:
            cols["seed"] = pd.array(self.seed, dtype="Int64")
            cols["above_fraction"] = np.asarray(self.above_fraction, dtype=np.float64)
        return pd.DataFrame(cols)

    def __iter__(self) -> Iterator[str]:
        return iter(SWEEP_COLUMNS)

    def __len__(self) -> int:
        return len(self.case)


@dataclass(frozen=True)
class Mode:
    """One mode of a linearised model: a conjugate pair (or a real eigenvalue)."""

    index: int
    conjugate: int | None
    eigenvalue: complex
    natural_frequency_rad_s: float
    natural_frequency_hz: float
    damping_ratio: float
    cable_participation: float
    kind: str
    cable_mode: int
    mac: float


def _modes(items: list[dict[str, Any]] | None) -> list[Mode] | None:
    return None if items is None else [Mode(**m) for m in items]


@dataclass(frozen=True)
class ModalDecomposition:
    """``eigenvalues`` [1/s]; ``right`` (columns Phi_j); ``left`` (columns Psi_j,
    ``left.T @ right = I``); ``modes`` (classified, for a :class:`LinearSystem`;
    None for a bare matrix, whose states rwiv cannot name)."""

    eigenvalues: np.ndarray
    right: np.ndarray
    left: np.ndarray
    modes: list[Mode] | None


@dataclass(frozen=True)
class ModalDesign:
    """The active modal controller (paper Eq. 12) at one wind speed: ``gain``
    (the row k, ``f_c = -k (z - z_s)`` [N]), ``targets``, ``open_loop`` and
    ``closed_loop`` eigenvalues (the latter recomputed from ``A - b k``),
    ``closed_loop_at_targets``, ``max_relative_shift_of_uncontrolled``,
    ``modes``, ``controlled``, ``already_damped``, ``linear_system`` (A, b and
    the state names) and ``description``."""

    gain: np.ndarray
    gain_imag_ratio: float
    targets: np.ndarray
    controlled_indices: list[int]
    modal_gains: np.ndarray
    open_loop: np.ndarray
    closed_loop: np.ndarray
    closed_loop_at_targets: np.ndarray
    max_relative_shift_of_uncontrolled: float
    modes: list[Mode]
    controlled: list[Mode]
    already_damped: list[Mode]
    linear_system: LinearSystem
    description: str

    @property
    def A(self) -> np.ndarray:
        return self.linear_system.A

    @property
    def b(self) -> np.ndarray:
        return self.linear_system.b

    def _summary_items(self) -> list[tuple[str, Any]]:
        return [
            ("controlled", [m.cable_mode for m in self.controlled]),
            ("already_damped", [m.cable_mode for m in self.already_damped]),
            ("states", len(self.gain)),
            ("closed_loop_max_real_part", float(np.max(self.closed_loop.real)) if len(self.closed_loop) else float("nan")),
            ("max_relative_shift_of_uncontrolled", self.max_relative_shift_of_uncontrolled),
            ("gain", self.gain),
            ("description", self.description),
        ]

    def __repr__(self) -> str:
        return _summary_repr("ModalDesign", self._summary_items())

    def _repr_html_(self) -> str:
        return _summary_html("rwiv ModalDesign", self._summary_items())


@dataclass(frozen=True)
class ControllerDesign:
    """An active controller of ``params.control`` designed at one wind speed.

    ``gain`` (the row k, ``f = -k e`` [N], e = z - z_s); ``method`` (``modal``,
    ``lqr``, ``given``), ``feedback`` (``state``, ``observer``), ``model``
    (``full`` or ``cable``: the linear model designed on) and
    ``design_wind_speed`` [m/s]; ``regulator_poles`` = eig(A - b k) and
    ``observer_poles`` = eig(A - L C) on the design model, ``closed_loop``
    (their union, recomputed from the closed-loop matrix) and
    ``closed_loop_on_plant`` (the controller on the full plant at the wind speed
    asked for); ``linear_system`` (the design model).

    With LQR: ``Q``, ``R``, the Riccati solution ``X`` and its
    ``lqr_relative_residual`` (``control.lqr(A, B, Q, R)`` gives the same gain).
    With the observer: the Kalman gain ``L``, the output equation ``C``, ``D``
    (``y = C e + D f``), the noise input ``G`` and densities ``QN``, ``RN``
    (``control.lqe(A, G, C, QN, RN)`` gives the same ``L``), ``P`` and
    ``kalman_relative_residual``, and ``sensors``. ``sigma_robustness``: with
    ``sigmas=``, the closed loop's largest real part on the plant linearised at
    each rivulet sigma. ``targets`` (a modal design's), the plant's
    ``closed_loop_at_targets`` (nearest to each), ``closed_loop_unstable`` and
    ``max_relative_shift_of_uncontrolled`` (the modal check, when the design's
    plant is the one assessed) are core's assessment, as ``rwiv poles``
    reports it. Pass the design to :func:`simulate` as ``controller=``.
    """

    method: str
    feedback: str
    model: str
    design_wind_speed: float
    gain: np.ndarray
    description: str
    regulator_poles: np.ndarray
    observer_poles: np.ndarray
    closed_loop: np.ndarray
    closed_loop_on_plant: np.ndarray
    linear_system: LinearSystem
    Q: np.ndarray | None
    R: float | None
    X: np.ndarray | None
    lqr_relative_residual: float | None
    L: np.ndarray | None
    C: np.ndarray | None
    D: np.ndarray | None
    G: np.ndarray | None
    QN: np.ndarray | None
    RN: np.ndarray | None
    P: np.ndarray | None
    kalman_relative_residual: float | None
    sensors: list[dict[str, Any]]
    sigma_robustness: dict[str, np.ndarray] | None
    params: Params = field(repr=False)
    targets: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=complex), repr=False)
    closed_loop_at_targets: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=complex), repr=False)
    closed_loop_unstable: int = 0
    max_relative_shift_of_uncontrolled: float | None = None

    @property
    def A(self) -> np.ndarray:
        return self.linear_system.A

    @property
    def B(self) -> np.ndarray:
        return self.linear_system.b.reshape(-1, 1)

    def _summary_items(self) -> list[tuple[str, Any]]:
        return [
            ("method", self.method),
            ("feedback", self.feedback),
            ("model", self.model),
            ("design_wind_speed", self.design_wind_speed),
            ("states", len(self.gain)),
            ("sensors", [f"{s['quantity']}@{s['position_m']:g} m" for s in self.sensors]),
            ("closed_loop_on_plant_max_real_part", float(np.max(self.closed_loop_on_plant.real)) if len(self.closed_loop_on_plant) else float("nan")),
            ("closed_loop_unstable", self.closed_loop_unstable),
            ("gain", self.gain),
            ("description", self.description),
        ]

    def __repr__(self) -> str:
        return _summary_repr("ControllerDesign", self._summary_items())

    def _repr_html_(self) -> str:
        return _summary_html("rwiv ControllerDesign", self._summary_items())

    @classmethod
    def _from(cls, d: dict[str, Any], params: Params) -> "ControllerDesign":
        lqr, kal = d["lqr"] or {}, d["kalman"] or {}
        return cls(
            method=d["method"],
            feedback=d["feedback"],
            model=d["model"],
            design_wind_speed=d["design_wind_speed"],
            gain=d["gain"],
            description=d["description"],
            regulator_poles=d["regulator_poles"],
            observer_poles=d["observer_poles"],
            closed_loop=d["closed_loop"],
            closed_loop_on_plant=d["closed_loop_on_plant"],
            linear_system=d["linear_system"],
            Q=lqr.get("Q"),
            R=lqr.get("R"),
            X=lqr.get("X"),
            lqr_relative_residual=lqr.get("relative_residual"),
            L=kal.get("L"),
            C=kal.get("C"),
            D=None if "D" not in kal else kal["D"].reshape(-1, 1),
            G=kal.get("G"),
            QN=kal.get("QN"),
            RN=kal.get("RN"),
            P=kal.get("P"),
            kalman_relative_residual=kal.get("relative_residual"),
            sensors=kal.get("sensors", []),
            sigma_robustness=d["sigma_robustness"],
            params=params,
            targets=d["targets"],
            closed_loop_at_targets=d["closed_loop_at_targets"],
            closed_loop_unstable=d["closed_loop_unstable"],
            max_relative_shift_of_uncontrolled=d["max_relative_shift_of_uncontrolled"],
        )


def _real_array(name: str, value: Any) -> np.ndarray:
    """``value`` as float64, refusing what a cast would quietly mangle:
    complex (the imaginary part dropped with only a ComplexWarning),
    datetime, object, string and boolean arrays."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name}: a gain must hold real numbers (int or float), not dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def _table_text(table: Any, name: str) -> str | None:
    """A user's table (a path, CSV text or an array) as CSV text, for a
    dataset's attributes; None for the shipped default."""
    if table is None:
        return None
    if isinstance(table, np.ndarray) or (isinstance(table, (list, tuple)) and table and not isinstance(table, str)):
        arr = np.asarray(table, dtype=np.float64)
        header = "phi_deg,cl,cd" if name == "aero" else "u0_mps,theta0_deg"
        return header + "\n" + "".join(",".join(repr(float(x)) for x in row) + "\n" for row in arr)
    text = str(table)
    if "\n" in text:
        return text
    return _rwiv.read_input_file(f"{name}: table", text)


def _with_controller(params: Params, controller: Any) -> Params:
    """A copy of ``params`` whose active controller is ``controller``: a
    :class:`ControllerDesign`'s control section (its actuator, sensors and
    design wind speed; :meth:`Model._applying` then runs its gains as
    designed) or a gain row (``control.design = "given"``)."""
    if isinstance(controller, ControllerDesign):
        p = params.copy()
        src = controller.params.control.to_dict()
        src["design_wind_speed_mps"] = controller.design_wind_speed
        p.control.update(src)
        return p
    if isinstance(controller, ModalDesign):
        controller = controller.gain
    gain = _real_array("controller", controller)
    if gain.ndim == 2 and 1 in gain.shape:
        gain = gain.ravel()
    if gain.ndim != 1:
        raise ValueError(f"controller: a gain row must be 1-D (or 1 x n), not of shape {gain.shape}")
    p = params.copy()
    p.control.design = "given"
    p.control.gain = gain
    return p


class Model:
    """The nonlinear model assembled once at one wind speed [m/s], with the
    controller of ``control`` (one of :data:`CONTROL_CASES`: ``"none"``,
    ``"passive"``, ``"semiactive"``, ``"active"``, ``"tuned"``, ``"devices"``).

    ``model.simulate()``, ``model.linearize()`` and
    ``model.design_modal_controller()`` reuse the assembly; ``model.rhs(t, z)`` is
    ``dz/dt`` for ``z`` laid out as ``model.state_names``, so any Python
    integrator can integrate the same system, e.g.
    ``scipy.integrate.solve_ivp(model.rhs, (0, T), model.initial_state())``.
    """

    def __init__(
        self,
        params: Params,
        wind_speed: float,
        control: str = "none",
        tuned: "TunedController | None" = None,
    ):
        self._m = _rwiv.Model(params, float(wind_speed), control, _tuned_json(tuned))
        self._params = params.copy()
        self._recipe: tuple[Any, ...] = (Model, (self._params, float(wind_speed), control, tuned))

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickles (and deep-copies) by its recipe: the parameters, the wind
        speed and the control (or the design it runs); the assembly is
        deterministic, so the copy is the same model to the bit."""
        return self._recipe

    def __repr__(self) -> str:
        return f"Model(U0 = {self.wind_speed:g} m/s, control={self.control!r}, N = {self._params.cable.elements}, {len(self.state_names)} states)"

    @classmethod
    def _applying(cls, params: Params, wind_speed: float, design: "ControllerDesign") -> "Model":
        """The model of ``params`` at ``wind_speed`` running ``design`` as it
        was designed: its ``gain`` and observer gain ``L`` applied unchanged
        (its actuator and sensors those of ``design.params.control``)."""
        p = _with_controller(params, design)
        m = cls.__new__(cls)
        gain = _real_array("controller.gain", design.gain)
        if gain.ndim != 1:
            raise ValueError(f"controller.gain: a gain row must be 1-D, not of shape {gain.shape}")
        L = None if design.L is None else _real_array("controller.L", design.L)
        if L is not None and L.ndim != 2:
            raise ValueError(f"controller.L: the observer gain must be 2-D, not of shape {L.shape}")
        m._m = _rwiv.Model.applying(
            p, float(wind_speed), design.params, float(design.design_wind_speed), gain, L
        )
        m._params = p.copy()
        m._recipe = (Model._applying, (params.copy(), float(wind_speed), design))
        return m

    def simulate(self, full: bool = True) -> Simulation:
        """Integrates the nonlinear model for ``params.simulation.duration_s``;
        ``full=False`` keeps only the midspan and the force. A setting that
        this run does not use (sensors under full-state feedback, an actuator
        limit without the active case) is a ``UserWarning``."""
        _warn_inert(self._params, [self.control])
        for w in self._m.warnings:
            _warn(f"{self.control}: {w}")
        return Simulation._from(
            self._m.simulate(full),
            params=self._params,
            wind_speed=self.wind_speed,
            case=self.control,
            node_x=self.node_x,
            element_x=self.element_x,
        )

    def linearize(
        self, include_passive_damper: bool = False, sensors: list[dict[str, Any]] | None = None
    ) -> LinearSystem:
        """The equivalent linear system (paper Eqs. 8-11) about the static state;
        ``sensors`` (default ``params.control.sensors``) give ``abcd()``'s C, D."""
        return self._m.linearize(include_passive_damper, sensors)

    def design_controller(self, sigmas: Sequence[float] | None = None) -> ControllerDesign:
        """The active controller of ``params.control`` for this model; see
        :class:`ControllerDesign`."""
        d = self._m.design_controller(None if sigmas is None else [float(s) for s in sigmas])
        return ControllerDesign._from(d, self._params)

    def design_modal_controller(self) -> ModalDesign:
        """The active modal controller of ``params.control`` for this model."""
        d = self._m.design_modal_controller()
        for key in ("modes", "controlled", "already_damped"):
            d[key] = _modes(d[key])
        return ModalDesign(**d)

    def rhs(self, t: float, z: np.ndarray) -> np.ndarray:
        """dz/dt [SI] at time t [s]."""
        return self._m.rhs(float(t), np.asarray(z, dtype=np.float64))

    def force(self, t: float, z: np.ndarray) -> float:
        """The controller's force on the cable [N] (0 without one; with several
        ports, the first port's)."""
        return self._m.force(float(t), np.asarray(z, dtype=np.float64))

    def forces(self, t: float, z: np.ndarray) -> list[float]:
        """The force at each of the devices' ports [N] (empty without one)."""
        return self._m.forces(float(t), np.asarray(z, dtype=np.float64))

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
    def controller_state_dim(self) -> int:
        """The controller's own states (observer estimate, actuator lag) that
        :meth:`rhs` and :meth:`force` expect after the plant's ``state_dim``."""
        return self._m.controller_state_dim

    @property
    def cable_dofs(self) -> int:
        return self._m.cable_dofs

    @property
    def rivulet_dofs(self) -> int:
        return self._m.rivulet_dofs

    @property
    def state_names(self) -> list[str]:
        return self._m.state_names

    @property
    def node_x(self) -> np.ndarray:
        """Free-node positions from the lower support [m]."""
        return self._m.node_x

    @property
    def element_x(self) -> np.ndarray:
        """Element midpoints from the lower support [m] (where the rivulet angles live)."""
        return self._m.element_x

    @property
    def wind_speed(self) -> float:
        return self._m.wind_speed

    @property
    def control(self) -> str:
        return self._m.control


def simulate(
    params: Params,
    wind_speed: float,
    control: str = "none",
    full: bool = True,
    controller: "ControllerDesign | TunedController | np.ndarray | Sequence[float] | None" = None,
) -> Simulation:
    """Integrates the nonlinear cable-rivulet system at mean wind speed
    ``wind_speed`` [m/s] for ``params.simulation.duration_s`` with control
    ``"none"``, ``"passive"`` (the damper of ``params.damper``),
    ``"semiactive"`` (the MR damper of ``params.semiactive``), ``"active"``
    (the controller of ``params.control``), ``"tuned"`` or ``"devices"``
    (``params.devices``); see :data:`CONTROL_CASES`. ``controller``: run this active
    controller instead (implies ``control="active"``): a :class:`ControllerDesign`
    (run as designed: its ``gain`` and observer gain ``L`` unchanged, its
    observer's model the design's, its actuator and sensors those of
    ``design.params``; a plant with another number of elements is refused),
    a :class:`ModalDesign` (its gain row) or a plain gain row
    (``f = -k (z - z_s)``, 4N - 2 entries, e.g. from ``control.lqr``); or a
    :class:`TunedController` from :func:`tune` (runs the ``"tuned"`` case).
    ``full=False`` keeps only the midspan and the force. Without
    ``controller=``, the same as ``Model(params, wind_speed, control).simulate(full)``."""
    if isinstance(controller, TunedController):
        if control not in ("none", "tuned"):
            raise ValueError(f"a TunedController runs the tuned case, not control={control!r}")
        return Model(params, wind_speed, "tuned", controller).simulate(full)
    if controller is not None:
        if control not in ("none", "active"):
            raise ValueError(f"controller= runs the active case, not control={control!r}")
        if isinstance(controller, ControllerDesign):
            return Model._applying(params, wind_speed, controller).simulate(full)
        params, control = _with_controller(params, controller), "active"
    return Model(params, wind_speed, control).simulate(full)


def _interactive() -> bool:
    """A terminal on stderr, or a Jupyter kernel."""
    import sys

    if "ipykernel" in sys.modules:
        return True
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class _Bar:
    """A tqdm bar driven by ``(done, total)`` reports."""

    def __init__(self, desc: str):
        try:
            from tqdm.auto import tqdm
        except ImportError as e:  # pragma: no cover - the message is the point
            raise ImportError(
                "progress=True needs tqdm: pip install tqdm (or pip install rwiv[progress])"
            ) from e
        self._tqdm = tqdm
        self._bar = None
        self._desc = desc

    def __call__(self, done: int, total: int) -> None:
        if self._bar is None:
            self._bar = self._tqdm(total=total, desc=self._desc, unit="point")
        self._bar.update(done - self._bar.n)
        if done >= total:
            self._bar.close()


def _progress(progress: Any, desc: str) -> Any:
    """The progress callback for ``progress``: None (a bar when interactive and
    tqdm is installed), False, True (a bar) or a callable ``(done, total)``."""
    if progress is False:
        return None
    if callable(progress):
        return progress
    if progress is True:
        return _Bar(desc)
    if progress is None and _interactive():
        try:
            return _Bar(desc)
        except ImportError:
            return None
    return None


def sweep(
    params: Params,
    wind_speeds: Iterable[float],
    cases: Sequence[str] = CASES,
    threads: int | None = None,
    progress: Any = None,
    seeds: int | Sequence[int] | None = None,
    controller: "TunedController | None" = None,
) -> SweepResult:
    """Runs every (wind speed [m/s], case) in parallel inside Rust; one row per
    point, in the order wind speed, then case. ``threads`` bounds the worker
    threads (default: all cores; at most 4 x the cores). A point that fails or
    leaves the model's validity has NaN numbers and says why in ``status``
    (``diverged: ...``, ``error: ...``); Ctrl-C raises ``KeyboardInterrupt``.
    ``progress``: None (the default) shows a progress bar (tqdm) on a terminal
    or in Jupyter when tqdm is installed, and nothing otherwise; False never;
    True always (tqdm needed); a callable is called as ``progress(done,
    total)`` on the calling thread as points finish (an exception from it stops
    the sweep and is raised). An exception that stops the sweep (Ctrl-C's
    ``KeyboardInterrupt``, the callback's) carries the finished points as its
    ``partial`` attribute (a :class:`SweepResult`; the points not run say
    ``interrupted``).

    In a turbulent wind (``params.turbulence.intensity_u > 0``) every point
    runs the realisation ``turbulence.seed``; ``seeds`` runs several: a
    count (``turbulence.seed``, ``turbulence.seed + 1``, ...) or the seeds
    themselves. Each (wind speed, case, seed) is one row (``seed``,
    ``above_fraction``), and ``statistics`` holds the mean and the spread
    over the seeds (:meth:`SweepResult.statistics_frame`;
    :meth:`SweepResult.to_xarray` has a ``seed`` dimension).

    ``controller``: a :class:`TunedController` for the ``"tuned"`` case
    (one fixed controller at every wind speed)."""
    if "tuned" in cases and controller is None:
        raise ValueError("the `tuned` case runs a fixed-order controller: give it as controller= (from rwiv.tune)")
    if not isinstance(wind_speeds, np.ndarray):
        wind_speeds = list(wind_speeds)
    speeds = np.ascontiguousarray(wind_speeds, dtype=np.float64).ravel()
    seed_list = _seed_list(params, seeds)
    _warn_inert(params, list(cases))
    try:
        d = _rwiv.sweep(
            params, speeds, list(cases), threads, _progress(progress, "rwiv sweep"), seed_list, _tuned_json(controller)
        )
    except BaseException as e:
        partial = getattr(e, "partial", None)
        if isinstance(partial, dict):
            e.partial = _sweep_result(partial)
        raise
    for w in d.pop("warnings", []):
        _warn(w)
    return _sweep_result(d)


def _seed_list(params: Params, seeds: int | Sequence[int] | None) -> list[int] | None:
    """``seeds`` as the list of seeds: a count from ``turbulence.seed``, or
    the seeds given."""
    if seeds is None:
        return None
    top = 2**63 - 1
    if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool):
        if not 1 <= seeds <= 10_000:
            raise ValueError(f"seeds = {seeds}: give a count in [1, 10000] or a list of seeds")
        first = params.turbulence.seed
        if first + int(seeds) - 1 > top:
            raise ValueError(f"seeds = {seeds} from turbulence.seed = {first}: the seeds must lie in [0, {top}]")
        return [first + k for k in range(int(seeds))]
    out = [int(s) for s in seeds]
    if any(not 0 <= s <= top for s in out):
        raise ValueError(f"seeds = {out}: seeds are integers in [0, {top}]")
    return out


def _warn_linear(params: Params) -> None:
    """A ``UserWarning`` when ``params`` has a turbulent wind that a linear
    tool (linearisation, design, stability, damper curve) does not use."""
    note = _rwiv.linear_tools_note(params)
    if note:
        _warn(note)


def wind_field(params: Params, wind_speed: float, seed: int | None = None, as_dataset: bool = False) -> Any:
    """The turbulent wind field of ``params.turbulence`` at mean speed
    ``wind_speed`` [m/s] for realisation ``seed`` (default
    ``turbulence.seed``): the samples rwiv's simulation interpolates.

    Returns a dict: ``t`` [s], ``element_x`` [m] (element midpoints from the
    lower support), ``u`` (the along-wind speed ``U0 + u``, samples x
    elements) and ``w`` (the vertical velocity, positive up) [m/s],
    ``equilibrium_speed`` [m/s] (the filtered speed the rivulet's
    equilibrium follows), ``dt`` [s]. With ``as_dataset`` an
    ``xarray.Dataset`` over ``time`` and ``element_x``."""
    d = _rwiv.wind_field(params, float(wind_speed), seed)
    if not as_dataset:
        return d
    import xarray as xr

    return xr.Dataset(
        {
            "u": (("time", "element_x"), d["u"], {"units": "m/s", "long_name": "along-wind speed U0 + u"}),
            "w": (("time", "element_x"), d["w"], {"units": "m/s", "long_name": "vertical velocity (up)"}),
            "equilibrium_speed": (("time",), d["equilibrium_speed"], {"units": "m/s"}),
        },
        coords={
            "time": ("time", d["t"], {"units": "s"}),
            "element_x": ("element_x", d["element_x"], {"units": "m"}),
        },
        attrs={"wind_speed_mps": d["wind_speed"], "seed": d["seed"], "rwiv_version": __version__},
    )


def _warn(message: str) -> None:
    """A ``UserWarning`` pointing at the user's line: the first frame outside
    the rwiv package, however deep the call into it was."""
    import os
    import sys
    import warnings

    here = os.path.dirname(os.path.abspath(__file__))
    frame, level = sys._getframe(1), 2
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(here):
        frame, level = frame.f_back, level + 1
    warnings.warn(message, UserWarning, stacklevel=level)


def _warn_inert(params: Params, cases: Sequence[str]) -> None:
    """A ``UserWarning`` for each setting of ``params`` that no case of
    ``cases`` uses (the CLI warns on stderr by the same rule, in the same
    commands: simulate, sweep, design/poles, stability)."""
    for w in _rwiv.inert_settings(params, list(cases)):
        _warn(w)


def _sweep_result(d: dict[str, Any]) -> SweepResult:
    d["case"] = np.asarray(d["case"])
    d["method"] = np.asarray(d["method"])
    d["status"] = np.asarray(d["status"])
    return SweepResult(**d)


def design_controller(
    params: Params, wind_speed: float, sigmas: Sequence[float] | None = None
) -> ControllerDesign:
    """The active controller of ``params.control`` (``design`` modal, lqr or
    given; ``feedback`` state or observer on ``control.sensors``; ``model``
    full or cable) at one wind speed [m/s]; ``sigmas``: also the closed loop's
    largest real part on the plant linearised at each rivulet sigma [rad/s]."""
    _warn_linear(params)
    _warn_inert(params, ["active"])
    return Model(params, wind_speed).design_controller(sigmas)


def linearize(
    params: Params,
    wind_speed: float,
    include_passive_damper: bool = False,
    sensors: list[dict[str, Any]] | None = None,
) -> LinearSystem:
    """The equivalent linear system (paper Eqs. 8-11) about the static state:
    ``A`` (4N-2 square), ``b`` (a unit force at the actuator node), ``f``, the
    blocks ``M``, ``C``, ``K`` (2N-1 square), ``aero_damping`` (C_a [N s/m]),
    ``aero_stiffness`` (K_a [N/rad]), ``rivulet_coupling`` (Mr_bar [1/m]),
    ``rivulet_damping`` (c_eq [1/s]), ``mean_load`` [N], ``static_state``,
    ``actuator_node`` (1-based), ``actuator_distance_m`` and ``state_names``.
    ``abcd()`` gives ``(A, B, C, D)`` for ``control.ss``: C, D of ``sensors``
    (dicts ``quantity``, ``position_m``; default ``params.control.sensors``),
    or the full state without sensors; ``output_names`` names the outputs."""
    _warn_linear(params)
    return Model(params, wind_speed).linearize(include_passive_damper, sensors)


def modal(A: LinearSystem | np.ndarray) -> ModalDecomposition:
    """Complex eigen-decomposition: of a :class:`LinearSystem` (its modes
    classified as cable or rivulet, with cable mode numbers) or of any real
    square array, any memory layout (``modes`` None: rwiv cannot tell which
    states of a bare matrix are the cable's)."""
    if not isinstance(A, LinearSystem):
        A = np.asarray(A, dtype=np.float64)
    d = _rwiv.modal(A)
    return ModalDecomposition(d["eigenvalues"], d["right"], d["left"], _modes(d["modes"]))


def design_modal_controller(params: Params, wind_speed: float) -> ModalDesign:
    """The active modal controller of ``params.control`` (paper Eq. 12) at one
    wind speed; see :class:`ModalDesign`."""
    _warn_linear(params)
    return Model(params, wind_speed).design_modal_controller()


class _Keyed:
    """Read a typed result like the dict it used to be (``r["key"]``), with
    the keys of the CLI's ``--json``."""

    def __getitem__(self, key: str) -> Any:
        if key not in self.keys():
            raise KeyError(f"no field {key!r}; fields: {', '.join(self.keys())}")
        return getattr(self, key)

    def keys(self) -> tuple[str, ...]:
        return tuple(f.name for f in fields(self))  # type: ignore[arg-type]


class Optimum(NamedTuple):
    """The largest damping of a damper curve: ``coefficient`` c_opt [N s/m]
    and ``damping_ratio`` zeta_max (a pair: ``c, zeta = curve.fe_optimum``)."""

    coefficient: float
    damping_ratio: float


@dataclass(frozen=True)
class CurvePoint(_Keyed):
    """One coefficient of a damper curve: ``coefficient`` [N s/m], the FE
    model's ``fe_damping_ratio`` and ``fe_frequency_hz`` [Hz], the exact
    string's ``exact_damping_ratio`` (NaN where Newton fails) and Krenk's
    ``krenk_damping_ratio``."""

    coefficient: float
    fe_damping_ratio: float
    fe_frequency_hz: float
    exact_damping_ratio: float
    krenk_damping_ratio: float


@dataclass(frozen=True)
class EquivalentPoint(_Keyed):
    """The MR damper of ``params.semiactive`` at one constant command on a
    damper curve, as its equivalent linear damper at the curve's point:
    ``label`` ("MR passive-off", "MR passive-on"), ``command_v`` [V], the
    stroke test's ``stroke_m`` [m] and ``frequency_hz`` (the mode's) [Hz],
    ``coefficient`` c_eq [N s/m], ``stiffness`` k_eq [N/m], the FE model's
    ``fe_damping_ratio`` and ``fe_frequency_hz`` with both, the exact
    string's ``exact_damping_ratio`` with both and ``exact_without_spring``
    (NaN where Newton fails)."""

    label: str
    command_v: float
    stroke_m: float
    frequency_hz: float
    coefficient: float
    stiffness: float
    fe_damping_ratio: float
    fe_frequency_hz: float
    exact_damping_ratio: float
    exact_without_spring: float


@dataclass(frozen=True)
class DamperCurve(_Keyed):
    """The damping of cable mode ``mode`` against the damper coefficient, as
    ``rwiv damper --json`` gives it: the damper's ``position_m`` and
    ``support_distance_m`` [m], ``with_wind`` (the FE model included the
    rivulet and the wind), ``points`` (one :class:`CurvePoint` per
    coefficient) and the optima ``fe_optimum``, ``exact_optimum`` (None if
    Newton failed) and ``krenk_optimum`` (:class:`Optimum`), and ``mr``, the
    MR damper at passive-off and passive-on (:class:`EquivalentPoint`). The columns
    ``coefficient_ns_per_m``, ``fe_damping_ratio``, ``fe_frequency_hz``,
    ``exact_damping_ratio`` and ``krenk_damping_ratio`` are arrays over the
    points."""

    mode: int
    position_m: float
    support_distance_m: float
    with_wind: bool
    points: list[CurvePoint]
    fe_optimum: Optimum
    exact_optimum: Optimum | None
    krenk_optimum: Optimum
    mr: list[EquivalentPoint]

    @classmethod
    def _from(cls, d: dict[str, Any]) -> "DamperCurve":
        def nan(v: Any) -> float:
            return float("nan") if v is None else float(v)

        opt = lambda o: None if o is None else Optimum(o["coefficient"], o["damping_ratio"])  # noqa: E731
        return cls(
            mode=d["mode"],
            position_m=d["position_m"],
            support_distance_m=d["support_distance_m"],
            with_wind=d["with_wind"],
            points=[CurvePoint(**{k: nan(v) for k, v in p.items()}) for p in d["points"]],
            fe_optimum=opt(d["fe_optimum"]),
            exact_optimum=opt(d["exact_optimum"]),
            krenk_optimum=opt(d["krenk_optimum"]),
            mr=[
                EquivalentPoint(**{k: v if k == "label" else nan(v) for k, v in m.items()})
                for m in d["mr"]
            ],
        )

    def _column(self, name: str) -> np.ndarray:
        return np.array([getattr(p, name) for p in self.points], dtype=np.float64)

    @property
    def coefficient_ns_per_m(self) -> np.ndarray:
        return self._column("coefficient")

    @property
    def fe_damping_ratio(self) -> np.ndarray:
        return self._column("fe_damping_ratio")

    @property
    def fe_frequency_hz(self) -> np.ndarray:
        return self._column("fe_frequency_hz")

    @property
    def exact_damping_ratio(self) -> np.ndarray:
        return self._column("exact_damping_ratio")

    @property
    def krenk_damping_ratio(self) -> np.ndarray:
        return self._column("krenk_damping_ratio")

    def __getitem__(self, key: str) -> Any:
        # The columns too, as the dict this used to be had them.
        if key in _CURVE_COLUMNS:
            return getattr(self, key)
        return super().__getitem__(key)


_CURVE_COLUMNS = (
    "coefficient_ns_per_m",
    "fe_damping_ratio",
    "fe_frequency_hz",
    "exact_damping_ratio",
    "krenk_damping_ratio",
)


def device_test(
    params: Params | None = None,
    amplitude_m: float = 0.01,
    frequency_hz: float | None = None,
    commands_v: Iterable[float] | None = None,
    cycles: int = 3,
    samples_per_cycle: int = 400,
) -> dict[str, Any]:
    """The MR damper of ``params.semiactive`` alone under the stroke
    ``x = amplitude_m sin(2 pi frequency_hz t)`` (default: the cable's first
    natural frequency) at each constant command (default 0, V_max / 2 and
    V_max [V]), as ``rwiv device --json``: ``model``, ``parameters`` (every
    parameter by its name in the model, SI, after scaling), ``force_scale``,
    ``max_force_n``, and ``runs``, one dict per command with its equivalent
    damper (``equivalent_coefficient`` [N s/m], ``equivalent_stiffness``
    [N/m], ``energy_per_cycle_j``, ``peak_force_n``) and its history as
    arrays ``t_s``, ``x_m``, ``x_dot_mps``, ``force_n``, ``energy_j``. The
    force excludes the accumulator's preload ``k1 x0``."""
    p = Params() if params is None else params
    cmds = None if commands_v is None else [float(v) for v in commands_v]
    out = json.loads(_rwiv.device_test(p, amplitude_m, frequency_hz, cmds, cycles, samples_per_cycle))
    for run in out["runs"]:
        for key in ("t_s", "x_m", "x_dot_mps", "force_n", "energy_j"):
            run[key] = np.asarray(run[key], dtype=np.float64)
    return out


def damper_curve(
    params: Params,
    mode: int = 1,
    coefficients: Iterable[float] | None = None,
    wind_speed: float | None = None,
) -> DamperCurve:
    """Damping ratio of cable mode ``mode`` against the damper coefficient at
    ``params.damper.position_m``: the FE model (the cable alone, or with the
    rivulet and the wind at ``wind_speed``; the mode tracked by its eigenvector
    through the optimum), the exact taut string and Krenk's asymptote.
    ``coefficients`` [N s/m] default to 81 values from 1/100 to 100 x Krenk's
    optimum. A :class:`DamperCurve` with the keys of ``rwiv damper --json``."""
    _warn_linear(params)
    cs = None if coefficients is None else np.ascontiguousarray(list(coefficients), dtype=np.float64)
    return DamperCurve._from(json.loads(_rwiv.damper_curve(params, mode, cs, wind_speed)))


@dataclass(frozen=True)
class TrackedMode(_Keyed):
    """One cable mode followed across the wind speeds: ``cable_mode`` and,
    per speed, ``frequency_hz`` [Hz], ``damping_ratio`` and
    ``real_part_per_s`` [1/s]."""

    cable_mode: int
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    real_part_per_s: np.ndarray


@dataclass(frozen=True)
class Band(_Keyed):
    """A wind-speed range where some eigenvalue has Re > 0: ``from_mps``,
    ``to_mps`` [m/s], and whether each is a located edge (``from_is_edge``,
    ``to_is_edge``; else the range's own end)."""

    from_mps: float
    to_mps: float
    from_is_edge: bool
    to_is_edge: bool


@dataclass(frozen=True)
class StabilityDiagram(_Keyed):
    """The stability diagram of one ``case``, as ``rwiv stability --json``
    gives it: ``wind_speed_mps`` [m/s] and ``max_real_part_per_s`` [1/s]
    arrays, ``modes`` (:class:`TrackedMode`), ``bands`` (:class:`Band`, edges
    bisected to ``edge_tolerance_mps``). :meth:`to_pandas` gives one row per
    speed with each tracked mode's damping ratio."""

    case: str
    wind_speed_mps: np.ndarray
    max_real_part_per_s: np.ndarray
    modes: list[TrackedMode]
    bands: list[Band]
    edge_tolerance_mps: float

    @classmethod
    def _from(cls, d: dict[str, Any]) -> "StabilityDiagram":
        arr = lambda v: np.array(v, dtype=np.float64)  # noqa: E731
        return cls(
            case=d["case"],
            wind_speed_mps=arr(d["wind_speed_mps"]),
            max_real_part_per_s=arr(d["max_real_part_per_s"]),
            modes=[
                TrackedMode(
                    cable_mode=m["cable_mode"],
                    frequency_hz=arr(m["frequency_hz"]),
                    damping_ratio=arr(m["damping_ratio"]),
                    real_part_per_s=arr(m["real_part_per_s"]),
                )
                for m in d["modes"]
            ],
            bands=[Band(**b) for b in d["bands"]],
            edge_tolerance_mps=d["edge_tolerance_mps"],
        )

    def to_pandas(self) -> Any:
        import pandas as pd

        return pd.DataFrame(
            {
                "wind_speed_mps": self.wind_speed_mps,
                "max_real_part_per_s": self.max_real_part_per_s,
                **{f"zeta_{m.cable_mode}": m.damping_ratio for m in self.modes},
            }
        )


def stability(
    params: Params,
    wind_speeds: Iterable[float],
    control: str = "none",
    modes: int = 5,
    controller: "TunedController | None" = None,
) -> StabilityDiagram:
    """The stability diagram of the linear model (open loop for ``"none"``,
    with the damper for ``"passive"``, closed loop for ``"active"``, the
    configured ``params.devices`` for ``"devices"``) over increasing
    ``wind_speeds`` [m/s]: a :class:`StabilityDiagram` with the keys of
    ``rwiv stability --json``. ``controller``: the :class:`TunedController`
    of ``control="tuned"``."""
    _warn_linear(params)
    speeds = np.ascontiguousarray(list(wind_speeds), dtype=np.float64)
    _warn_inert(params, [control])
    return StabilityDiagram._from(
        json.loads(_rwiv.stability(params, speeds, control, modes, _tuned_json(controller)))
    )


def _tuned_json(controller: "TunedController | None") -> str | None:
    if controller is None:
        return None
    if not isinstance(controller, TunedController):
        raise TypeError(f"controller: expected a TunedController (from rwiv.tune), not {type(controller).__name__}")
    return controller.to_json()


class TunedController:
    """A fixed-order output-feedback controller tuned over a plant set
    (:func:`tune`, or ``rwiv tune``'s JSON via :meth:`load`):
    ``x_k' = A x_k + B y``, ``f = C x_k + D y`` on ``sensors`` (displacement
    minus its static value [m], velocity [m/s]) through the actuator at
    ``actuator_position_m`` with ``force_limit_n``. ``achieved`` holds the
    worst-case margins on the design models, on the full plants of the
    tuning grid and of a grid twice as fine; ``starts`` each start's outcome.
    Pass it as ``controller=`` to :func:`simulate`, :func:`sweep` (case
    ``"tuned"``) and :func:`stability` (``control="tuned"``);
    :meth:`to_control` gives a ``control.StateSpace``."""

    def __init__(self, doc: dict[str, Any]):
        if not isinstance(doc, dict) or "controller" not in doc:
            raise ValueError("TunedController: expected the JSON object rwiv tune writes (with a 'controller' key)")
        self._doc = doc

    @classmethod
    def from_json(cls, text: str) -> "TunedController":
        """From the JSON text ``rwiv tune`` writes."""
        return cls(json.loads(text))

    @classmethod
    def load(cls, path: str) -> "TunedController":
        """From a file ``rwiv tune --out`` wrote."""
        return cls.from_json(_rwiv.read_input_file("controller", str(path)))

    def to_json(self) -> str:
        return json.dumps(self._doc)

    def save(self, path: str) -> None:
        """Writes the JSON (the file ``--controller`` reads)."""
        import os
        import tempfile

        d = os.path.dirname(os.path.abspath(path))
        fd, tmp = tempfile.mkstemp(dir=d, prefix=".rwiv-")
        try:
            with os.fdopen(fd, "w") as f:
                f.write(json.dumps(self._doc, indent=2) + "\n")
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    def __reduce__(self) -> tuple[Any, ...]:
        return (TunedController.from_json, (self.to_json(),))

    def _mat(self, key: str, rows: int, cols: int) -> np.ndarray:
        return np.array(self._doc["controller"][key], dtype=np.float64).reshape(rows, cols)

    @property
    def order(self) -> int:
        return len(self._doc["controller"]["a"])

    @property
    def sensors(self) -> list[dict[str, Any]]:
        """The sensors, as dicts ``quantity``, ``position_m`` (and
        ``noise_std`` when one was given): what :func:`linearize` takes."""
        return [{k: v for k, v in s.items() if v is not None} for s in self._doc["controller"]["sensors"]]

    @property
    def A(self) -> np.ndarray:
        return self._mat("a", self.order, self.order)

    @property
    def B(self) -> np.ndarray:
        return self._mat("b", self.order, len(self.sensors))

    @property
    def C(self) -> np.ndarray:
        return self._mat("c", 1, self.order)

    @property
    def D(self) -> np.ndarray:
        return self._mat("d", 1, len(self.sensors))

    @property
    def actuator_position_m(self) -> float:
        return float(self._doc["controller"]["actuator_position_m"])

    @property
    def force_limit_n(self) -> float | None:
        return self._doc["controller"].get("force_limit_n")

    @property
    def achieved(self) -> dict[str, Any]:
        return self._doc["achieved"]

    @property
    def plant_set(self) -> dict[str, Any]:
        return self._doc["plant_set"]

    @property
    def starts(self) -> list[dict[str, Any]]:
        return self._doc["starts"]

    def abcd(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return self.A, self.B, self.C, self.D

    def to_control(self) -> Any:
        """The controller as a ``control.StateSpace`` (python-control), inputs
        named by sensor (``velocity_at_3m``, ``displacement_at_37p5m``: a dot
        is not allowed in a signal name), output ``f`` [N]."""
        import control

        names = [
            f"{s['quantity']}_at_{s['position_m']:g}m".replace(".", "p").replace("-", "m")
            for s in self.sensors
        ]
        return control.ss(*self.abcd(), inputs=names, outputs=["f"])

    def __repr__(self) -> str:
        a = self.achieved
        return _summary_repr(
            "TunedController",
            [
                ("order", self.order),
                ("sensors", len(self.sensors)),
                ("force_limit_n", self.force_limit_n),
                ("design_abscissa_per_s", a["design_abscissa_per_s"]),
                ("finer_grid_worst_per_s", a["finer_grid"]["worst_per_s"]),
                ("stable_on_finer_grid", a["finer_grid"]["stable"]),
            ],
        )


def _sensor_dict(s: Any) -> dict[str, Any]:
    """A sensor given as ``"velocity@3"`` (the CLI's ``--sensor`` syntax,
    parsed by rwiv-core) or as a dict."""
    if isinstance(s, str):
        return {k: v for k, v in json.loads(_rwiv.parse_sensor(s)).items() if v is not None}
    if isinstance(s, dict):
        return dict(s)
    raise TypeError(f"sensors: each is 'quantity@position' or a dict, not {type(s).__name__}")


def tune(
    params: Params,
    sensors: Sequence[Any] | None = None,
    force_limit: float = 1e4,
    wind_speeds: Iterable[float] | None = None,
    sigmas: Iterable[float] | None = None,
    order: int = 2,
    design_modes: int = 12,
    margin: float = 0.01,
    force_weight: float | None = None,
    starts: int = 3,
    seed: int = 1,
    max_iterations: int = 150,
    threads: int | None = None,
    progress: Any = None,
) -> TunedController:
    """Tunes one fixed-order controller (``rwiv tune``) for every wind speed
    [m/s] and rivulet sigma [rad/s] of the grid (default 6 to 14 in 0.5,
    and 0 to 0.5 in 0.05): worst-case spectral abscissa, then the mean H2
    norm, on reduced plants; checked on the full plants of the grid and of
    one twice as fine. ``sensors``: ``"velocity@3"`` strings or dicts
    (default: velocity at the actuator, displacement at L/4).
    ``progress`` as in :func:`sweep` (iterations against a budget)."""
    opts: dict[str, Any] = {
        "order": int(order),
        "modes": int(design_modes),
        "margin": float(margin),
        "force_limit_n": float(force_limit),
        "force_weight": None if force_weight is None else float(force_weight),
        "random_starts": int(starts),
        "seed": int(seed),
        "max_iterations": int(max_iterations),
        "sensors": [_sensor_dict(s) for s in (sensors or [])],
    }
    if wind_speeds is not None:
        opts["wind_speeds"] = [float(u) for u in wind_speeds]
    if sigmas is not None:
        opts["sigmas"] = [float(x) for x in sigmas]
    text = _rwiv.tune(params, json.dumps(opts), threads, _progress(progress, "rwiv tune"))
    return TunedController.from_json(text)


@dataclass(frozen=True)
class BridgeResult:
    """A bridge's cables against the PTI criterion and the model
    (:func:`bridge`): the table of ``rwiv bridge`` (``DIR/cables.csv``), one
    row a cable, ``columns`` in order (units in the names), ``notes`` (the
    inventory's header notes) and ``assessments`` (each cable's full result
    as a dict, ``None`` for a cable that failed)."""

    columns: tuple[str, ...]
    text_columns: frozenset[str]
    rows: tuple[tuple[Any, ...], ...]
    notes: str = ""
    assessments: tuple[dict[str, Any] | None, ...] = ()

    def __len__(self) -> int:
        return len(self.rows)

    def __getitem__(self, column: str) -> np.ndarray:
        """One column: float64 (NaN where the CSV is blank) or str."""
        j = self.columns.index(column)
        if column in self.text_columns:
            return np.array([r[j] for r in self.rows], dtype=object)
        return np.array([np.nan if r[j] is None else r[j] for r in self.rows], dtype=np.float64)

    def to_pandas(self) -> Any:
        """The table as a DataFrame, one row a cable."""
        import pandas as pd

        return pd.DataFrame({c: self[c] for c in self.columns})

    def to_xarray(self) -> Any:
        """The table as an xarray Dataset with the dimension ``cable``, every
        column a variable (``id`` included): what ``DIR/bridge.nc`` holds,
        plus the ids as the ``cable`` coordinate."""
        import xarray as xr

        ids = [str(v) for v in self["id"]]
        data = {c: ("cable", self[c].astype(str) if c in self.text_columns else self[c]) for c in self.columns}
        return xr.Dataset(data, coords={"cable": ids}, attrs={"inventory_notes": self.notes})


def _bridge_options(modes: int, damper_fraction: float, max_damper_fraction: float, wind_speeds: Any, band_tolerance: float, simulate: bool, above: float) -> str:
    o = json.loads(_rwiv.bridge_defaults())
    o.update(
        amplitude_threshold_m=above,
        modes=modes,
        damper_position_fraction=damper_fraction,
        max_position_fraction=max_damper_fraction,
        band_tolerance_mps=band_tolerance,
        simulate=bool(simulate),
    )
    if wind_speeds is not None:
        o["wind_speeds"] = [float(u) for u in wind_speeds]
    return json.dumps(o)


def _cables_text(cables: Any) -> tuple[str, str]:
    """``(text, name)`` of a cables table given as a path or as its text."""
    import os

    if isinstance(cables, (str, os.PathLike)) and "\n" not in str(cables):
        with open(cables, encoding="utf-8") as f:
            return f.read(), str(cables)
    return str(cables), "cables"


def _bridge_result(d: dict[str, Any]) -> BridgeResult:
    cols = d["columns"]
    return BridgeResult(
        columns=tuple(c["name"] for c in cols),
        text_columns=frozenset(c["name"] for c in cols if c["text"]),
        rows=tuple(tuple(r) for r in d["rows"]),
        notes=d["notes"],
        assessments=tuple(d["assessments"]),
    )


def bridge(
    cables: Any,
    params: Params | None = None,
    modes: int = 3,
    damper_fraction: float = 0.02,
    max_damper_fraction: float = 0.1,
    wind_speeds: Iterable[float] | None = None,
    band_tolerance: float = 0.01,
    simulate: bool = False,
    above: float = 0.05,
    ids: Sequence[str] | None = None,
    progress: Any = None,
) -> BridgeResult:
    """A bridge's cables (``rwiv bridge``): ``cables`` is the path of a
    cables table or its text (the columns of ``rwiv bridge --help``);
    ``params`` the study (its model settings; each cable's own properties
    replace the cable's). ``ids`` assesses only those cables (the whole
    table is checked). ``progress`` as in :func:`sweep` (a bar on a
    terminal; a callable gets ``(done, total)`` cables); Ctrl-C stops it
    (``KeyboardInterrupt``). Returns a :class:`BridgeResult` with exactly the
    columns and values of ``DIR/cables.csv``."""
    text, name = _cables_text(cables)
    params = Params() if params is None else params
    options = _bridge_options(modes, damper_fraction, max_damper_fraction, wind_speeds, band_tolerance, simulate, above)
    ids = None if ids is None else list(ids)
    return _bridge_result(json.loads(_rwiv.bridge(params, text, name, options, ids, _progress(progress, "rwiv bridge"))))
