"""Campaigns: feasibility envelopes and turbulence Monte Carlo of the inverse simulation on
Dask (``dask.distributed``): a local cluster by default, a running cluster by address.

A campaign is a maneuver, configuration overrides and a ``[grid]`` whose keys are axes; the
product of the axes is the set of cases, one inverse simulation each, one Dask task each::

    name = "turn90 envelope"          # optional label
    maneuver = "turn90"               # teardrop, turn90, turn180, lawnmower, or a file.toml
    duration = 30.0                   # optional: fly only the first 30 s of each case
    turbulence = "none"               # optional default of every case (an axis overrides)
    seed = 0                          # optional default seed
    config_file = "my.toml"           # optional configuration file (relative to this file)

    [maneuver_parameters]             # optional: fixed parameters of the maneuver
    straight = 10.0

    [config]                          # optional: configuration overrides, as in a config file
    limits.one_engine_inoperative = true

    [grid]
    speed = [8.0, 10.0, 12.0]         # maneuver parameters: speed, radius, angle_deg, depth,
    radius = [150.0, 200.0, 300.0]    #   cable_length (and any keyword of the builtin)
    "environment.isa_deviation" = [0.0, 20.0]  # dotted configuration keys
    turbulence = ["moderate"]         # none, light, moderate, severe
    seeds = 20                        # seeds 0 .. 19 (or seed = [list])

``maneuver`` may also be a table: ``{builtin = "turn90", straight = 10.0}``,
``{file = "survey.toml"}`` or a whole maneuver (``speed``, ``[[maneuver.segment]]``, ...).
For a maneuver file or table, ``radius`` sets every turn's radius and ``angle_deg`` every
turn's angle (its sign kept); ``speed``, ``depth``, ``altitude``, ``cable_length`` replace
the maneuver's. For ``turn90``/``turn180``, ``angle_deg`` sets the turn's angle.

Each finished case is stored at once (atomically) as ``DIR/cases/<key>.json``, the key a
hash of the case's full configuration, maneuver, turbulence, seed and duration and of the
package version, so a rerun skips it; a case that raises, or whose worker dies, is stored
as ``unresolved`` with the error (a worker death is retried by the next run). The outputs:
``cases.parquet`` and ``cases.csv`` (one row per case), ``statistics.csv`` (per grid point
over the seeds), ``envelope.png`` and ``campaign.json``.

Floor: on top of the package (config, maneuvers, inverse, results); nothing imports it
but the package's ``__init__`` and the command line. Dask, pandas and matplotlib are
imported only when a campaign runs.
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import itertools
import json
import logging
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import helitow._core as _core

from . import maneuvers as _maneuvers
from .config import Config, load_config
from .config import _parse as _parse_toml
from .errors import ConfigError, HelitowError
from .maneuvers import Maneuver, Turn
from .results import atomic_write

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["run_campaign", "load_campaign", "Campaign", "Case", "CampaignError",
           "run_case", "statistics_table", "add_campaign_parser", "cmd_campaign",
           "BUILTIN_MANEUVERS", "MANEUVER_AXES", "RESULT_COLUMNS", "TURBULENCE_LEVELS"]

BUILTIN_MANEUVERS = ("teardrop", "turn90", "turn180", "lawnmower")
#: The maneuver parameters every maneuver kind understands as axes (builtins also take
#: every keyword of their factory, e.g. ``straight`` or ``legs``).
MANEUVER_AXES = ("speed", "radius", "angle_deg", "depth", "cable_length")
TURBULENCE_LEVELS = ("none", "light", "moderate", "severe")
_TOP_KEYS = ("name", "maneuver", "maneuver_parameters", "config", "config_file", "duration",
             "turbulence", "seed", "grid")
_FILE_PARAMS = ("speed", "radius", "angle_deg", "depth", "cable_length", "altitude")

#: Columns of ``cases.csv`` after the axes: from ``InverseResult.summary()``, plus
#: ``violations`` (the exceeded limits, comma-separated), ``message``, ``error`` (a case
#: that raised, or whose worker died) and ``case`` (the key of ``cases/<key>.json``).
RESULT_COLUMNS = (
    "verdict", "limiting_factor", "sonar_error_rms_m", "sonar_error_max_m",
    "sonar_depth_error_rms_m", "sonar_depth_error_max_m", "peak_power_kw", "power_margin_kw",
    "power_available_margin_kw", "oei_power_margin_kw", "peak_tension_n", "roll_max_deg",
    "t_end_s", "wall_s", "violations", "message", "error", "case",
)
_NUMERIC = ("sonar_error_rms_m", "sonar_error_max_m", "sonar_depth_error_rms_m",
            "sonar_depth_error_max_m", "peak_power_kw", "power_margin_kw",
            "power_available_margin_kw", "oei_power_margin_kw", "peak_tension_n",
            "roll_max_deg", "t_end_s", "wall_s")
#: Errors summarised in ``statistics.csv`` (P50, P95, max over the completed seeds).
ERROR_COLUMNS = ("sonar_error_max_m", "sonar_error_rms_m", "sonar_depth_error_max_m",
                 "sonar_depth_error_rms_m")
#: Margins summarised in ``statistics.csv`` (their minimum over the completed seeds).
MARGIN_COLUMNS = ("power_margin_kw", "power_available_margin_kw", "oei_power_margin_kw")
_RESULT_FILES = ("cases.parquet", "cases.csv", "statistics.csv", "envelope.png",
                 "campaign.json")


class CampaignError(HelitowError):
    """A campaign that cannot run (e.g. an unreachable scheduler)."""


# --------------------------------------------------------------------------- definition

@dataclass(frozen=True)
class Case:
    """One inverse simulation of a campaign: its ``axes`` values, and what it runs."""

    key: str
    axes: dict[str, Any]
    config: Config
    maneuver: Maneuver
    turbulence: str
    seed: int
    duration: float | None


@dataclass(frozen=True)
class Campaign:
    """A parsed, validated campaign: ``axes`` (name, values) in order, and its cases."""

    name: str
    source: str
    maneuver: str
    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    cases: tuple[Case, ...]
    definition: dict[str, Any]

    @property
    def axis_names(self) -> tuple[str, ...]:
        return tuple(a for a, _ in self.axes)


def _canonical(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    return obj  # json keeps 10 and 10.0 apart, as the run does


def case_key(config: Config, maneuver: Maneuver, turbulence: str, seed: int,
             duration: float | None) -> str:
    """The key of a case: a hash of everything it runs and of the package version."""
    blob = json.dumps(_canonical({
        "helitow": _core.__version__, "config": config.to_dict(),
        "maneuver": maneuver.to_dict(), "turbulence": turbulence, "seed": seed,
        "duration": duration}), sort_keys=True, allow_nan=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, name + "."))
        else:
            out[name] = v
    return out


def _nest(flat: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in flat.items():
        node = out
        parts = k.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = v
    return out


def _suggest(key: str, options) -> str:
    import difflib

    close = difflib.get_close_matches(key, list(options), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


class _ManeuverSpec:
    """How to build a case's maneuver from its parameters."""

    def __init__(self, raw: Any, fixed: dict[str, Any], base_dir: str):
        self.kind: str
        self.base: Maneuver | None = None
        self.fixed = dict(fixed)
        if isinstance(raw, str):
            raw = {"builtin": raw} if raw in BUILTIN_MANEUVERS or not raw.endswith(
                ".toml") else {"file": raw}
        if not isinstance(raw, dict):
            raise ConfigError(f"maneuver: expected a builtin name ({', '.join(BUILTIN_MANEUVERS)})"
                              f", a maneuver file or a table, got {raw!r}")
        raw = dict(raw)
        if "builtin" in raw:
            name = raw.pop("builtin")
            if name not in BUILTIN_MANEUVERS:
                raise ConfigError(f"maneuver: unknown builtin {name!r}; the builtins are "
                                  f"{', '.join(BUILTIN_MANEUVERS)}"
                                  + _suggest(str(name), BUILTIN_MANEUVERS))
            self.kind, self.label = "builtin", name
            self.fixed.update(raw)
        elif "file" in raw:
            path = raw.pop("file")
            if not isinstance(path, str):
                raise ConfigError(f"maneuver.file: expected a path, got {path!r}")
            full = path if os.path.isabs(path) else os.path.join(base_dir, path)
            self.kind, self.label = "file", path
            self.base = _maneuvers.load_maneuver(full)
            self.fixed.update(raw)
        else:
            self.kind, self.label = "file", str(raw.get("name", "maneuver"))
            self.base = Maneuver.from_dict(raw, where="maneuver")
        self.params = self._params()
        for k in self.fixed:
            self._check_param(k, "maneuver_parameters")

    def _params(self) -> tuple[str, ...]:
        if self.kind == "builtin":
            sig = inspect.signature(getattr(_maneuvers, self.label))
            names = [p for p in sig.parameters if p not in ("start",)]
            if self.label in ("turn90", "turn180"):
                names.append("angle_deg")
            return tuple(names)
        return _FILE_PARAMS

    def _check_param(self, key: str, where: str) -> None:
        if key not in self.params:
            raise ConfigError(f"{where}.{key}: not a parameter of the maneuver "
                              f"'{self.label}'; its parameters are {', '.join(self.params)}"
                              + _suggest(key, self.params))

    def build(self, params: dict[str, Any]) -> Maneuver:
        kw = {**self.fixed, **params}
        if self.kind == "builtin":
            angle = kw.pop("angle_deg", None)
            m = getattr(_maneuvers, self.label)(**kw)
            return _with_turns(m, None, angle)
        assert self.base is not None
        radius, angle = kw.pop("radius", None), kw.pop("angle_deg", None)
        m = dataclasses.replace(self.base, **kw) if kw else self.base
        return _with_turns(m, radius, angle)


