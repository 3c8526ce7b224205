"""Type stubs of the compiled extension (crates/rwiv-py)."""

import os
from typing import Any, ClassVar, Literal

import numpy as np
import numpy.typing as npt

__version__: str
SWEEP_COLUMNS: list[str]
CONTROL_CASES: list[str]
SWEEP_SCHEMA: list[tuple[str, str, str]]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
#: A table: None (the shipped surrogate), a path, CSV text (a str with line
#: breaks) or a 2-D float array of columns.
Table = str | os.PathLike[str] | FloatArray | None

class CableParams:
    fields: ClassVar[list[str]]
    length: float
    """L [m], chord length; [0.1, 5000]"""
    diameter: float
    """D [m], diameter (radius R = D/2); [1e-3, 2] and < L/10"""
    tension: float
    """T [N]; > 0, with f1 = sqrt(T/mu)/2L in [0.01, 100] Hz"""
    mass_per_length: float
    """mu [kg/m]; [1e-3, 1e4]"""
    damping_ratio: float
    """zeta_s [-], structural damping of modes 1 and 2 (Rayleigh); [0, 1)"""
    elements: int
    """N [-], linear finite elements (N-1 free nodes); 2..2000"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class WindParams:
    fields: ClassVar[list[str]]
    inclination_deg: float
    """alpha [deg], cable inclination; [0, 90]"""
    yaw_deg: float
    """beta [deg], yaw of the wind from the normal of the cable plane (0: across it); [-90, 90]"""
    influence_factor: float
    """epsilon [-], influence factor on the wind angle (Eq. 7); [0, 1]"""
    air_density: float
    """rho [kg/m^3]; [0, 10] (0 = no aerodynamic load)"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class RivuletParams:
    fields: ClassVar[list[str]]
    damping_ratio: float
    """zeta_r [-]; [0, 1000]"""
    damping_exponent: float
    """alpha_r [-]: 0 viscous, 1 fluid damping; [0, 4]"""
    frequency_rad_s: float | None
    """omega_r [rad/s]; default: the FE model's first circular frequency"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class DamperParams:
    fields: ClassVar[list[str]]
    position_m: float
    """a [m] from the lower support, a node of the mesh; [1e-3 L, (1 - 1e-3) L]"""
    coefficient: float | Literal["optimal"]
    """c [N s/m] up to 1000 x the mode-1 optimum, or "optimal" = Krenk: sqrt(T mu) L / (n pi a), a = distance to the nearer support"""
    target_mode: int
    """n [-], mode the optimal damper is tuned to; 1..N-1"""
    snap_to_node: bool
    """true: damper and actuator at the nearest free node instead (results depend on N)"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class ControlParams:
    fields: ClassVar[list[str]]
    rivulet_velocity_std: float
    """sigma [rad/s] of the stochastic linearisation of the rivulet damping; [0, 100]"""
    modes: list[int] | Literal["unstable"]
    """controlled cable mode numbers, or "unstable" (every pair with Re > 0)"""
    target_damping_ratio: float | list[float]
    """closed-loop zeta of each controlled mode (or a list, one per mode); (-1, 1)"""
    target_poles: list[list[float]] | None
    """explicit closed-loop poles [re, im], re < 0, instead of zeta"""
    actuator_position_m: float | None
    """[m] from the lower support, [1e-3 L, (1 - 1e-3) L]; default: damper.position_m"""
    only_add_damping: bool
    """leave modes already damped beyond the target alone"""
    design: Literal["modal", "lqr", "given"]
    """the gain: "modal" (Eq. 12), "lqr" ([control.lqr]) or "given" (control.gain)"""
    model: Literal["full", "cable"]
    """designed on "full" (cable + rivulet, Eq. 11) or "cable" (the rivulet's load left out: an unknown force to the observer; robust to the rivulet model)"""
    lqr: dict[str, float]
    """the LQR weights: {"force_weight": R [m/N] > 0, "rivulet_weight": q_theta [J/rad^2] >= 0, "rivulet_rate_weight": q_theta_dot [J s^2/rad^2] >= 0}"""
    gain: FloatArray | list[float] | None
    """with design = "given": 4N - 2 entries, layout [u, theta, u', theta'] (or --gain FILE)"""
    feedback: Literal["state", "observer"]
    """ "state" (every state measured) or "observer" (Kalman filter on [[control.sensor]])"""
    sensors: list[dict[str, Any]]
    """the observer's sensors: [{"quantity": "displacement" | "velocity" | "acceleration", "position_m": (0, L), "noise_std": > 0 (optional)}], at most 16"""
    observer: dict[str, float]
    """the observer's noise model: {"process_noise": s_w [N/m/sqrt(Hz)], "rivulet_process_noise": s_theta, "sensor_bandwidth_hz": B [Hz] > 0}"""
    schedule: Literal["per-wind-speed", "fixed"] | None
    """ "per-wind-speed" (redesign at every U0) or "fixed"; default: fixed iff U_d is given"""
    design_wind_speed_mps: float | None
    """design once at U_d in [0, 100] and keep the gain fixed; default: redesign at every U0"""
    force_limit_n: float | None
    """|f| <= f_max [N], [1, 1e8]; default: unlimited"""
    actuator_time_constant_s: float | None
    """first-order actuator lag tau [s]; default: none"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class InitialParams:
    fields: ClassVar[list[str]]
    perturbation_m: float
    """[m], midspan amplitude of the mode-shape perturbation; |a| <= max_displacement_ratio L"""
    perturbation_mode: int
    """n [-], perturbed cable mode, shape sin(n pi x / L); 1..N-1"""
    from_static: bool
    """start from the static deflection under the mean wind"""
    rivulet_angle_rad: float
    """theta(0) [rad], relative to theta0; [-pi, pi]"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class SolverParams:
    fields: ClassVar[list[str]]
    method: Literal["auto", "dopri5", "ros34pw2"]
    """ "auto" (ROS34PW2 for the bare cable, the damper and the MR damper; DOPRI5 for active control that applies force, and for the bare cable in turbulent wind), "dopri5", "ros34pw2" """
    rtol: float
    """relative tolerance; [1e-13, 1) (5e-5: the sweep's amplitudes within 0.5 % of rtol 1e-9)"""
    atol: float
    """absolute tolerance [m, rad, m/s, rad/s]; [1e-15, 1]"""
    max_steps: int
    """largest number of steps per simulation"""
    max_step_s: float | None
    """[s], largest step; >= duration / max_steps; default: none"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class SimulationParams:
    fields: ClassVar[list[str]]
    duration_s: float
    """[s], simulated time; > 0"""
    output_interval_s: float
    """[s], output sampling (dense output); (0, duration]"""
    max_displacement_ratio: float
    """largest |u - u_s| at any node, as a fraction of L; (0, 1]"""
    max_time_outside_table_s: float
    """[s] an angle of attack may stay outside the aero table; >= 0"""
    max_record_mib: float
    """[MiB], largest record kept in memory; [1, 1048576]"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class SemiactiveParams:
    fields: ClassVar[list[str]]
    model: Literal["bouc-wen", "bingham"]
    """the MR damper's model: Spencer et al.'s modified Bouc-Wen, or Bingham (friction plus viscous)"""
    law: Literal["passive-off", "passive-on", "clipped-optimal", "clipped-viscous"]
    """how the command is chosen"""
    position_m: float | None
    """[m] from the lower support; None: damper.position_m"""
    max_force_n: float
    """[N], force capacity at V_max and reference_velocity_mps; [1, 1e8]"""
    reference_velocity_mps: float
    """[m/s], the stroke velocity amplitude the capacity is stated at; (0, 10]"""
    negative_stiffness_ratio: float
    """kappa = k a / T of the clipped-viscous law; [-0.9, 0]"""
    power_at_max_w: float
    """[W], the coil's electrical power at V_max; [0, 1e5]"""
    bouc_wen: dict[str, float]
    """the modified Bouc-Wen parameters before scaling, SI (alpha_a ... v_max)"""
    bingham_smoothing_mps: float
    """[m/s], v_s of the Bingham friction f_c tanh(x'/v_s); [1e-6, 1]"""
    switching_band: float
    """delta of the clipped laws' smoothed switch, on w = (f_c - f) f / (max(|f|, f0) max(|f_c|, |f|, f0)), f0 = 0.01 F_max; [1e-4, 1]"""
    linearization_amplitude_m: float | None
    """[m], the stroke of the equivalent linear damper in the linear tools; None: the reference stroke"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class TurbulenceParams:
    fields: ClassVar[list[str]]
    intensity_u: float
    """I_u = sigma_u / U0, the along-wind turbulence intensity; [0, 0.5]; 0 (default): the steady wind"""
    intensity_w: float | None
    """I_w; None: I_u / 2; [0, 0.5]"""
    spectrum: Literal["von-karman", "kaimal"]
    """the one-point spectrum"""
    length_scale_u_m: float
    """[m], xL_u; (0, 1e4]"""
    length_scale_w_m: float
    """[m], xL_w; (0, 1e4]"""
    coherence_decay_u: float
    """C_u of Davenport's exp(-C f dx / U0); [0, 100]"""
    coherence_decay_w: float
    """C_w; [0, 100]"""
    cutoff_hz: float
    """[Hz], the highest frequency generated; <= sample_rate_hz / 2"""
    sample_rate_hz: float
    """[Hz], the rate of the samples; <= 1000"""
    frequency_resolution_hz: float | None
    """[Hz], df; None: 1 / simulation.duration_s"""
    seed: int
    """the realisation"""
    equilibrium_time_constant_s: float | None
    """[s], tau of the rivulet equilibrium's low-pass; None: 2 zeta_r / omega_r; inf: the mean"""
    exceedance_m: float
    """[m], the amplitude whose exceedance the statistics report; > 0"""
    def __init__(self, **fields: Any) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def update(self, fields: dict[str, Any]) -> None: ...

