"""Type stub of the Rust extension (``rust/python``): conversions only.

Parameters arrive as the JSON of the core's schema (``Config.core_json()``, mirrored by
``rust/core/src/config.rs``, which rejects a missing or an unknown key). Every run returns
one :class:`Trajectory`; a state that went non-finite is its :class:`Failure` (the callers
raise ``SimulationError`` from it). Invalid shapes or parameters raise ``ValueError``.
"""

from collections.abc import Callable, Sequence
from typing import Literal, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "cable_state_names", "heli_control_names", "heli_state_names", "parallel_threads",
    "schema_roundtrip", "sm2_input_names", "sonar_state_names", "state_layout", "state_names",
    "CableEnds", "CoupledInputs", "CoupledModel", "Failure", "HeliInputs", "HeliModel",
    "HeliParams", "Path", "Schedule", "Sm2Inputs", "Sm2Model", "Steps", "Trajectory",
    "__version__", "build_profile", "N_BLADES",
]

__version__: str
build_profile: str
#: Main-rotor blades: fixed by the 25-state layout.
N_BLADES: int

_F = NDArray[np.float64]
_System = Literal["sm2", "cable", "heli", "coupled"]

@final
class Steps:
    """The schedule of a run: ``n_steps`` RK4 steps of ``dt`` [s] from ``t0`` [s], the
    state sampled every ``sample_every`` steps (0: none)."""

    def __new__(cls, dt: float, n_steps: int, sample_every: int = 0, t0: float = 0.0) -> Steps: ...

@final
class Path:
    """A suspension-point (or cable-end) path, NED."""

    @staticmethod
    def linear(r0: _F, v: _F, t0: float = 0.0) -> Path:
        """r(t) = r0 + v (t - t0)."""
    @staticmethod
    def hermite(t: _F, r: _F, v: _F) -> Path:
        """Cubic Hermite through (t [s], r (k x 3) [m], v (k x 3) [m/s])."""

@final
class Schedule:
    """A piecewise-linear function of time through (t [s], values), held constant outside:
    the wing incidence theta_w(t) [rad] or the winch's pay-out rate L_dot(t) [m/s]."""

    def __new__(cls, t: _F, values: _F, what: str = "schedule") -> Schedule: ...
    @staticmethod
    def constant(value: float) -> Schedule: ...
    def __call__(self, t: float) -> float:
        """The value at time t."""

@final
class Failure:
    """The first non-finite state of a run."""

    @property
    def t(self) -> float:
        """Time at the end of the failing step [s]."""
    @property
    def step(self) -> int:
        """The failing step, from 1."""
    @property
    def index(self) -> int:
        """Index in the full state vector."""
    @property
    def block(self) -> str:
        """"heli", "cable" or "sonar" (the prefixes of ``state_names``)."""
    @property
    def state(self) -> str:
        """The state's name in its block."""

@final
class Trajectory:
    """What a run produced."""

    @property
    def t(self) -> _F:
        """Sample times [s] (n_s)."""
    @property
    def samples(self) -> _F:
        """Sampled states (n_s x n)."""
    @property
    def outputs(self) -> _F:
        """The system's extra outputs at the samples (n_s x k)."""
    @property
    def x_final(self) -> _F:
        """The state at ``t_final`` (at a failure, the non-finite one)."""
    @property
    def t_final(self) -> float:
        """Time of ``x_final`` [s]."""
    @property
    def steps_done(self) -> int:
        """Steps taken."""
    @property
    def failure(self) -> Failure | None:
        """None, or the first non-finite state."""

@final
class Sm2Inputs:
    """The steady inputs of SM2: water current and wind NED [m/s], wing incidence [rad]."""

    def __new__(cls, current: _F, wind: _F, theta_w: float) -> Sm2Inputs: ...

@final
class CableEnds:
    """The ends of a cable alone: paths of the top and bottom ends, the current NED [m/s]."""

    def __new__(cls, top: Path, bottom: Path, current: _F) -> CableEnds: ...

