"""Type stubs of the native module behind :mod:`aiauv` (see the docstrings there)."""

import os
from typing import Any, Dict, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
ArrayLike = Union[Sequence[float], npt.NDArray[Any]]
MatrixLike = Union[Sequence[Sequence[float]], npt.NDArray[Any]]

__version__: str
GAMMA_BOUND: float
"""2/√3: Lemma 1 needs γ above it (eq. 24)."""

class AiauvError(Exception):
    """Base class of every error raised by aiauv."""

class ScenarioError(AiauvError):
    """A scenario that cannot be read or run (syntax, unknown key, wrong type, unknown path,
    invalid values: every problem listed with its field and valid range)."""

class SearchError(AiauvError):
    """The search for ξ(0) found no admissible point."""

class DesignError(AiauvError):
    """The game controller refused its design or weights."""

class ControlError(AiauvError):
    """The controller component refused a measurement or a setting."""

class ModelError(AiauvError):
    """The vehicle model refused its input."""

class SimulationError(AiauvError):
    """A run stopped before its final time (from Result.raise_for_status())."""

class SweepError(AiauvError):
    """A study that cannot be read or run (every problem listed), an unfinished sweep
    without resume, or a file that cannot be written."""

class Scenario:
    """A simulation scenario (the TOML file the CLI runs), with fields by dotted path."""

    @staticmethod
    def builtin(name: str) -> Scenario:
        """A built-in scenario by name; ScenarioError lists the names if unknown."""
    @staticmethod
    def builtins() -> list[str]:
        """The names of the built-in scenarios."""
    @staticmethod
    def from_toml(text: str) -> Scenario:
        """A scenario from TOML text (ScenarioError with line and column if invalid)."""
    @staticmethod
    def from_file(path: Union[str, os.PathLike[str]]) -> Scenario:
        """A scenario from a TOML file (FileNotFoundError/OSError if unreadable)."""
    def to_toml(self) -> str:
        """The complete TOML; from_toml reads it back unchanged."""
    def to_dict(self) -> dict[str, Any]:
        """The scenario as nested dicts and lists."""
    def get(self, path: str, *default: Any) -> Any:
        """The value at a dotted path ("controller.gamma", "goal.q_initial[2]"); an unset
        optional field returns `default` if given, else raises ScenarioError."""
    def set(self, path: str, value: Any) -> None:
        """Sets a field by dotted path (None unsets an optional field); name and type are
        checked now, ranges by validate() and run()."""
    def update(self, fields: dict[str, Any]) -> None:
        """Sets several fields (path → value) at once; nothing changes if one is refused."""
    def validate(self) -> None:
        """Checks every field as run() would; ScenarioError lists every problem."""
    def baseline(self) -> Scenario:
        """The same scenario with every barrier weight switched off."""
    def copy(self) -> Scenario: ...
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, memo: Any) -> Scenario: ...
    def __eq__(self, other: object) -> bool: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...

class Result:
    """What a run produced: trajectory, summary, stop reason."""

    @property
    def array(self) -> FloatArray:
        """The trajectory, shape (samples, len(columns))."""
    @property
    def columns(self) -> list[str]:
        """Column names (the CLI's trajectory.csv header)."""
    @property
    def trajectory(self) -> dict[str, FloatArray]:
        """Column name → 1-D view into `array`."""
    def __getitem__(self, name: str) -> FloatArray: ...
    def __len__(self) -> int: ...
    @property
    def summary(self) -> dict[str, Any]:
        """The fields of the CLI's summary.json."""
    @property
    def stop_reason(self) -> str:
        """"completed", or "contact", "xi-pole", "non-finite", "diverged", "unstable-rate",
        "step-size", "loop-error", "max-steps"."""
    @property
    def error(self) -> Optional[str]:
        """The early stop's message, None if completed."""
    @property
    def stop_time(self) -> Optional[float]: ...
    @property
    def completed(self) -> bool: ...
    def raise_for_status(self) -> Result:
        """Raises SimulationError if the run stopped early; returns self otherwise."""
    def to_pandas(self) -> Any:
        """The trajectory as a pandas.DataFrame (needs pandas)."""

def run(scenario: Union[Scenario, str]) -> Result:
    """Runs a scenario (or a built-in by name) as `aiauv run` does, the GIL released.
    Raises ScenarioError or SearchError; an early stop is reported in the Result."""