def _with_turns(m: Maneuver, radius: float | None, angle_deg: float | None) -> Maneuver:
    """``m`` with every turn's radius and/or angle (sign kept) replaced."""
    if radius is None and angle_deg is None:
        return m
    segs = []
    for s in m.segments:
        if isinstance(s, Turn):
            assert s.radius is not None and s.angle is not None
            r = s.radius if radius is None else radius
            a = (math.degrees(s.angle) if angle_deg is None
                 else math.copysign(float(angle_deg), s.angle))
            s = dataclasses.replace(s, radius=r, angle=math.radians(a))
        segs.append(s)
    return dataclasses.replace(m, segments=tuple(segs))


def _read_toml(path: str) -> dict[str, Any]:
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"cannot read campaign file {path}: "
                          f"{getattr(e, 'strerror', None) or e}") from None
    return _parse_toml(text, path)


def _axis_values(name: str, values: Any) -> tuple[Any, ...]:
    if not isinstance(values, list):
        raise ConfigError(f"grid.{name}: expected a list of values, got {values!r} (fixed "
                          "values go in [maneuver_parameters] or [config])")
    if not values:
        raise ConfigError(f"grid.{name}: empty list")
    for v in values:
        if isinstance(v, (dict, list)):
            raise ConfigError(f"grid.{name}: expected scalar values, got {v!r}")
        if isinstance(v, float) and not math.isfinite(v):
            raise ConfigError(f"grid.{name}: must be finite, got {v!r}")
    seen: list[Any] = []
    for v in values:
        if v in seen:
            raise ConfigError(f"grid.{name}: duplicate value {v!r}")
        seen.append(v)
    return tuple(values)


