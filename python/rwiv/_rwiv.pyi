"""Type stubs of the compiled extension (crates/rwiv-py). Parameters travel as
TOML text (``Params.to_toml()``); tables as CSV text or 2-D float arrays."""

from typing import Any

import numpy as np
import numpy.typing as npt

Table = str | npt.NDArray[np.float64] | None

def default_params_json() -> str: ...
def params_from_toml(text: str) -> str: ...
def validate(params_toml: str, aero: Table = None, rivulet_equilibrium: Table = None) -> None: ...
def simulate(
    params_toml: str,
    wind_speed: float,
    control: str = "none",
    full: bool = True,
    aero: Table = None,
    rivulet_equilibrium: Table = None,
) -> dict[str, Any]: ...
def sweep(
    params_toml: str,
    wind_speeds: npt.NDArray[np.float64],
    cases: list[str],
    aero: Table = None,
    rivulet_equilibrium: Table = None,
) -> dict[str, Any]: ...
def linearize(
    params_toml: str,
    wind_speed: float,
    include_passive_damper: bool = False,
    aero: Table = None,
    rivulet_equilibrium: Table = None,
) -> dict[str, Any]: ...
def modal(a: npt.NDArray[np.float64]) -> dict[str, Any]: ...
def design_modal_controller(
    params_toml: str, wind_speed: float, aero: Table = None, rivulet_equilibrium: Table = None
) -> dict[str, Any]: ...

class Model:
    def __init__(
        self,
        params_toml: str,
        wind_speed: float,
        control: str = "none",
        aero: Table = None,
        rivulet_equilibrium: Table = None,
    ) -> None: ...
    def rhs(self, t: float, z: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def force(self, t: float, z: npt.NDArray[np.float64]) -> float: ...
    def initial_state(self) -> npt.NDArray[np.float64]: ...
    def static_state(self) -> npt.NDArray[np.float64]: ...
    def midspan(self, z: npt.NDArray[np.float64]) -> float: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def cable_dofs(self) -> int: ...
    @property
    def rivulet_dofs(self) -> int: ...
    @property
    def wind_speed(self) -> float: ...