@final
class Sm2Model:
    """The cable + sonar sub-model (SM2), 6(N-1) + 12 states."""

    def __new__(cls, config_json: str) -> Sm2Model:
        """From the JSON of the core schema (``Config.core_json()``)."""
    @property
    def n_states(self) -> int:
        """Number of SM2 states, 6(N-1) + 12."""
    def stable_step(self, speed: float) -> float:
        """A safe RK4 step [s] at normal fluid speed ``speed`` [m/s]."""
    def rhs(self, x: _F, u: _F) -> tuple[_F, _F, _F]:
        """Right-hand side at state ``x`` and the 13 inputs ``u`` (``sm2_input_names()``):
        (x_dot, force on the suspension point NED [N], force on the sonar joint NED [N])."""
    @property
    def winch_elements(self) -> int:
        """Elements allocated with a winch, N_max (from ``winch.max_length``)."""
    def winch_stable_step(self, speed: float) -> float:
        """A safe RK4 step [s] with a winch at normal fluid speed ``speed`` [m/s]."""
    def simulate(
        self, x0: _F, steps: Steps, path: Path, inputs: Sm2Inputs,
        callback: Callable[[float, float], object] | None = None, integrator: str = "rk4", *,
        length_rate: Schedule | None = None, theta_w: Schedule | None = None,
        length_start: float | None = None, n_active: int | None = None,
    ) -> Trajectory:
        """Forward simulation with the suspension point on ``path``; ``callback(t_done,
        t_total)`` between chunks. Outputs (n_s x 6): the force on the suspension point
        NED [N], its position NED [m]. With ``length_rate`` (the winch's pay-out rate
        [m/s]) or ``theta_w`` (wing incidence [rad]) schedules: 6(N_max - 1) + 12 states
        (``x0`` may be a state of the configured cable) and 4 more outputs: cable length
        [m], active elements, theta_w [rad], pay-out rate [m/s]. ``integrator``: "rk4" or
        "imex" (ARS(2,3,2), the cable's axial spring-damper and water drag linearly
        implicit; fixed-length cable only)."""
    def simulate_batch(
        self, x0: _F, steps: Steps, paths: Sequence[Path], inputs: Sm2Inputs, threads: int = 0,
        integrator: str = "rk4", start_steps: Sequence[int] | None = None,
    ) -> list[Trajectory]:
        """One forward simulation per path over the same schedule, in parallel (rayon) with
        the GIL released: ``x0`` (1 x n) shared or (len(paths) x n). Each trajectory is
        bit-identical to :meth:`simulate` with the same arguments. ``threads``: 0 for rayon's
        global pool (``RAYON_NUM_THREADS``, else the cores), else that many workers.
        ``start_steps`` (one per path): run i continues from that step, its ``x0`` row the
        state after it; its samples begin with the next step's (bit-identical to the tail of
        the full run from the state it had there)."""
    def simulate_cable(self, x0: _F, steps: Steps, ends: CableEnds) -> Trajectory:
        """The cable alone (6(N-1) states) with its ends prescribed. Outputs (n_s x 6): the
        force of the cable on its top end and on its bottom end, NED [N]."""
    def straight_cable(self, r0: _F, rn: _F, v: _F) -> _F:
        """A straight cable state from r0 to rn, every node moving at v (NED)."""

@final
class HeliParams:
    """The UH-60A parameters of a configuration, built once (the tables read once), with
    the derived quantities."""

    def __new__(cls, config_json: str, table_dirs: Sequence[str]) -> HeliParams:
        """From the JSON of the core schema; relative table names are looked up in
        ``table_dirs``, in order."""
    @property
    def fuselage_mass(self) -> float:
        """Mass of the non-rotating part [kg]: the aircraft less the blades."""
    @property
    def fuselage_cg_station(self) -> tuple[float, float, float]:
        """CG of the non-rotating part (FS, WL, BL) [in]: the body origin."""
    @property
    def suspension_point(self) -> _F:
        """Suspension point r_JB, body axes from the fuselage CG [m]."""
    def twist(self, rbar: float) -> float:
        """Main-rotor built-in twist [rad] relative to the root at r/R = ``rbar``."""