def _check_seed(where: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise ConfigError(f"{where}: a seed must be an integer >= 0, got {v!r}")
    return v


def _check_turbulence(where: str, v: Any) -> str:
    if v not in TURBULENCE_LEVELS:
        raise ConfigError(f"{where}: must be one of {', '.join(TURBULENCE_LEVELS)}, got {v!r}"
                          + _suggest(str(v), TURBULENCE_LEVELS))
    return str(v)


def load_campaign(path_or_dict: str | os.PathLike[str] | dict[str, Any], *,
                  config: str | os.PathLike[str] | None = None) -> Campaign:
    """Parse and validate a campaign (a TOML file or the same as a dict) and build every
    case. ``config``: a configuration file under the campaign's ``config_file`` and
    ``[config]``. Every problem raises :class:`ConfigError` naming the key."""
    if isinstance(path_or_dict, dict):
        raw, source, base_dir = dict(path_or_dict), "campaign", os.getcwd()
    else:
        source = os.fspath(path_or_dict)
        raw = _read_toml(source)
        base_dir = os.path.dirname(os.path.abspath(source))
    try:
        return _load(raw, source, base_dir, config)
    except ConfigError as e:
        raise ConfigError(f"{source}: {e}") from None


def _load(raw: dict[str, Any], source: str, base_dir: str,
          config_path: str | os.PathLike[str] | None) -> Campaign:
    for k in raw:
        if k not in _TOP_KEYS:
            raise ConfigError(f"unknown key '{k}'" + _suggest(str(k), _TOP_KEYS))
    if "maneuver" not in raw:
        raise ConfigError("maneuver: missing (a builtin: " + ", ".join(BUILTIN_MANEUVERS)
                          + ", or a maneuver file)")
    fixed = raw.get("maneuver_parameters", {})
    if not isinstance(fixed, dict):
        raise ConfigError("maneuver_parameters: expected a table")
    spec = _ManeuverSpec(raw["maneuver"], fixed, base_dir)
    # the configuration: --config, then config_file, then [config]
    cfg = load_config(config_path)
    if "config_file" in raw:
        cf = raw["config_file"]
        if not isinstance(cf, str):
            raise ConfigError(f"config_file: expected a path, got {cf!r}")
        if config_path is not None:
            raise ConfigError("config_file: give the configuration file in the campaign or "
                              "with --config, not both")
        cfg = load_config(cf if os.path.isabs(cf) else os.path.join(base_dir, cf))
    overrides = raw.get("config", {})
    if not isinstance(overrides, dict):
        raise ConfigError("config: expected a table of configuration overrides")
    if overrides:
        try:
            cfg = cfg.replace(**_nest(_flatten(overrides)))
        except ConfigError as e:
            raise ConfigError(f"config: {e}") from None
    duration = raw.get("duration")
    if duration is not None:
        if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not (
                math.isfinite(duration) and duration > 0):
            raise ConfigError(f"duration: must be a number > 0 [s], got {duration!r}")
        duration = float(duration)
    turbulence = _check_turbulence("turbulence", raw.get("turbulence", "none"))
    seed0 = _check_seed("seed", raw.get("seed", 0))
    # the grid
    grid = raw.get("grid")
    if grid is None or (isinstance(grid, dict) and not grid):
        raise ConfigError("grid: empty: give at least one axis, e.g. speed = [8.0, 10.0]")
    if not isinstance(grid, dict):
        raise ConfigError("grid: expected a table of axes")
    grid = _flatten(grid)
    axes: list[tuple[str, tuple[Any, ...]]] = []
    if "seed" in grid and "seeds" in grid:
        raise ConfigError("grid.seeds: give seed = [list] or seeds = K, not both")
    if "seed" in raw and ("seed" in grid or "seeds" in grid):
        raise ConfigError("seed: given both as a fixed value and as a grid axis")
    if "turbulence" in raw and "turbulence" in grid:
        raise ConfigError("turbulence: given both as a fixed value and as a grid axis")
    for name, values in grid.items():
        if name == "seeds":
            k = values
            if isinstance(k, bool) or not isinstance(k, int) or k < 1:
                raise ConfigError(f"grid.seeds: expected an integer >= 1, got {k!r}")
            axes.append(("seed", tuple(range(k))))
            continue
        vals = _axis_values(name, values)
        if name == "seed":
            vals = tuple(_check_seed("grid.seed", v) for v in vals)
        elif name == "turbulence":
            vals = tuple(_check_turbulence("grid.turbulence", v) for v in vals)
        elif "." in name:
            for v in vals:  # each value alone, so the message names it
                try:
                    cfg.replace(**_nest({name: v}))
                except ConfigError as e:
                    raise ConfigError(f"grid.{name} = {v!r}: {e}") from None
        elif name in spec.params:
            if name in spec.fixed:
                raise ConfigError(f"grid.{name}: also fixed in maneuver_parameters")
            for v in vals:
                try:
                    spec.build({name: v})
                except (ConfigError, TypeError, ValueError) as e:
                    raise ConfigError(f"grid.{name} = {v!r}: {e}") from None
        elif name in MANEUVER_AXES:
            spec._check_param(name, "grid")
        else:
            raise ConfigError(
                f"grid.{name}: unknown axis; the axes are the maneuver's parameters ("
                + ", ".join(spec.params) + "), dotted configuration keys (e.g. "
                "cable.n_elements, environment.isa_deviation), turbulence and seed/seeds"
                + _suggest(name, (*spec.params, "turbulence", "seed", "seeds")))
        axes.append((name, vals))
    cases: list[Case] = []
    cfg_cache: dict[tuple, Config] = {}
    keys: set[str] = set()
    for combo in itertools.product(*(v for _, v in axes)):
        values = dict(zip((a for a, _ in axes), combo))
        man_p = {k: v for k, v in values.items() if k in spec.params}
        cfg_p = {k: v for k, v in values.items() if "." in k}
        ck = tuple(sorted(cfg_p.items()))
        try:
            if ck not in cfg_cache:
                cfg_cache[ck] = cfg.replace(**_nest(cfg_p)) if cfg_p else cfg
            man = spec.build(man_p)
        except (ConfigError, TypeError, ValueError) as e:
            raise ConfigError(f"grid: case {values}: {e}") from None
        c_cfg = cfg_cache[ck]
        turb = values.get("turbulence", turbulence)
        seed = values.get("seed", seed0)
        key = case_key(c_cfg, man, turb, seed, duration)
        if key in keys:  # e.g. an axis that does not change the run
            raise ConfigError(f"grid: case {values} runs the same simulation as another case")
        keys.add(key)
        cases.append(Case(key, values, c_cfg, man, turb, seed, duration))
    name = raw.get("name", spec.label if source == "campaign"
                   else os.path.splitext(os.path.basename(source))[0])
    if not isinstance(name, str):
        raise ConfigError(f"name: expected a string, got {name!r}")
    definition = _canonical({k: v for k, v in raw.items()})
    return Campaign(name=name, source=source, maneuver=spec.label, axes=tuple(axes),
                    cases=tuple(cases), definition=definition)


# --------------------------------------------------------------------------- one case

def _first_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0] if text else ''}".rstrip(": ")


