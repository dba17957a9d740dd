"""Configuration: frozen dataclasses loaded from TOML (SI units), validated key by key.

``load_config()`` returns the packaged defaults (``helitow/data/default.toml``, every number
with its source); ``load_config(path)`` merges that file over the defaults. Tables merge
key by key; arrays of tables (``[[sonar.surface]]``) replace the default list as a whole.
Any unknown key, wrong type, non-finite or out-of-range value raises :class:`ConfigError`
naming the key.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import os
import sys
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .errors import ConfigError

__all__ = [
    "Environment",
    "Cable",
    "Surface",
    "Sonar",
    "Flight",
    "Simulation",
    "Winch",
    "Helicopter",
    "MainRotor",
    "TailRotor",
    "Airframe",
    "Inverse",
    "Limits",
    "Engines",
    "MissionLimits",
    "Config",
    "load_config",
    "default_config_text",
]


def _f(check: str | None = None, unit: str = "", doc: str = ""):
    return field(metadata={"check": check, "unit": unit, "doc": doc})


@dataclass(frozen=True)
class Environment:
    """Environment. gravity [m/s^2], air_density and water_density [kg/m^3],
    current and wind: uniform NED velocity of water and air [m/s], speed_of_sound [m/s];
    isa_deviation [K] and pressure_altitude [m] of the sea surface, for the engines' power
    available (the aerodynamics use air_density and speed_of_sound as given)."""

    gravity: float = _f(">0", "m/s^2")
    air_density: float = _f(">=0", "kg/m^3")
    water_density: float = _f(">=0", "kg/m^3")
    current: tuple[float, float, float] = _f("vec3", "m/s")
    wind: tuple[float, float, float] = _f("vec3", "m/s")
    speed_of_sound: float = _f(">0", "m/s")
    isa_deviation: float = _f("float", "K")
    pressure_altitude: float = _f("float", "m")


@dataclass(frozen=True)
class Cable:
    """Tow cable. length L0 [m] (unstretched), n_elements N (>= 2), diameter [m],
    mass_per_length [kg/m], axial_stiffness EA [N], damping_ratio zeta [-]
    (C_vd = zeta l0 sqrt(EA m')), drag_coefficient (normal) [-], drag_model
    ("ablow_schechter" or "normal"), air_drag (drag above the sea surface),
    breaking_strength [N] (the command line refuses a trim beyond it). N <= 1000: beyond,
    the stable RK4 step falls below 50 µs and a trim's Jacobian has millions of entries."""

    length: float = _f(">0", "m")
    n_elements: int = _f("int>=2<=1000")
    diameter: float = _f(">0", "m")
    mass_per_length: float = _f(">0", "kg/m")
    axial_stiffness: float = _f(">0", "N")
    damping_ratio: float = _f(">=0")
    drag_coefficient: float = _f(">=0")
    drag_model: str = _f("choice:ablow_schechter,normal")
    air_drag: bool = _f("bool")
    breaking_strength: float = _f(">0", "N")

    @property
    def l0(self) -> float:
        """Element rest length L0/N [m]."""
        return self.length / self.n_elements

    @property
    def damping(self) -> float:
        """Internal damping C_vd = zeta l0 sqrt(EA m') [N s]."""
        return self.damping_ratio * self.l0 * math.sqrt(self.axial_stiffness * self.mass_per_length)

    @property
    def omega_axial(self) -> float:
        """Highest axial natural frequency 2 (N/L0) sqrt(EA/m') [rad/s]."""
        return 2.0 / self.l0 * math.sqrt(self.axial_stiffness / self.mass_per_length)


@dataclass(frozen=True)
class Surface:
    """A lifting surface of the sonar: kind ("wing", "horizontal", "vertical"), centre of
    pressure position in body axes [m], area [m^2], aspect_ratio [-]."""

    name: str = _f("str")
    kind: str = _f("choice:wing,horizontal,vertical")
    position: tuple[float, float, float] = _f("vec3", "m")
    area: float = _f(">0", "m^2")
    aspect_ratio: float = _f(">0")


@dataclass(frozen=True)
class Sonar:
    """Towed body. mass [kg], inertia [kg m^2] (3x3 about the CG, body axes; the TOML may
    give the diagonal), length and diameter [m], volume [m^3], joint r_JL [m] body axes,
    wing_incidence [rad], coefficients [-], stall_angle and stall_blend [rad]."""

    mass: float = _f(">0", "kg")
    inertia: tuple[tuple[float, float, float], ...] = _f("inertia", "kg m^2")
    length: float = _f(">0", "m")
    diameter: float = _f(">0", "m")
    volume: float = _f(">=0", "m^3")
    joint: tuple[float, float, float] = _f("vec3", "m")
    wing_incidence: float = _f("angle", "rad")
    body_drag_coefficient: float = _f(">=0")
    surface_cd0: float = _f(">=0")
    lift_slope: float = _f(">=0", "1/rad")
    oswald: float = _f(">0")
    stall_angle: float = _f("angle>0", "rad")
    stall_blend: float = _f("angle>0", "rad")
    surface: tuple[Surface, ...] = _f("surfaces")


@dataclass(frozen=True)
class Flight:
    """Flight condition: speed [m/s], altitude of the suspension point above the sea
    surface [m], heading [rad] from north."""

    speed: float = _f(">=0", "m/s")
    altitude: float = _f(">0", "m")
    heading: float = _f("float", "rad")


@dataclass(frozen=True)
class Simulation:
    """Numerics: dt, the RK4 step of SM2 [s]."""

    dt: float = _f(">0", "s")


@dataclass(frozen=True)
class Winch:
    """The winch at the suspension point: max_rate of pay-out and haul-in [m/s],
    max_acceleration of the line speed [m/s^2], min_length and max_length of the
    unstretched cable [m] (the core allocates nodes for max_length)."""

    max_rate: float = _f(">0", "m/s")
    max_acceleration: float = _f(">0", "m/s^2")
    min_length: float = _f(">0", "m")
    max_length: float = _f(">0", "m")


@dataclass(frozen=True)
class MainRotor:
    """UH-60A main rotor (docs/physics-sm1.md §2-§4). Lengths [m], masses [kg], S_beta [kg m],
    I_beta [kg m^2], omega [rad/s], angles [rad]; root_cutout and tip_loss as fractions of
    R; hub_station (FS, WL, BL) [in]; tables are file names under ``helitow/data`` (or
    paths relative to the configuration file)."""

    radius: float = _f(">0", "m")
    omega: float = _f(">0", "rad/s")
    chord: float = _f(">0", "m")
    hinge_offset: float = _f(">=0", "m")
    root_cutout: float = _f(">=0")
    tip_loss: float = _f(">0")
    blade_mass: float = _f(">0", "kg")
    s_beta: float = _f(">0", "kg m")
    i_beta: float = _f(">0", "kg m^2")
    shaft_tilt: float = _f("angle", "rad")
    hub_station: tuple[float, float, float] = _f("vec3", "in")
    swashplate_phase: float = _f("angle", "rad")
    inflow_m11: float = _f(">0")
    induced_factor: float = _f(">0")
    profile_drag_increment: float = _f(">=0")
    quadrature: str = _f("choice:gauss,equal_area")
    n_stations: int = _f("int>=2<=100")
    twist_table: str = _f("str")
    airfoil_cl_table: str = _f("str")
    airfoil_cd_table: str = _f("str")
    airfoil_360_table: str = _f("str")


@dataclass(frozen=True)
class TailRotor:
    """UH-60A tail rotor (docs/physics-sm1.md §5; closed-form Bailey thrust, one inflow
    state). Angles [rad]; k_beta [rad/N]; hub_station (FS, WL, BL) [in]."""

    radius: float = _f(">0", "m")
    omega: float = _f(">0", "rad/s")
    solidity: float = _f(">0")
    lift_slope: float = _f(">0", "1/rad")
    tip_loss: float = _f(">0")
    twist: float = _f("angle", "rad")
    delta3: float = _f("angle", "rad")
    cant: float = _f("angle", "rad")
    hub_station: tuple[float, float, float] = _f("vec3", "in")
    cd0: float = _f("float")
    cd1: float = _f("float")
    cd2: float = _f("float")
    k_beta: float = _f(">=0", "rad/N")
    rigging_bias: float = _f("angle", "rad")
    blockage_hover: float = _f(">0")
    blockage_speed_kt: float = _f(">0", "kt")
    rotation_sign: float = _f("float")
    inflow_m: float = _f(">0")


@dataclass(frozen=True)
class Airframe:
    """UH-60A fuselage, stabilator and fin (docs/physics-sm1.md §6). Stations (FS, WL,
    BL) [in], areas [m^2]; stab_schedule: the GenHel incidence schedule, else the fixed
    stab_fixed_incidence [rad]; tables: folder of the tables under ``helitow/data``."""

    fuselage_ref_station: tuple[float, float, float] = _f("vec3", "in")
    stab_station: tuple[float, float, float] = _f("vec3", "in")
    stab_area: float = _f(">0", "m^2")
    fin_station: tuple[float, float, float] = _f("vec3", "in")
    fin_area: float = _f(">0", "m^2")
    hub_drag_area: float = _f(">=0", "m^2")
    stab_schedule: bool = _f("bool")
    stab_fixed_incidence: float = _f("angle", "rad")
    tables: str = _f("str")


@dataclass(frozen=True)
class Limits:
    """Control ranges and limits of the UH-60A (NASA CR-166309; docs/inverse.md §9): each range
    [min, max] [rad] — collective at the blade root, lateral cyclic A1s, longitudinal cyclic
    B1s (positive tilts the disc forward), tail-rotor collective at 0.75 R — and the
    transmission power limit [W]."""

    collective_root: tuple[float, float] = _f("pair", "rad")
    lateral_cyclic: tuple[float, float] = _f("pair", "rad")
    longitudinal_cyclic: tuple[float, float] = _f("pair", "rad")
    tail_rotor: tuple[float, float] = _f("pair", "rad")
    transmission_power: float = _f(">0", "W")


@dataclass(frozen=True)
class Engines:
    """Turboshaft engines: count, rated_power [W] of each at sea level ISA (the rating the
    planner allows, e.g. intermediate), temperature_lapse [1/K]: the fraction of that power
    lost per kelvin above ISA (a temperature-limited turboshaft); power available scales
    with the pressure ratio delta of the pressure altitude (docs/inverse.md §9)."""

    count: int = _f("int>=1")
    rated_power: float = _f(">0", "W")
    temperature_lapse: float = _f(">=0", "1/K")


@dataclass(frozen=True)
class Helicopter:
    """UH-60A (GenHel/Hilbert set): mass [kg] (whole aircraft, blades included),
    cg_station (FS, WL, BL) [in], inertia (Ixx, Iyy, Izz) [kg m^2] and ixz [kg m^2] of the
    fuselage, suspension_point r_JB body axes from the CG [m], collective_range: root
    collective at 0 % and 100 % stick [rad], and its rotors and airframe."""

    mass: float = _f(">0", "kg")
    cg_station: tuple[float, float, float] = _f("vec3", "in")
    inertia: tuple[float, float, float] = _f("vec3>0", "kg m^2")
    ixz: float = _f("float", "kg m^2")
    suspension_point: tuple[float, float, float] = _f("vec3", "m")
    collective_range: tuple[float, float] = _f("pair", "rad")
    main_rotor: MainRotor = _f("section:MainRotor")
    tail_rotor: TailRotor = _f("section:TailRotor")
    airframe: Airframe = _f("section:Airframe")
    limits: Limits = _f("section:Limits")
    engines: Engines = _f("section:Engines")


@dataclass(frozen=True)
class Inverse:
    """Inverse simulation (seed §3): step dt [s]; IS1 settling time settle_is1 [s] and
    tolerance tol_is1 [m]; IS2 settling time settle_is2 [s] and tolerance tol_is2 [m/s];
    guidance gain K_G [1/s]; attitude gains (k_phi, k_theta, k_psi) [rad/rad] (roll error to
    lateral cyclic, pitch to longitudinal cyclic, yaw to tail-rotor collective); position
    gains (k_x, k_y, k_h) [rad/m] (body-axis errors of the suspension point to longitudinal
    cyclic, lateral cyclic and collective); each loop can be switched off. is1_targets [s]:
    look-ahead times of IS1's sonar targets (multiples of dt, the largest settle_is1);
    is1_preview: IS1 runs settle_is2 ahead of IS2; is2_blend: fraction of the coupled
    rigid-body state blended into IS2's SM1 state per step; is2_ahead: IS2's next first
    residual flown ahead in a background thread (the flight that found the last controls
    continued by dt where it can be); is2_tension: IS2's load over settle_is2, "preview"
    (IS1's tension at each dt of it) or "held" (IS1's tension at t_k throughout);
    is1_ahead: the next rhgn step's warm-start prediction flown ahead in that thread (the
    same answers to the bit); is1_thread: IS1 in a thread of its own, up to is1_queue steps
    ahead of the step that takes them (not with the sonar guidance; the same answers to the
    bit);
    is2_steps_per_passage: RK4 steps of IS2's SM1 per blade passage 2π/(4Ω);
    feedback_substeps: the feedback is recomputed this many times per step. is1_method:
    "seed" (the seed's kinematic update, §3.2) or "rhgn" (receding-horizon Gauss-Newton,
    :mod:`helitow.is1`) with its horizon max(settle_is1, is1_horizon_factor L/V) capped at
    is1_horizon_max [s], is1_knots velocity knots, regularisation weights is1_smooth and
    is1_rate [s^2], Jacobian refresh is1_jac_every steps, finite-difference step is1_fd_step
    [m/s] and initial Levenberg-Marquardt damping is1_lm_damping; the sensitivity's SM2 with
    is1_jac_elements cable elements (0: cable.n_elements; else a divisor of it), IS1's SM2
    RK4 step at most is1_max_step [s] (0: simulation.dt; always below the stable step), and
    is1_threads rayon workers for the batched predictions (0: rayon's default,
    RAYON_NUM_THREADS or the cores); is1_integrator: the rhgn predictions' SM2 integrator,
    "rk4" (at the step above) or "imex" (ARS(2,3,2), helitow_core::imex) at the largest step
    dividing dt below is1_imex_step [s] and is1_imex_travel / V [s] (V the maneuver's top
    speed: the explicit part's stability limit falls with speed). depth_control: what tracks
    the maneuver's depth profile ("none": the wing fixed at its trim incidence; "wing": the
    sonar's wing incidence; "winch": the pay-out rate of the winch; "altitude": the
    helicopter's climb rate),
    IS1's third knot channel, its depth residual weighted by is1_depth_weight."""

    dt: float = _f(">0", "s")
    settle_is1: float = _f(">0", "s")
    tol_is1: float = _f(">0", "m")
    turning_plan: bool = _f("bool")
    is1_targets: tuple[float, ...] = _f("list>0", "s")
    is1_preview: bool = _f("bool")
    max_iter_is1: int = _f("int>=1<=10000")
    settle_is2: float = _f(">0", "s")
    tol_is2: float = _f(">0", "m/s")
    max_iter_is2: int = _f("int>=1<=10000")
    is2_steps_per_passage: int = _f("int>=1<=1000")
    is2_blend: float = _f("[0,1]")
    is2_ahead: bool = _f("bool")
    is2_tension: str = _f("choice:preview,held")
    is1_ahead: bool = _f("bool")
    is1_thread: bool = _f("bool")
    is1_queue: int = _f("int>=1<=1000")
    guidance: bool = _f("bool")
    guidance_gain: float = _f(">=0", "1/s")
    sonar_guidance_gain: float = _f(">=0", "1/s")
    attitude_feedback: bool = _f("bool")
    attitude_gains: tuple[float, float, float] = _f("vec3", "rad/rad")
    position_feedback: bool = _f("bool")
    position_gains: tuple[float, float, float] = _f("vec3", "rad/m")
    feedback_substeps: int = _f("int>=1<=1000")
    # IS1 method (helitow.is1): "seed" (the kinematic fixed point of §3.2) or "rhgn"
    # (receding-horizon Gauss-Newton), with the rhgn settings
    is1_method: str = _f("choice:seed,rhgn")
    is1_horizon_factor: float = _f(">=0")
    is1_horizon_max: float = _f(">0", "s")
    is1_knots: int = _f("int>=1<=100")
    is1_smooth: float = _f(">=0", "s^2")
    is1_rate: float = _f(">=0", "s^2")
    is1_jac_every: int = _f("int>=1<=10000")
    is1_fd_step: float = _f(">0", "m/s")
    is1_lm_damping: float = _f(">0")
    is1_jac_elements: int = _f("int>=0<=1000")
    is1_max_step: float = _f(">=0", "s")
    is1_threads: int = _f("int>=0<=1024")
    is1_integrator: str = _f("choice:rk4,imex")
    is1_imex_step: float = _f(">0", "s")
    is1_imex_travel: float = _f(">0", "m")
    # depth control (docs/depth-control.md): "none" (the wing fixed at its trim incidence,
    # the depth an outcome), "wing", "winch" or "altitude" (IS1's third pseudo-control)
    depth_control: str = _f("choice:none,wing,winch,altitude")
    is1_depth_weight: float = _f(">0")

    @property
    def sonar_guidance_on(self) -> bool:
        """Whether IS1's targets are corrected by the coupled sonar's error (``guidance``
        with ``sonar_guidance_gain`` > 0): only then does IS1 depend on the coupled model."""
        return self.guidance and self.sonar_guidance_gain > 0.0


@dataclass(frozen=True)
class MissionLimits:
    """The limits a planner checks on an inverse simulation (``helitow.verdict``), each
    exceeded one a violation: control_rate (collective, lateral, longitudinal, tail rotor)
    [rad/s]; bank_max [rad]; pitch_range [rad]; load_factor (min, max) [g]; angular_rate_max
    (p, q, r) [rad/s]; cable_safety_factor (tension <= breaking_strength / factor);
    hook_height_min [m] above the sea; sonar_depth (min, max) [m]; sonar_pitch_max and
    sonar_roll_max [rad]; tracking_horizontal and tracking_depth [m] (the mission's
    tolerances on the sonar's path). one_engine_inoperative: the power required must also
    stay below one engine's power available (the margin to recover the load after an
    engine failure). disabled: names of limits switched off. never_exceed_speed [m/s]: the
    helicopter's Vne; the command line refuses speeds above it, and so does the loader for
    flight.speed. The depth actuators (``[inverse] depth_control``): wing_incidence (min,
    max) [rad] and wing_rate_max [rad/s] of the sonar's wing; climb_rate_max [m/s] and
    hook_height_max [m] of the helicopter (the winch's are in ``[winch]``)."""

    control_rate: tuple[float, float, float, float] = _f("vec4>0", "rad/s")
    bank_max: float = _f("angle>0", "rad")
    pitch_range: tuple[float, float] = _f("pair", "rad")
    load_factor: tuple[float, float] = _f("pair", "g")
    angular_rate_max: tuple[float, float, float] = _f("vec3>0", "rad/s")
    cable_safety_factor: float = _f(">0")
    hook_height_min: float = _f(">=0", "m")
    sonar_depth: tuple[float, float] = _f("pair", "m")
    sonar_pitch_max: float = _f("angle>0", "rad")
    sonar_roll_max: float = _f("angle>0", "rad")
    tracking_horizontal: float = _f(">0", "m")
    tracking_depth: float = _f(">0", "m")
    one_engine_inoperative: bool = _f("bool")
    disabled: tuple[str, ...] = _f("strlist")
    never_exceed_speed: float = _f(">0", "m/s")
    wing_incidence: tuple[float, float] = _f("pair", "rad")
    wing_rate_max: float = _f(">0", "rad/s")
    climb_rate_max: float = _f(">0", "m/s")
    hook_height_max: float = _f(">0", "m")


_SUBSECTIONS = {"MainRotor": MainRotor, "TailRotor": TailRotor, "Airframe": Airframe,
                "Limits": Limits, "Engines": Engines}

_SECTIONS = {
    "environment": Environment,
    "cable": Cable,
    "sonar": Sonar,
    "flight": Flight,
    "simulation": Simulation,
    "winch": Winch,
    "helicopter": Helicopter,
    "inverse": Inverse,
    "limits": MissionLimits,
}


@dataclass(frozen=True)
class Config:
    """The whole configuration. ``source`` is the user file merged over the defaults
    (None for the defaults alone)."""

    environment: Environment
    cable: Cable
    sonar: Sonar
    flight: Flight
    simulation: Simulation
    winch: Winch
    helicopter: Helicopter
    inverse: Inverse
    limits: MissionLimits
    source: str | None = None

    @classmethod
    def from_dict(cls, raw: dict[str, Any], source: str | None = None) -> Config:
        """A configuration from a nested dict (``to_dict``'s form), validated."""
        return _build(raw, source)

    def to_dict(self) -> dict[str, Any]:
        """Nested plain dict (TOML-shaped) of every parameter."""
        out: dict[str, Any] = {}
        for name in _SECTIONS:
            out[name] = _plain(getattr(self, name))
        return out

    def replace(self, **sections: dict[str, Any]) -> Config:
        """A copy with some keys changed and validated, e.g.
        ``cfg.replace(cable={"n_elements": 24}, flight={"speed": 5.0})``."""
        raw = self.to_dict()
        for sec, values in sections.items():
            if sec not in _SECTIONS:
                raise ConfigError(f"unknown section '{sec}'" + _suggest(sec, _SECTIONS))
            if not isinstance(values, dict):
                raise ConfigError(f"{sec}: expected a table of keys")
            raw[sec] = _merge(raw[sec], values, sec)
        return _build(raw, self.source)

    def core_json(self) -> str:
        """The sections the Rust core reads (environment, cable, sonar, helicopter, winch) as
        JSON, in ``to_dict``'s form: the schema of ``rust/core/src/config.rs``, which
        rejects a missing or an unknown key."""
        d = self.to_dict()
        return json.dumps({name: d[name] for name in CORE_SECTIONS})


#: The sections of :class:`Config` the Rust core's schema mirrors.
CORE_SECTIONS = ("environment", "cable", "sonar", "helicopter", "winch")


def _plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple):
        return [_plain(v) for v in obj]
    return obj


def _suggest(key: str, options) -> str:
    close = difflib.get_close_matches(key, list(options), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _merge(base: dict, over: dict, where: str) -> dict:
    out = dict(base)
    for k, v in over.items():
        path = f"{where}.{k}" if where else k
        if k not in base:
            raise ConfigError(f"unknown key {path!r}" + _suggest(k, base))
        if isinstance(base[k], dict) and isinstance(v, dict):
            out[k] = _merge(base[k], v, path)
        else:
            out[k] = v
    return out


def _number(key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(f"{key}: expected a number, got {type(v).__name__} {v!r}")
    try:
        x = float(v)
    except OverflowError:  # an integer beyond the float range (TOML allows any length)
        raise ConfigError(f"{key}: must be finite, got an integer beyond the float "
                          "range") from None
    if not math.isfinite(x):
        raise ConfigError(f"{key}: must be finite, got {v!r}")
    return x


def _vec3(key: str, v: Any) -> tuple[float, float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 3:
        raise ConfigError(f"{key}: expected a list of 3 numbers, got {v!r}")
    return tuple(_number(f"{key}[{i}]", x) for i, x in enumerate(v))  # type: ignore[return-value]


def _check_value(key: str, check: str, v: Any) -> Any:
    if check == "bool":
        if not isinstance(v, bool):
            raise ConfigError(f"{key}: expected true or false, got {v!r}")
        return v
    if check == "str":
        if not isinstance(v, str) or not v:
            raise ConfigError(f"{key}: expected a non-empty string, got {v!r}")
        return v
    if check.startswith("choice:"):
        options = check[len("choice:") :].split(",")
        if v not in options:
            raise ConfigError(f"{key}: must be one of {', '.join(options)}; got {v!r}")
        return v
    if check.startswith("int"):
        if isinstance(v, bool) or not isinstance(v, int):
            raise ConfigError(f"{key}: expected an integer, got {type(v).__name__} {v!r}")
        lo, _, hi = check[len("int>="):].partition("<=")
        if v < int(lo):
            raise ConfigError(f"{key}: must be >= {lo}, got {v}")
        if hi and v > int(hi):  # a guard against runs that cannot end, not physics
            raise ConfigError(f"{key}: must be <= {hi}, got {v}")
        return v
    if check.startswith("vec3"):
        vec = _vec3(key, v)
        if check == "vec3>0" and any(x <= 0 for x in vec):
            raise ConfigError(f"{key}: every component must be > 0, got {list(vec)}")
        return vec
    if check == "vec4>0":
        if not isinstance(v, (list, tuple)) or len(v) != 4:
            raise ConfigError(f"{key}: expected a list of 4 numbers, got {v!r}")
        vals4 = tuple(_number(f"{key}[{i}]", x) for i, x in enumerate(v))
        if any(not x > 0 for x in vals4):
            raise ConfigError(f"{key}: every entry must be > 0, got {list(vals4)}")
        return vals4
    if check == "strlist":
        if not isinstance(v, (list, tuple)) or not all(isinstance(x, str) for x in v):
            raise ConfigError(f"{key}: expected a list of names, got {v!r}")
        return tuple(v)
    if check == "list>0":
        if not isinstance(v, (list, tuple)) or not v:
            raise ConfigError(f"{key}: expected a non-empty list of numbers, got {v!r}")
        vals = tuple(_number(f"{key}[{i}]", x) for i, x in enumerate(v))
        if any(not x > 0 for x in vals):
            raise ConfigError(f"{key}: every entry must be > 0, got {list(vals)}")
        return vals
    if check == "inertia":
        return _inertia(key, v)
    x = _number(key, v)
    if check == ">0" and not x > 0:
        raise ConfigError(f"{key}: must be > 0, got {v!r}")
    if check == "[0,1]" and not 0 <= x <= 1:
        raise ConfigError(f"{key}: must be in [0, 1], got {v!r}")
    if check == ">=0" and not x >= 0:
        raise ConfigError(f"{key}: must be >= 0, got {v!r}")
    if check == "angle" and not abs(x) <= math.pi / 2:
        raise ConfigError(f"{key}: must be an angle in radians within +-pi/2, got {v!r}")
    if check == "angle>0" and not 0 < x < math.pi / 2:
        raise ConfigError(f"{key}: must be an angle in radians in (0, pi/2), got {v!r}")
    return x


def _inertia(key: str, v: Any) -> tuple[tuple[float, float, float], ...]:
    if isinstance(v, (list, tuple)) and len(v) == 3 and all(
        not isinstance(r, (list, tuple)) for r in v
    ):
        d = _vec3(key, v)
        m: tuple[tuple[float, float, float], ...] = (
            (d[0], 0.0, 0.0), (0.0, d[1], 0.0), (0.0, 0.0, d[2]))
    elif isinstance(v, (list, tuple)) and len(v) == 3:
        m = tuple(_vec3(f"{key}[{i}]", r) for i, r in enumerate(v))
    else:
        raise ConfigError(f"{key}: expected 3 diagonal values or a 3x3 matrix, got {v!r}")
    for i in range(3):
        for j in range(3):
            if abs(m[i][j] - m[j][i]) > 1e-9 * (1 + abs(m[i][j])):
                raise ConfigError(f"{key}: must be symmetric")
    # positive definite (Sylvester)
    a = m
    d1 = a[0][0]
    d2 = a[0][0] * a[1][1] - a[0][1] * a[1][0]
    d3 = (
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    )
    if not (d1 > 0 and d2 > 0 and d3 > 0):
        raise ConfigError(f"{key}: must be positive definite, got {v!r}")
    return m


def _build_section(cls: Any, raw: Any, where: str) -> Any:
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: expected a table, got {raw!r}")
    names = {f.name for f in dataclasses.fields(cls)}
    for k in raw:
        if k not in names:
            raise ConfigError(f"unknown key {where + '.' + k!r}" + _suggest(k, names))
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        key = f"{where}.{f.name}"
        if f.name not in raw:
            raise ConfigError(f"{key}: missing")
        check = f.metadata["check"]
        if check == "surfaces":
            lst = raw[f.name]
            if not isinstance(lst, list) or not lst:
                raise ConfigError(f"{key}: expected a non-empty array of [[{key}]] tables")
            values[f.name] = tuple(
                _build_section(Surface, s, f"{key}[{i}]") for i, s in enumerate(lst)
            )
        elif check == "float":
            values[f.name] = _number(key, raw[f.name])
        elif check.startswith("section:"):
            values[f.name] = _build_section(_SUBSECTIONS[check[len("section:"):]],
                                            raw[f.name], key)
        elif check == "pair":
            v = raw[f.name]
            if not isinstance(v, (list, tuple)) or len(v) != 2:
                raise ConfigError(f"{key}: expected a list of 2 numbers, got {v!r}")
            lo, hi = _number(f"{key}[0]", v[0]), _number(f"{key}[1]", v[1])
            if lo > hi:  # every pair is a range
                raise ConfigError(f"{key}: expected a range [min, max] with min <= max, "
                                  f"got {[lo, hi]}")
            values[f.name] = (lo, hi)
        else:
            values[f.name] = _check_value(key, check, raw[f.name])
    return cls(**values)


def _build(raw: dict, source: str | None) -> Config:
    for k in raw:
        if k not in _SECTIONS:
            raise ConfigError(f"unknown section {k!r}" + _suggest(k, _SECTIONS))
    sections = {name: _build_section(cls, raw.get(name), name) for name, cls in _SECTIONS.items()}
    cfg = Config(**sections, source=source)
    if cfg.sonar.stall_angle + cfg.sonar.stall_blend >= math.pi / 2:
        raise ConfigError("sonar.stall_angle + sonar.stall_blend: must stay below pi/2")
    _check_products(cfg)
    h = cfg.environment.pressure_altitude
    if not -1000.0 <= h <= 11000.0:  # the power available uses the ISA troposphere's p(h)
        raise ConfigError(f"environment.pressure_altitude: must be within the ISA "
                          f"troposphere, -1000 ... 11000 m, got {h:g}")
    vne = cfg.limits.never_exceed_speed
    if cfg.flight.speed > vne:
        raise ConfigError(f"flight.speed: {cfg.flight.speed:g} m/s is above the never-exceed "
                          f"speed limits.never_exceed_speed = {vne:g} m/s")
    if cfg.winch.min_length > cfg.winch.max_length:
        raise ConfigError("winch.min_length: must not exceed winch.max_length, got "
                          f"{cfg.winch.min_length:g} > {cfg.winch.max_length:g} m")
    c = cfg.cable
    derived = (c.l0, c.damping, c.omega_axial) if c.l0 > 0 else (c.l0,)
    if not (c.l0 > 0 and all(math.isfinite(x) for x in derived) and c.omega_axial > 0):
        raise ConfigError("cable.length, cable.n_elements, cable.axial_stiffness, "
                          "cable.mass_per_length, cable.damping_ratio: the element length "
                          "l0, damping C_vd and "
                          "axial frequency omega_n derived from them must be finite and "
                          f"> 0, got {', '.join(f'{x!r}' for x in derived)}")
    return cfg


def _check_products(cfg: Config) -> None:
    """Refuse values that are finite one by one but whose products, which the core forms
    (drag per node, weight, buoyancy), overflow."""
    e, c, s, h = cfg.environment, cfg.cable, cfg.sonar, cfg.helicopter
    l0 = c.length / c.n_elements
    products = {
        "environment.water_density, cable.drag_coefficient, cable.diameter, cable.length":
            (e.water_density, c.drag_coefficient, c.diameter, l0),
        "environment.air_density, cable.drag_coefficient, cable.diameter, cable.length":
            (e.air_density, c.drag_coefficient, c.diameter, l0),
        "environment.gravity, cable.mass_per_length, cable.length":
            (e.gravity, c.mass_per_length, c.length),
        "environment.water_density, environment.gravity, sonar.volume":
            (e.water_density, e.gravity, s.volume),
        "environment.water_density, sonar.body_drag_coefficient, sonar.length, "
        "sonar.diameter": (e.water_density, s.body_drag_coefficient, s.length, s.diameter),
        "environment.gravity, sonar.mass": (e.gravity, s.mass),
        "environment.gravity, helicopter.mass": (e.gravity, h.mass),
    }
    for keys, factors in products.items():
        if not math.isfinite(math.prod(factors) * 1e3):  # 1e3: room for the core's sums
            shown = " * ".join(f"{x:g}" for x in factors)
            raise ConfigError(f"{keys}: their product overflows ({shown})")


def default_config_text() -> str:
    """The packaged default TOML, with its sources, as text."""
    return resources.files("helitow").joinpath("data/default.toml").read_text(encoding="utf-8")


def _parse(text: str, where: str) -> dict:
    try:
        return tomllib.loads(text)
    except ValueError as e:  # TOMLDecodeError, or an integer of more than 4300 digits
        raise ConfigError(f"{where}: invalid TOML: {e}") from None


def load_config(path: str | os.PathLike[str] | None = None) -> Config:
    """Load the packaged default configuration, or the TOML file at ``path`` merged over it.

    Raises :class:`ConfigError` naming the key for any unknown key, wrong type, non-finite
    or out-of-range value.
    """
    raw = _parse(default_config_text(), "default configuration")
    source = None
    if path is not None:
        source = os.fspath(path)
        try:
            with open(source, "rb") as fh:
                blob = fh.read()
        except OSError as e:
            raise ConfigError(f"cannot read configuration file {source}: {e.strerror}") from None
        try:
            text = blob.decode("utf-8")
        except UnicodeDecodeError as e:
            raise ConfigError(f"{source}: invalid TOML: not UTF-8 ({e.reason} at byte "
                              f"{e.start})") from None
        user = _parse(text, source)
        for sec, values in user.items():
            if sec not in raw:
                raise ConfigError(f"unknown section {sec!r} in {source}" + _suggest(sec, raw))
            if not isinstance(values, dict):
                raise ConfigError(f"{sec}: expected a table in {source}")
            raw[sec] = _merge(raw[sec], values, sec)
    return _build(raw, source)
