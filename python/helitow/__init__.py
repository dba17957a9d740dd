"""helitow: a helicopter towing a submerged sonar on a long elastic cable.

Simulation, trim and inverse simulation, with a Rust physics core (``helitow._core``).
"""

from __future__ import annotations

import helitow._core as _core

from .animation import animate
from .campaign import run_campaign
from .config import Config, load_config
from .errors import ConfigError, HelitowError, SimulationError, TrimError
from .heli import (
    HELI_CONTROL_NAMES,
    HELI_STATE_NAMES,
    HeliResult,
    HeliTrim,
    simulate_helicopter,
    trim_helicopter,
)
from .inverse import InverseError, InverseSimulator, inverse_simulate
from .results import InverseResult, Result, TowResult, load_result
from .states import (
    SM2_INPUT_NAMES,
    SONAR_STATE_NAMES,
    StateLayout,
    cable_state_names,
    coupled_layout,
    heli_layout,
    pack_sm2,
    sm2_layout,
    sm2_state_names,
    unpack_sm2,
)
from .tow import TowTrim, simulate_tow, stable_step, trim_tow
from .turn_trim import TurnTrim, trim_turn

__version__: str = _core.__version__
#: "release" or "debug": a debug build of the core is an order of magnitude slower.
build_profile: str = _core.build_profile

__all__ = [
    "__version__",
    "build_profile",
    "Config",
    "load_config",
    "ConfigError",
    "HelitowError",
    "SimulationError",
    "TrimError",
    "Result",
    "TowResult",
    "load_result",
    "SONAR_STATE_NAMES",
    "SM2_INPUT_NAMES",
    "cable_state_names",
    "sm2_state_names",
    "pack_sm2",
    "unpack_sm2",
    "StateLayout",
    "heli_layout",
    "sm2_layout",
    "coupled_layout",
    "InverseSimulator",
    "InverseResult",
    "InverseError",
    "inverse_simulate",
    "TowTrim",
    "trim_tow",
    "simulate_tow",
    "stable_step",
    "HELI_STATE_NAMES",
    "HELI_CONTROL_NAMES",
    "HeliTrim",
    "HeliResult",
    "trim_helicopter",
    "simulate_helicopter",
    "trim",
    "trim_turn",
    "TurnTrim",
    "run_campaign",
    "animate",
]


def trim(config: Config, speed: float, **kw) -> tuple[TowTrim, HeliTrim]:
    """The paper's order (seed §2.5): the SM2 tow trim at ``speed`` [m/s] first, then the
    helicopter trimmed with that constant tension at the suspension point. Returns
    (tow trim, helicopter trim); keywords go to :func:`trim_helicopter`."""
    tow = trim_tow(config, speed, heading=kw.get("heading", 0.0))
    return tow, trim_helicopter(config, speed, tow_force=tow.tension, **kw)