def _failed_row(error: str, wall: float) -> dict[str, Any]:
    row: dict[str, Any] = {k: math.nan for k in _NUMERIC}
    row.update(verdict="unresolved", limiting_factor="", violations="", message=error,
               error=error, wall_s=wall)
    return row


def run_case(case: Case) -> dict[str, Any]:
    """Run one case (in a Dask worker) and return its row: the summary's figures, or
    ``unresolved`` with the error if it raised."""
    from .inverse import inverse_simulate

    tick = time.perf_counter()
    try:
        res = inverse_simulate(case.config, case.maneuver, turbulence=case.turbulence,
                               seed=case.seed, duration=case.duration)
        s = res.summary()
    except Exception as e:  # a case that raises is a result: unresolved, with the error
        return _failed_row(_first_line(e), time.perf_counter() - tick)
    row: dict[str, Any] = {k: s[k] for k in RESULT_COLUMNS[:12]}
    row.update(t_end_s=s["t_end_s"], wall_s=s["wall_s"],
               violations=",".join(v["limit"] for v in s["violations"]),
               message=s["message"], error="")
    row["limiting_factor"] = row["limiting_factor"] or ""
    return row


#: The function a worker runs for a case (a test replaces it with one that kills its worker).
_RUNNER = run_case


# --------------------------------------------------------------------------- storage

