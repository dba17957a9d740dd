"""The fully coupled helicopter + cable + sonar model (seed §2.4), 25 + 6(N-1) + 12 states,
integrated in Rust with one RK4 step for the whole system."""

from __future__ import annotations

import functools
import math

import numpy as np

import helitow._core as _core

from .config import Config
from .errors import ConfigError, SimulationError
from .heli import HeliTrim, _period
from .states import coupled_layout, heli_layout
from .tow import TowTrim
from .uh60 import heli_params

__all__ = ["coupled_model", "coupled_state_names", "coupled_step", "coupled_initial_state",
           "simulate_coupled"]


@functools.lru_cache(maxsize=8)
def coupled_model(config: Config) -> _core.CoupledModel:
    """The Rust coupled model for a configuration (cached)."""
    return _core.CoupledModel(heli_params(config), config.core_json())


def coupled_state_names(n_elements: int) -> tuple[str, ...]:
    """``heli.u_b`` … ``heli.nu_0_tr``, then the SM2 names (``cable.…``, ``sonar.…``)."""
    return coupled_layout(n_elements).names


def coupled_step(config: Config, dt_is: float = 0.2, speed: float | None = None, *,
                 winch: bool = False) -> float:
    """The RK4 step of the coupled model [s]: the largest step that divides the inverse
    step ``dt_is`` into whole steps and is below both the rotor's step (T/36, one blade
    passage T = 2π/(4Ω)) and the cable's stable step at ``speed`` (with a ``winch``, that
    of its short top element: the core's winch step factor)."""
    speed = config.flight.speed if speed is None else speed
    model = coupled_model(config)
    cable = model.winch_stable_step(speed) if winch else model.cable_stable_step(speed)
    limit = min(_period(config) / 36.0, cable)
    return dt_is / math.ceil(dt_is / limit - 1e-9)


def check_step(config: Config, dt: float, speed: float) -> None:
    """Raise ConfigError if ``dt`` is above the stable step of the coupled model."""
    limit = min(_period(config) / 18.0, coupled_model(config).cable_stable_step(speed))
    if not dt <= limit:
        raise ConfigError(f"dt = {dt:.4g} s is above the stable RK4 step of the coupled model "
                          f"({limit:.4g} s for N = {config.cable.n_elements} at {speed} m/s: "
                          "the cable's 2/omega_n and drag limits and the rotor's T/18)")


def coupled_initial_state(config: Config, tow: TowTrim, heli: HeliTrim) -> np.ndarray:
    """The coupled state at t = 0 from the two sub-model trims (seed §2.5, the paper's
    order): the SM2 trim as it is (its suspension point at the configured altitude, every
    node and the sonar in equilibrium) and the helicopter trim moved so that its suspension
    point is that point. SM1's dynamics do not depend on its position, so the move keeps it
    trimmed; the start is the equilibrium of both sub-models."""
    rj, _ = coupled_model(config).suspension_point(np.ascontiguousarray(heli.state))
    xh = heli_layout().translate(heli.state, tow.nodes[0] - rj)
    return np.concatenate([xh, tow.state])


def simulate_coupled(config: Config, x0, controls, duration: float, *, t0: float = 0.0,
                     dt: float | None = None, gusts=None, sample_every: int = 0,
                     wing_incidence: float | None = None):
    """Integrate the coupled model with constant controls; ``gusts`` (n_steps, 3) NED gust
    at the helicopter, one per RK4 step, or None. Returns (x_final, samples, aux) with
    aux columns: cable force on the helicopter (3) NED [N], suspension point (3) [m],
    main- and tail-rotor power [W]. Raises SimulationError naming the time, block and
    state if it diverges. A ``dt`` above the stable step (``check_step``) raises
    ConfigError. ``wing_incidence`` [rad]: the sonar's wing over this run (default
    ``sonar.wing_incidence``; the inverse simulation's depth control by wing)."""
    model = coupled_model(config)
    if dt is None:
        dt = coupled_step(config)
    else:
        check_step(config, dt, config.flight.speed)
    n = int(round(duration / dt))
    g = np.zeros((1, 3)) if gusts is None else np.ascontiguousarray(gusts, dtype=float)
    env = config.environment
    inputs = _core.CoupledInputs(np.ascontiguousarray(controls, dtype=float), g,
                                 np.asarray(env.current, float), np.asarray(env.wind, float),
                                 config.sonar.wing_incidence if wing_incidence is None
                                 else float(wing_incidence))
    run = model.simulate(np.ascontiguousarray(x0, dtype=float),
                         _core.Steps(dt, n, sample_every, t0), inputs)
    xf, smp, aux, fail = run.x_final, run.samples, run.outputs, run.failure
    if fail is not None:
        tfail, idx, block, state = fail.t, fail.index, fail.block, fail.state
        raise SimulationError(f"coupled simulation diverged at t = {tfail:.3f} s: {block} "
                              f"state '{state}' (index {idx}) became non-finite",
                              t=tfail, block=block, state=state, index=idx)
    return xf, smp, aux