class Params:
    @property
    def cable(self) -> CableParams: ...
    @property
    def wind(self) -> WindParams: ...
    @property
    def rivulet(self) -> RivuletParams: ...
    @property
    def damper(self) -> DamperParams: ...
    @property
    def control(self) -> ControlParams: ...
    @property
    def initial(self) -> InitialParams: ...
    @property
    def solver(self) -> SolverParams: ...
    @property
    def simulation(self) -> SimulationParams: ...
    @property
    def semiactive(self) -> SemiactiveParams: ...
    @property
    def turbulence(self) -> TurbulenceParams: ...
    aero: Table
    rivulet_equilibrium: Table
    #: The devices of the ``devices`` case, e.g.
    #: ``[{"kind": "viscous", "position_m": 3.0, "coefficient": "optimal"}]``.
    devices: list[dict[str, Any]]
    def __init__(self, *, aero: Table = None, rivulet_equilibrium: Table = None, **sections: dict[str, Any]) -> None: ...
    @staticmethod
    def from_toml(path: str | os.PathLike[str]) -> Params: ...
    @staticmethod
    def from_toml_text(text: str, source_name: str = "<string>", base_dir: str | os.PathLike[str] | None = None) -> Params: ...
    @staticmethod
    def from_dataset(ds: Any) -> Params:
        """The parameters of a ``Simulation.to_xarray()`` dataset (its
        ``rwiv_config`` attribute and the user's tables)."""
        ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> dict[str, dict[str, Any]]: ...
    def validate(self) -> None: ...
    def copy(self) -> Params: ...