@final
class HeliInputs:
    """The inputs of SM1: controls (theta0 root, A1s, B1s, theta0TR) [rad], wind NED
    [m/s], external force at the suspension point NED [N]; ``frozen_body`` holds the
    fuselage still."""

    def __new__(
        cls, controls: _F, wind: _F, ext_force: _F, frozen_body: bool = False,
    ) -> HeliInputs: ...

@final
class HeliModel:
    """The UH-60A model (SM1), 25 states and 4 controls."""

    def __new__(cls, params: HeliParams) -> HeliModel: ...
    def rhs(self, x: _F, inputs: HeliInputs) -> tuple[_F, _F]:
        """(x_dot (25), diagnostics (9): main- and tail-rotor shaft power [W], C_T,
        fuselage accelerations u v w p q r dot)."""
    def simulate(self, x0: _F, steps: Steps, inputs: HeliInputs) -> Trajectory:
        """Integrate with constant inputs. Outputs (n_s x 9): the diagnostics of ``rhs``."""

@final
class CoupledInputs:
    """The inputs of the coupled model: controls [rad], gusts (k x 3) NED [m/s] at the
    helicopter (one per step, or one row for all), current and wind NED [m/s], theta_w."""

    def __new__(
        cls, controls: _F, gusts: _F, current: _F, wind: _F, theta_w: float,
    ) -> CoupledInputs: ...

@final
class CoupledModel:
    """The coupled helicopter + cable + sonar model, 25 + 6(N-1) + 12 states."""

    def __new__(cls, heli: HeliParams, config_json: str) -> CoupledModel: ...
    @property
    def n_states(self) -> int:
        """25 + 6(N-1) + 12."""
    def cable_stable_step(self, speed: float) -> float:
        """Stable RK4 step bound of the cable [s] at normal speed ``speed`` [m/s]."""
    def suspension_point(self, xh: _F) -> tuple[_F, _F]:
        """Suspension point position and velocity (NED) of a helicopter state."""
    @property
    def winch_elements(self) -> int:
        """Elements allocated with a winch, N_max (from ``winch.max_length``)."""
    def winch_stable_step(self, speed: float) -> float:
        """Stable RK4 step bound of the cable with a winch [s] at normal speed [m/s]."""
    def simulate(
        self, x0: _F, steps: Steps, inputs: CoupledInputs, *,
        length_rate: Schedule | None = None, theta_w: Schedule | None = None,
        length_start: float | None = None, n_active: int | None = None,
    ) -> Trajectory:
        """Integrate with the gusts of ``inputs``, one per step. Outputs (n_s x 8): the
        cable force on the helicopter NED [N], the suspension point NED [m], main- and
        tail-rotor power [W]. With ``length_rate`` or ``theta_w`` schedules (as in
        ``Sm2Model.simulate``): 25 + 6(N_max - 1) + 12 states and the 4 winch outputs."""

def state_layout(system: _System, n_elements: int = 0) -> list[tuple[str, int, int]]:
    """The ordered blocks (name, start, length) of a system's state vector."""

def state_names(system: _System, n_elements: int = 0) -> list[str]:
    """Every state of a system as "block.name", in order."""

def schema_roundtrip(config_json: str) -> str:
    """The core schema re-serialised from the structs ``config_json`` deserialises into."""

def heli_state_names() -> list[str]:
    """Names of the 25 helicopter states, in order."""

def heli_control_names() -> list[str]:
    """Names of the 4 helicopter controls, in order."""

def sonar_state_names() -> list[str]:
    """Names of the 12 sonar states, in order."""

def cable_state_names(n_elements: int) -> list[str]:
    """Names of the 6(N-1) cable states for N elements, in order."""

def parallel_threads(threads: int = 0) -> int:
    """Rayon's worker count for ``threads`` (0: the global pool, ``RAYON_NUM_THREADS`` or
    the number of cores)."""
def sm2_input_names() -> list[str]:
    """Names of the 13 SM2 inputs, in order."""