def sweep(
    study: Union[str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"],
    shard: Optional[str] = None,
    resume: bool = False,
) -> Dict[str, Any]:
    """Runs a study file into `out` as `aiauv sweep` does, the GIL released: returns
    {"table": {column: array or list}, "aggregate": dict or None, "files": [...],
    "wall_time_s": float}. Raises SweepError."""

class Controller:
    """The controller component of a scenario, for a loop of your own."""

    def __init__(self, scenario: Union[Scenario, str], xi0: Optional[ArrayLike] = None) -> None:
        """Searches ξ(0) as run() would unless `xi0` is given; period 1/controller_rate
        (or dt_out)."""
    def update(self, t: float, state: ArrayLike) -> FloatArray:
        """One period with the plant state (aiauv.Plant's layout): the command (N·m, or
        rad/s² on the double integrator); ξ advances by dt."""
    def update_measured(
        self,
        t: float,
        q: ArrayLike,
        qdot: ArrayLike,
        base_position: Optional[ArrayLike] = None,
        base_orientation: Optional[ArrayLike] = None,
        base_twist: Optional[ArrayLike] = None,
    ) -> FloatArray:
        """One period from the measured quantities."""
    def initial_state(self) -> FloatArray: ...
    def certificate(self) -> dict[str, float]:
        """HJI certificate (10) at the last call: hji1, hji2, *_printed, v1, v2, h1_sq, h2_sq."""
    def margins(self) -> dict[str, FloatArray]:
        """pair_clearance, pair_pole, obstacle_clearance at the last call."""
    def set_xi(self, xi: ArrayLike) -> None: ...
    def game(self) -> "GameController": ...
    def copy(self) -> Controller: ...
    def __copy__(self) -> Controller: ...
    def _time_updates(self, t0: float, state: ArrayLike, count: int) -> float:
        """Benchmark helper: seconds per update with the loop inside Rust."""
    @property
    def command(self) -> FloatArray: ...
    @property
    def thrust(self) -> FloatArray: ...
    @property
    def u_star(self) -> FloatArray: ...
    @property
    def w_star(self) -> FloatArray: ...
    @property
    def u_applied(self) -> FloatArray: ...
    @property
    def virtual_input(self) -> FloatArray: ...
    @property
    def xi(self) -> FloatArray: ...
    @property
    def xi0(self) -> FloatArray: ...
    @property
    def xi_evaluated(self) -> FloatArray: ...
    @property
    def xi_dot(self) -> FloatArray: ...
    @property
    def error_state(self) -> FloatArray: ...
    @property
    def q_desired(self) -> FloatArray: ...
    @property
    def q_initial(self) -> FloatArray: ...
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def n(self) -> int: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def drives_torques(self) -> bool: ...

class Plant:
    """The plant of a scenario: state layout and derivative, and the vehicle's model."""

    def __init__(self, scenario: Union[Scenario, str], rigid: bool = False) -> None:
        """`rigid=True`: no added mass, drag, gravity or buoyancy (Pinocchio's rigid limit)."""
    def initial_state(self, q: Optional[ArrayLike] = None, qdot: Optional[ArrayLike] = None) -> FloatArray: ...
    def derivative(
        self, state: ArrayLike, command: ArrayLike, thrust: Optional[ArrayLike] = None
    ) -> FloatArray:
        """ẏ under the held command (torques saturated at plant.torque_limit); thrust sets the
        thruster forces (saturated at max_force) from then on."""
    @property
    def applied_torques(self) -> Optional[FloatArray]: ...
    @property
    def applied_thrust(self) -> Optional[FloatArray]: ...
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """M(q), (6+n) × (6+n), base twist first."""
    def forward_dynamics(
        self, q: ArrayLike, zeta: ArrayLike, tau: ArrayLike, orientation: Optional[ArrayLike] = None
    ) -> FloatArray:
        """ζ̇ = M⁻¹(τ - Cζ - Dζ - g) (37)."""
    def terms(self, q: ArrayLike, zeta: ArrayLike, orientation: Optional[ArrayLike] = None) -> dict[str, FloatArray]:
        """mass_matrix, c_zeta, d_zeta, g at a state."""
    def feedback_torques(
        self,
        v: ArrayLike,
        q: ArrayLike,
        zeta: ArrayLike,
        orientation: Optional[ArrayLike] = None,
        thrust: Optional[ArrayLike] = None,
        inertia_estimate: float = 1.0,
        drag_estimate: float = 1.0,
    ) -> FloatArray:
        """Joint torques (41) for the joint accelerations v, with estimates M^ = s M, D^ = s D."""
    def urdf(self) -> str: ...
    @property
    def n(self) -> int: ...
    @property
    def dof(self) -> int: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def model(self) -> str: ...
    @property
    def thrusters(self) -> int: ...

class Design:
    """Design constants γ, b1, b2, κ, R1, R2, validated (Lemma 1, Theorem 1)."""

    def __init__(
        self, n: int, gamma: float, b1: float, b2: float, kappa: float, r1: MatrixLike, r2: MatrixLike
    ) -> None: ...
    @staticmethod
    def from_scenario(scenario: Union[Scenario, str]) -> Design: ...
    @property
    def n(self) -> int: ...
    @property
    def gamma(self) -> float: ...
    @property
    def b1(self) -> float: ...
    @property
    def b2(self) -> float: ...
    @property
    def kappa(self) -> float: ...
    @property
    def k(self) -> float: ...
    @property
    def a(self) -> float: ...
    @property
    def r1(self) -> FloatArray: ...
    @property
    def r2(self) -> FloatArray: ...

class GameController:
    """The mixed H2/H∞ game controller (constant or a scenario's barrier weights)."""

    def __init__(self, design: Design, q1: MatrixLike, q2: MatrixLike) -> None: ...
    @staticmethod
    def from_scenario(scenario: Union[Scenario, str]) -> GameController: ...
    def evaluate(self, x: ArrayLike, xi: ArrayLike) -> dict[str, FloatArray]:
        """u, w (12) and xi_dot (11) at (x, ξ)."""
    def u_star(self, x: ArrayLike, xi: ArrayLike) -> FloatArray: ...
    def w_star(self, x: ArrayLike, xi: ArrayLike) -> FloatArray: ...
    def xi_dot(self, x: ArrayLike, xi: ArrayLike) -> FloatArray: ...
    def certificate(self, x: ArrayLike, xi: ArrayLike) -> dict[str, float]: ...
    def values(self, x: ArrayLike, xi: ArrayLike) -> tuple[float, float]: ...
    def pbar(self, xi: ArrayLike) -> dict[str, FloatArray]:
        """p1, p2, sigma1, sigma2 and the residuals of (16) at the weights at ξ."""
    def weights_at(self, x: ArrayLike) -> dict[str, FloatArray]: ...
    @property
    def design(self) -> Design: ...
    @property
    def n(self) -> int: ...