class LinearSystem:
    @property
    def A(self) -> FloatArray: ...
    @property
    def b(self) -> FloatArray: ...
    @property
    def f(self) -> FloatArray: ...
    @property
    def M(self) -> FloatArray: ...
    @property
    def damping(self) -> FloatArray:
        """The damping matrix of Eq. 10 (not the output matrix of ``abcd()``)."""
        ...
    @property
    def C(self) -> FloatArray:
        """Deprecated: the damping matrix; use ``damping``."""
        ...
    @property
    def K(self) -> FloatArray: ...
    @property
    def aero_damping(self) -> FloatArray: ...
    @property
    def aero_stiffness(self) -> FloatArray: ...
    @property
    def rivulet_coupling(self) -> FloatArray: ...
    @property
    def rivulet_damping(self) -> float: ...
    @property
    def mean_load(self) -> FloatArray: ...
    @property
    def static_state(self) -> FloatArray: ...
    @property
    def actuator_node(self) -> int: ...
    @property
    def actuator_distance_m(self) -> float: ...
    @property
    def cable_dofs(self) -> int: ...
    @property
    def rivulet_dofs(self) -> int: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def includes_passive_damper(self) -> bool: ...
    @property
    def output_names(self) -> list[str]: ...
    @property
    def input_names(self) -> list[str]: ...
    def abcd(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]: ...
    def to_control(self) -> Any:
        """python-control's ``StateSpace``, states, input ``f`` and outputs named."""
        ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    @staticmethod
    def _from_state(state: str) -> LinearSystem: ...