def _case_path(out: str, key: str) -> str:
    return os.path.join(out, "cases", f"{key}.json")


def _write_json(path: str, obj: Any) -> None:
    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as fh:
            json.dump(obj, fh, indent=1, allow_nan=True)
            fh.write("\n")

    atomic_write(path, write)


def _store(out: str, case: Case, row: dict[str, Any], retry: bool = False) -> None:
    _write_json(_case_path(out, case.key), {
        "key": case.key, "helitow": _core.__version__, "axes": case.axes,
        "maneuver": case.maneuver.to_dict(), "turbulence": case.turbulence,
        "seed": case.seed, "duration": case.duration, "row": row, "retry": retry,
        "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})


def _stored(out: str, case: Case) -> dict[str, Any] | None:
    try:
        with open(_case_path(out, case.key), encoding="utf-8") as fh:
            rec = json.load(fh)
    except (OSError, ValueError):
        return None
    if rec.get("key") != case.key or rec.get("retry"):
        return None
    return rec["row"]


# --------------------------------------------------------------------------- tables

def cases_table(campaign: Campaign, rows: dict[str, dict[str, Any]]) -> pd.DataFrame:
    """One row per finished case, in grid order: the axes, then :data:`RESULT_COLUMNS`."""
    import pandas as pd

    recs = []
    for c in campaign.cases:
        if c.key in rows:
            r = rows[c.key]
            recs.append({**c.axes, **{k: r.get(k) for k in RESULT_COLUMNS[:-1]},
                         "case": c.key})
    df = pd.DataFrame.from_records(recs, columns=[*campaign.axis_names, *RESULT_COLUMNS])
    for k in _NUMERIC:
        df[k] = pd.to_numeric(df[k], errors="coerce").astype(float)
    for k in ("verdict", "limiting_factor", "violations", "message", "error", "case"):
        df[k] = df[k].fillna("").astype(str)
    return df


def statistics_table(cases: pd.DataFrame, axes: tuple[str, ...] | list[str]) -> pd.DataFrame:
    """Per grid point (every axis but ``seed``): the number of cases and of completed ones
    (feasible or infeasible), P50/P95/max of :data:`ERROR_COLUMNS` over the completed ones
    (linear interpolation between order statistics), the minimum of
    :data:`MARGIN_COLUMNS`, the probability of each verdict, and the most frequent
    limiting factor; ``unresolved_reason``: where the first unresolved seed failed."""
    import numpy as np
    import pandas as pd

    from .verdict import VERDICTS

    group = [a for a in axes if a != "seed"]
    out = []
    parts = cases.groupby(group, sort=False, dropna=False) if group else [((), cases)]
    for key, g in parts:
        key = key if isinstance(key, tuple) else (key,)
        rec: dict[str, Any] = dict(zip(group, key))
        done = g[g["verdict"].isin(("feasible", "infeasible"))]
        rec["n"] = len(g)
        rec["n_completed"] = len(done)
        for col in ERROR_COLUMNS:
            v = done[col].to_numpy(float)
            v = v[np.isfinite(v)]
            for q, name in ((50, "p50"), (95, "p95")):
                rec[f"{col}_{name}"] = float(np.percentile(v, q)) if v.size else math.nan
            rec[f"{col}_max"] = float(v.max()) if v.size else math.nan
        for col in MARGIN_COLUMNS:
            v = done[col].to_numpy(float)
            rec[f"{col}_min"] = float(np.nanmin(v)) if np.isfinite(v).any() else math.nan
        for verdict in VERDICTS:
            rec[f"p_{verdict}"] = float((g["verdict"] == verdict).mean()) if len(g) else 0.0
        lf = g.loc[g["limiting_factor"] != "", "limiting_factor"]
        rec["limiting_factor"] = str(lf.mode().iloc[0]) if len(lf) else ""
        bad = (g.loc[g["verdict"] == "unresolved", "message"] if "message" in g
               else pd.Series([], dtype=str))
        rec["unresolved_reason"] = _short_reason(str(bad.iloc[0])) if len(bad) else ""
        out.append(rec)
    return pd.DataFrame.from_records(out)


def _short_reason(message: str) -> str:
    """'IS1 at t = 14.4 s' from a run's message, or the exception's type."""
    import re

    m = re.match(r"stopped at t = ([-\d.]+) s: (IS1|IS2)?", message)
    if m:
        return f"{m.group(2) or 'coupled'} at t = {m.group(1)} s"
    if message.startswith("worker: "):
        return "worker died"
    return message.split(":", 1)[0]


def _write_outputs(out: str, campaign: Campaign, rows: dict[str, dict[str, Any]],
                   info: dict[str, Any]) -> pd.DataFrame:
    from .campaign_plots import plot_envelope

    df = cases_table(campaign, rows)
    stats = statistics_table(df, campaign.axis_names)
    os.makedirs(out, exist_ok=True)
    atomic_write(os.path.join(out, "cases.parquet"), lambda tmp: df.to_parquet(tmp,
                                                                               index=False))

    def csv_writer(frame):
        return lambda tmp: frame.to_csv(tmp, index=False, float_format="%.6g")

    atomic_write(os.path.join(out, "cases.csv"), csv_writer(df))
    atomic_write(os.path.join(out, "statistics.csv"), csv_writer(stats))
    fig = plot_envelope(df, stats, campaign.axis_names, title=campaign.name,
                        total=len(campaign.cases))
    atomic_write(os.path.join(out, "envelope.png"),
                 lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    import matplotlib.pyplot as plt

    plt.close(fig)
    _write_json(os.path.join(out, "campaign.json"), {
        "name": campaign.name, "source": campaign.source, "helitow": _core.__version__,
        "definition": campaign.definition,
        "axes": {a: list(v) for a, v in campaign.axes}, "cases": len(campaign.cases),
        "last_run": info})
    df.attrs.update(info)
    return df


# --------------------------------------------------------------------------- cluster

@contextmanager
def _no_sigint() -> Iterator[None]:
    """Start child processes with SIGINT ignored, so that a Ctrl-C at the terminal (sent to
    the whole process group) reaches only this process, which then stops the cluster in
    order."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


@contextmanager
def _cluster(workers: int | None, scheduler: str | None, timeout: float = 10.0):
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{timeout}s")
        except Exception as e:
            raise CampaignError(f"--scheduler {scheduler}: cannot connect "
                                f"({_first_line(e)})") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or _cores()
    with _no_sigint():
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address="127.0.0.1:0")
        client = Client(cluster)
    try:
        yield client
    finally:
        # the results are in: a worker slow to stop (busy machine, or mid-case after
        # Ctrl-C) is killed by its nanny, and its "killing" warning is noise
        log = logging.getLogger("distributed")
        level = log.level
        log.setLevel(logging.ERROR)
        try:
            client.close()
            cluster.close()
        finally:
            log.setLevel(level)


def _cores() -> int:
    """The cores this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1  # pragma: no cover


class _Progress:
    def __init__(self, total: int, skipped: int, stream=None):
        self.total, self.skipped, self.failed = total, skipped, 0
        self.done = skipped
        self.stream = stream if stream is not None else sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.perf_counter()
        self.last = 0.0

    def line(self) -> str:
        el = time.perf_counter() - self.t0
        computed = self.done - self.skipped
        left = self.total - self.done
        eta = "?" if computed == 0 else _fmt_time(el / computed * left)
        return (f"campaign: {self.done}/{self.total} done, {self.failed} unresolved, "
                f"{_fmt_time(el)} elapsed, ETA {eta}")

    def update(self, failed: bool) -> None:
        self.done += 1
        self.failed += bool(failed)
        now = time.perf_counter()
        if self.tty:
            self.stream.write("\r" + self.line() + " " * 4)
            if self.done == self.total:
                self.stream.write("\n")
        elif now - self.last > 30.0 or self.done == self.total or self.done - self.skipped == 1:
            self.stream.write(self.line() + "\n")
            self.last = now
        self.stream.flush()

    def finish(self) -> None:
        if self.tty and self.done != self.total:
            self.stream.write("\n")
            self.stream.flush()


def _fmt_time(s: float) -> str:
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


def run_campaign(path_or_dict: str | os.PathLike[str] | dict[str, Any],
                 out: str | os.PathLike[str], *, client: Any = None,
                 workers: int | None = None, scheduler: str | None = None,
                 config: str | os.PathLike[str] | None = None,
                 progress: bool = True) -> pd.DataFrame:
    """Run a campaign (a TOML file, or the same as a dict) into the directory ``out`` and
    return its cases as a pandas DataFrame (one row per case, grid order; ``df.attrs``
    has ``computed``, ``skipped``, ``unresolved`` and ``wall_s`` of this run).

    ``client``: a ``dask.distributed.Client`` to run on; otherwise ``scheduler``
    (``tcp://host:port`` of a running cluster) or a ``LocalCluster`` of ``workers``
    processes (default: the machine's cores) on 127.0.0.1, closed at the end. Finished
    cases found in ``out/cases`` are not recomputed. Ctrl-C cancels the cases in flight,
    writes the tables of those done and re-raises :class:`KeyboardInterrupt` (the
    DataFrame in ``.result``). Bad input raises :class:`ConfigError` (or
    :class:`CampaignError` for the cluster) before anything is written.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ConfigError(f"--workers: must be an integer >= 1, got {workers!r}")
    if workers is not None and (scheduler is not None or client is not None):
        raise ConfigError("--workers: only for the local cluster (not with a scheduler)")
    campaign = load_campaign(path_or_dict, config=config)
    out = os.fspath(out)
    rows: dict[str, dict[str, Any]] = {}
    todo = []
    for c in campaign.cases:
        r = _stored(out, c)
        if r is None:
            todo.append(c)
        else:
            rows[c.key] = r
    skipped = len(rows)
    say = (lambda msg: print(msg, file=sys.stderr, flush=True)) if progress else (
        lambda msg: None)
    counts = (f"campaign {campaign.name}: {len(campaign.cases)} cases, {skipped} already "
              f"done, {len(todo)} to run")
    t0 = time.perf_counter()
    info: dict[str, Any] = {"computed": 0, "skipped": skipped, "unresolved": 0,
                            "workers": 0, "wall_s": 0.0, "interrupted": False}
    if not todo:
        say(f"{counts}; tables and envelope rewritten in {out}")
        return _write_outputs(out, campaign, rows, info)
    if client is not None:
        ctx: Any = _passthrough(client)
    else:
        ctx = _cluster(workers, scheduler)
    try:
        with ctx as cl:
            info["workers"] = len(cl.nthreads())
            say(f"{counts} on {info['workers']} workers "
                f"({getattr(cl.scheduler, 'address', '?')})")
            _compute(cl, out, todo, rows, info, _Progress(len(campaign.cases), skipped)
                     if progress else None, cancel=client is not None or scheduler is not None)
    except KeyboardInterrupt:
        info["interrupted"] = True
        info["wall_s"] = time.perf_counter() - t0
        df = _write_outputs(out, campaign, rows, info)
        say(f"campaign {campaign.name}: interrupted; {len(rows)} of {len(campaign.cases)} "
            f"cases stored in {os.path.join(out, 'cases')}; run again to resume")
        err = KeyboardInterrupt("campaign interrupted")
        err.result = df  # type: ignore[attr-defined]
        raise err from None
    info["wall_s"] = time.perf_counter() - t0
    df = _write_outputs(out, campaign, rows, info)
    say(f"campaign {campaign.name}: {info['computed']} computed, {skipped} skipped, "
        f"{info['unresolved']} unresolved, {_fmt_time(info['wall_s'])}; outputs in {out}")
    return df


@contextmanager
def _passthrough(client: Any) -> Iterator[Any]:
    yield client


def _compute(client: Any, out: str, todo: list[Case], rows: dict[str, dict[str, Any]],
             info: dict[str, Any], bar: _Progress | None, cancel: bool = True) -> None:
    """Submit the cases, store each as it completes. On the way out (Ctrl-C) the cases
    still running are cancelled on a cluster we do not own (``cancel``); our own local
    cluster is simply closed."""
    from distributed import as_completed

    by_key = {c.key: c for c in todo}
    futures = [client.submit(_RUNNER, c, key=f"helitow-case-{c.key}", pure=False)
               for c in todo]
    try:
        for fut in as_completed(futures):
            case = by_key[fut.key.removeprefix("helitow-case-")]
            retry = False
            if fut.status == "finished":
                row = fut.result()
            elif fut.status == "cancelled":
                continue  # lost (e.g. the cluster went away): run again next time
            else:  # the worker died, or the task could not run: recorded, retried next run
                exc = fut.exception()
                row = _failed_row(f"worker: {_first_line(exc)}", math.nan)
                retry = True
            _store(out, case, row, retry=retry)
            rows[case.key] = row
            info["computed"] += 1
            failed = row["verdict"] == "unresolved"
            info["unresolved"] += failed
            if bar is not None:
                bar.update(failed)
            fut.release()
    finally:
        if bar is not None:
            bar.finish()
        if cancel:
            client.cancel([f for f in futures if not f.done()])


# --------------------------------------------------------------------------- command line

def add_campaign_parser(subparsers: Any) -> Any:
    """Add ``helitow campaign CAMPAIGN.toml --out DIR [--workers N] [--scheduler ADDRESS]``
    to the command line's subparsers."""
    p = subparsers.add_parser(
        "campaign", help="feasibility envelope / turbulence Monte Carlo over a grid of cases, "
        "on Dask (a local cluster, or a running one with --scheduler)")
    p.add_argument("campaign", metavar="CAMPAIGN.toml")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (resumable)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster (default: the machine's cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on the Dask cluster at this address (tcp://host:port)")
    p.add_argument("--config", metavar="FILE", default=None,
                   help="TOML file merged over the packaged defaults")
    p.add_argument("--verbose", action="store_true", help="on error, print details")
    p.set_defaults(func=cmd_campaign)
    return p


def cmd_campaign(args: Any) -> int:
    """``helitow campaign``: 0 when every case has a row, 130 on Ctrl-C."""
    try:
        run_campaign(args.campaign, args.out, workers=args.workers, scheduler=args.scheduler,
                     config=args.config)
    except KeyboardInterrupt:
        return 130
    return 0