class Model:
    def __init__(
        self, params: Params, wind_speed: float, control: str = "none", tuned: str | None = None
    ) -> None: ...  # tuned: the JSON of `rwiv tune`
    @staticmethod
    def applying(
        params: Params,
        wind_speed: float,
        design_params: Params,
        design_wind_speed: float,
        gain: FloatArray,
        observer_gain: FloatArray | None = None,
    ) -> Model: ...
    def simulate(self, full: bool = True) -> dict[str, Any]: ...
    @property
    def warnings(self) -> list[str]: ...
    def linearize(
        self, include_passive_damper: bool = False, sensors: list[dict[str, Any]] | None = None
    ) -> LinearSystem: ...
    def design_modal_controller(self) -> dict[str, Any]: ...
    def design_controller(self, sigmas: list[float] | None = None) -> dict[str, Any]: ...
    def rhs(self, t: float, z: FloatArray) -> FloatArray: ...
    def force(self, t: float, z: FloatArray) -> float: ...
    def forces(self, t: float, z: FloatArray) -> list[float]: ...
    def initial_state(self) -> FloatArray: ...
    def static_state(self) -> FloatArray: ...
    def midspan(self, z: FloatArray) -> float: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def controller_state_dim(self) -> int: ...
    @property
    def cable_dofs(self) -> int: ...
    @property
    def rivulet_dofs(self) -> int: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def wind_speed(self) -> float: ...
    @property
    def control(self) -> str: ...
    @property
    def node_x(self) -> FloatArray: ...
    @property
    def element_x(self) -> FloatArray: ...

def sweep(
    params: Params,
    wind_speeds: FloatArray,
    cases: list[str],
    threads: int | None = None,
    progress: Any = None,
    seeds: list[int] | None = None,
    tuned: str | None = None,
) -> dict[str, Any]: ...
def wind_field(params: Params, wind_speed: float, seed: int | None = None) -> dict[str, Any]: ...
def linear_tools_note(params: Params) -> str | None: ...
def modal(a: LinearSystem | FloatArray) -> dict[str, Any]: ...
def stability(
    params: Params,
    wind_speeds: FloatArray,
    control: str = "none",
    modes: int = 5,
    tuned: str | None = None,
) -> str: ...  # the JSON of `rwiv stability --json`
def parse_sensor(text: str) -> str: ...  # the JSON of QUANTITY@POSITION[:NOISE_STD]
def tune(
    params: Params, options: str, threads: int | None = None, progress: Any = None
) -> str: ...  # options: the JSON of core's TuneOptions; returns the JSON `rwiv tune` writes
def bridge(
    params: Params,
    cables: str,
    name: str,
    options: str,
    ids: list[str] | None = None,
    progress: Any = None,
) -> str: ...  # JSON: columns, rows, notes, assessments (the table of `rwiv bridge`)
def bridge_defaults() -> str: ...  # the JSON of the default BridgeOptions
def bridge_cables(cables: str, name: str) -> str: ...  # the parsed cables table as JSON
def damper_curve(
    params: Params,
    mode: int = 1,
    coefficients: FloatArray | None = None,
    wind_speed: float | None = None,
) -> str: ...  # the JSON of `rwiv damper --json`

def device_test(
    params: Params,
    amplitude_m: float = 0.01,
    frequency_hz: float | None = None,
    commands_v: list[float] | None = None,
    cycles: int = 3,
    samples_per_cycle: int = 400,
) -> str: ...  # the JSON of `rwiv device --json`

def inert_settings(params: Params, cases: list[str]) -> list[str]: ...
def read_input_file(what: str, path: str | os.PathLike[str]) -> str: ...
def max_threads() -> int: ...
