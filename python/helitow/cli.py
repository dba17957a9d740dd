"""The ``helitow`` command line.

Every command takes ``--config FILE`` (merged over the packaged defaults) and exits with
status 2 and a one-line message on bad input (``--verbose`` adds details such as a failed
trim's residual table). Inputs are checked before any computation starts (the cable-strain
limit, which needs the trim, right after each trim), and outputs are written atomically
with the mode the umask gives.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, NoReturn

import numpy as np

from .campaign import add_campaign_parser
from .config import Config, default_config_text, load_config
from .errors import ConfigError, HelitowError, TrimError
from .results import atomic_write, csv_text

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .heli import HeliTrim
    from .inverse import InverseResult
    from .maneuvers import Maneuver
    from .tow import TowTrim

__all__ = ["main", "run_trim_sweep", "run_heli_sweep", "write_inverse", "TOW_TRIM_COLUMNS",
           "HELI_TRIM_COLUMNS", "VERDICT_EXIT"]

Progress = Callable[[float, float], None]

#: Columns of ``tow_trim.csv``. sonar_x_m: body CG relative to the suspension point along
#: the flight direction (negative aft); tension_x_n: force of the cable on the helicopter
#: along the flight direction (negative: pulls aft); tension_z_n: its NED vertical
#: component (positive: pulls down); tension_n: its magnitude.
TOW_TRIM_COLUMNS = (
    "speed_mps",
    "sonar_depth_m",
    "sonar_x_m",
    "sonar_pitch_deg",
    "wing_incidence_deg",
    "tension_x_n",
    "tension_z_n",
    "tension_n",
)

#: Columns of ``heli_trim.csv`` (collectives at 0.75 R; B1s positive tilts the disc
#: forward, A1s positive right; power: main + tail rotor shaft power; sideslip: the
#: period-mean sideslip angle, zero where the trim holds zero sideslip).
HELI_TRIM_COLUMNS = (
    "speed_kt",
    "theta0_75_deg",
    "b1s_deg",
    "a1s_deg",
    "theta0_tr_75_deg",
    "pitch_deg",
    "roll_deg",
    "power_kw",
    "sideslip_deg",
)

#: Options that take a value which may start with "-" (a negative number or a list that
#: starts with one): argparse would read "-1,2" as an unknown option.
_VALUE_OPTIONS = ("--clothoid", "--speeds", "--speeds-kt", "--heading-deg", "--depth",
                  "--weight-kg", "--seed", "--n-elements", "--speed", "--radii", "--elev",
                  "--azim", "--at")


class CliError(HelitowError):
    """Bad command-line input; the message names the option."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors become one ``helitow: error: ...`` line (exit 2)
    instead of argparse's usage block."""

    def error(self, message: str) -> NoReturn:
        raise CliError(message)


# --------------------------------------------------------------------------- input checks

def _float_list(text: str, what: str) -> list[float]:
    try:
        values = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise CliError(f"{what}: expected comma-separated numbers, got {text!r}") from None
    if not values:
        raise CliError(f"{what}: no values given")
    for v in values:
        if not math.isfinite(v) or v < 0:
            raise CliError(f"{what}: every value must be finite and >= 0, got {v!r}")
    return values


def _below_vne(cfg: Config, speed: float, what: str, unit: str = "m/s") -> None:
    """Refuse a speed [m/s] above the helicopter's never-exceed speed."""
    from .frames import KT

    vne = cfg.limits.never_exceed_speed
    if speed > vne:
        shown = f"{speed / KT:g} kt" if unit == "kt" else f"{speed:g} m/s"
        raise CliError(f"{what}: {shown} is above the UH-60A's never-exceed speed "
                       f"{vne:g} m/s ({vne / KT:.0f} kt, limits.never_exceed_speed)")


def _finite(value: float | None, what: str, *, positive: bool = False) -> None:
    if value is None:
        return
    if not math.isfinite(value) or (positive and not value > 0):
        need = "a finite number > 0" if positive else "a finite number"
        raise CliError(f"{what}: must be {need}, got {value!r}")


def _check_out(out: str) -> None:
    """Refuse an output directory that cannot be created or written, before computing."""
    if not out:
        raise CliError("--out: empty path")
    if os.path.exists(out) and not os.path.isdir(out):
        raise CliError(f"--out: {out} exists and is not a directory")
    parent = os.path.abspath(out)
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise CliError(f"--out: cannot create {out}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CliError(f"--out: cannot write in {parent}: permission denied")


def _config(args: argparse.Namespace) -> Config:
    """The configuration, with the checks that need more than the loader: the names in
    ``limits.disabled`` (known to the verdict, which otherwise sees them only after a run)."""
    from .verdict import bounds

    cfg = load_config(args.config)
    n = getattr(args, "n_elements", None)
    if n is not None:
        cfg = cfg.replace(cable={"n_elements": n})
    bounds(cfg)
    return cfg


def _cell(x: float, spec: str) -> str:
    """``format(x, spec)`` without negative zeros ("-0.000000" becomes "0.000000")."""
    s = format(x, spec)
    return format(0.0, spec) if float(s) == 0.0 else s


# --------------------------------------------------------------------------- outputs

def _save_fig(fig: Figure, path: str) -> None:
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))


def _write_text(path: str, text: str) -> None:
    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)

    atomic_write(path, write)


def _write_outputs(out: str, texts: dict[str, str], figs: dict[str, Figure]) -> None:
    """Write text files and figures into ``out`` (created), each atomically."""
    try:
        os.makedirs(out, exist_ok=True)
        for name, text in texts.items():
            _write_text(os.path.join(out, name), text)
        for name, fig in figs.items():
            _save_fig(fig, os.path.join(out, name))
    except OSError as e:
        where = e.filename if e.filename else out
        raise CliError(f"--out: cannot write {where}: {e.strerror or e}") from None


def _progress_bar(label: str) -> Progress:
    last = [""]

    def cb(done: float, total: float) -> None:
        if not sys.stderr.isatty():
            return
        frac = 0.0 if total <= 0 else min(1.0, done / total)
        n = int(30 * frac)
        bar = f"\r{label} [{'#' * n}{'.' * (30 - n)}] {100 * frac:5.1f}%"
        if bar == last[0]:  # redraw only when it changes
            return
        last[0] = bar
        sys.stderr.write(bar)
        if frac >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return cb


# --------------------------------------------------------------------------- trim (SM2)

def run_trim_sweep(cfg: Config, speeds: Sequence[float], *, heading: float = 0.0,
                   depth: float | None = None, progress: Progress | None = None
                   ) -> list[TowTrim]:
    """Trim SM2 at each speed (ascending, each continued from the previous one).

    Raises :class:`ConfigError` when a trim's tension exceeds ``cable.breaking_strength``
    (the cable would break; the higher speeds are then not trimmed)."""
    from .tow import trim_tow

    trims = []
    guess = None
    ordered = sorted(set(speeds))
    for k, v in enumerate(ordered):
        t = trim_tow(cfg, v, heading=heading, depth=depth if v >= 0.5 else None, guess=guess)
        strength = cfg.cable.breaking_strength
        if t.tension_magnitude > strength:
            raise ConfigError(
                f"at {v:g} m/s the trimmed cable tension {t.tension_magnitude / 1e3:.1f} kN "
                f"(strain {100 * t.tension_magnitude / cfg.cable.axial_stiffness:.2f} %) "
                f"exceeds cable.breaking_strength = {strength / 1e3:g} kN: the cable breaks")
        if depth is None:
            guess = t
        trims.append(t)
        if progress is not None:
            progress(k + 1, len(ordered))
    return trims


def _trim_csv(trims: Sequence[TowTrim]) -> str:
    return csv_text(TOW_TRIM_COLUMNS, ([_cell(t.speed, ".6g")] + [_cell(x, ".6f") for x in (
        t.sonar_depth, t.sonar_x, math.degrees(t.sonar_pitch),
        math.degrees(t.wing_incidence), t.tension_x, t.tension_z, t.tension_magnitude)]
        for t in trims))


def _trim_figures(trims: Sequence[TowTrim]) -> dict[str, Figure]:
    from .plots import plot_cable_shapes, plot_sonar_pitch, plot_tension

    sp = np.array([t.speed for t in trims])
    return {
        "fig5_cable_shapes.png": plot_cable_shapes(trims),
        "fig6_sonar_pitch.png": plot_sonar_pitch(sp, [math.degrees(t.sonar_pitch)
                                                      for t in trims]),
        "fig7_tension.png": plot_tension(sp, [t.tension_x for t in trims],
                                         [t.tension_z for t in trims],
                                         [t.tension_magnitude for t in trims]),
    }


def cmd_trim(args: argparse.Namespace) -> int:
    cfg = _config(args)
    speeds = _float_list(args.speeds, "--speeds")
    for v in speeds:
        _below_vne(cfg, v, "--speeds")
    if args.depth is not None and not (math.isfinite(args.depth) and args.depth > 0):
        raise CliError(f"--depth: must be a positive depth in metres, got {args.depth!r}")
    _finite(args.heading_deg, "--heading-deg")
    _check_out(args.out)
    try:
        trims = run_trim_sweep(cfg, speeds, heading=math.radians(args.heading_deg),
                               depth=args.depth, progress=_progress_bar("trim"))
    except ConfigError as e:
        raise CliError(f"--speeds: {e}") from None
    _write_outputs(args.out, {"tow_trim.csv": _trim_csv(trims)}, _trim_figures(trims))
    print(f"wrote {os.path.join(args.out, 'tow_trim.csv')} and 3 plots "
          f"({len(trims)} trims, N = {cfg.cable.n_elements})")
    return 0


# --------------------------------------------------------------------------- trim (SM1)

def run_heli_sweep(cfg: Config, speeds_kt: Sequence[float], *, sideslip_zero: bool = False,
                   progress: Progress | None = None) -> list[HeliTrim]:
    """Trim SM1 at each speed [kt], ascending, each started from the previous one (and,
    if that start fails, from the model's own azimuth-averaged guess: a neighbour far away
    in speed can be a worse start). Like Hilbert's table: zero sideslip below 60 kt, zero
    bank from 60 kt (``sideslip_zero``: zero sideslip everywhere)."""
    from .frames import KT
    from .heli import trim_helicopter

    trims: list[HeliTrim] = []
    guess = None
    speeds = sorted(set(speeds_kt))
    for k, v in enumerate(speeds):
        bank = None if (sideslip_zero or v < 60.0) else 0.0
        try:
            guess = trim_helicopter(cfg, v * KT, bank=bank, guess=guess)
        except TrimError:
            if guess is None:
                raise
            guess = trim_helicopter(cfg, v * KT, bank=bank)
        trims.append(guess)
        if progress is not None:
            progress(k + 1, len(speeds))
    return trims


def _heli_csv(trims: Sequence[HeliTrim]) -> str:
    from .frames import KT

    return csv_text(HELI_TRIM_COLUMNS, ([_cell(t.speed / KT, ".6g")] + [
        _cell(math.degrees(a), ".6f") for a in (t.theta0_75, t.b1s, t.a1s, t.theta0_tr_75,
                                                 t.pitch, t.roll)]
        + [_cell(t.power / 1e3, ".3f"), _cell(math.degrees(t.sideslip), ".6f")]
        for t in trims))


def cmd_trim_heli(args: argparse.Namespace) -> int:
    from .frames import KT

    cfg = _config(args)
    if args.weight_kg is not None:
        if not (math.isfinite(args.weight_kg) and args.weight_kg > 0):
            raise CliError(f"--weight-kg: must be a positive mass, got {args.weight_kg!r}")
        cfg = cfg.replace(helicopter={"mass": args.weight_kg})
    speeds = _float_list(args.speeds_kt, "--speeds-kt")
    for v in speeds:
        _below_vne(cfg, v * KT, "--speeds-kt", unit="kt")
    _check_out(args.out)
    trims = run_heli_sweep(cfg, speeds, sideslip_zero=args.sideslip_zero,
                           progress=_progress_bar("trim-heli"))
    from .plots import plot_heli_trim

    fig = plot_heli_trim(trims, reference=not args.no_reference)
    _write_outputs(args.out, {"heli_trim.csv": _heli_csv(trims)}, {"heli_trim.png": fig})
    print(f"wrote {os.path.join(args.out, 'heli_trim.csv')} and heli_trim.png ({len(trims)} "
          f"trims, {cfg.helicopter.mass:.0f} kg)")
    return 0


# --------------------------------------------------------------------------- inverse

def write_inverse(res: InverseResult, out: str) -> None:
    """Write an inverse result into the directory ``out``: ``result.npz``,
    ``timeseries.csv``, ``summary.json`` and one PNG per ``helitow.plots.INVERSE_PLOTS``,
    each atomically."""
    from .plots import INVERSE_PLOTS

    try:
        os.makedirs(out, exist_ok=True)
        res.save(os.path.join(out, "result.npz"))
    except OSError as e:
        raise CliError(f"--out: cannot write {e.filename or out}: {e.strerror or e}") from None
    texts = {"timeseries.csv": res.timeseries_csv(),
             "summary.json": json.dumps(res.summary(), indent=2) + "\n"}
    figs = {f"{which}.png": res.plot(which) for which in INVERSE_PLOTS}
    _write_outputs(out, texts, figs)


#: Exit status of ``helitow teardrop`` / ``helitow run`` by verdict (2: bad input).
VERDICT_EXIT = {"feasible": 0, "unresolved": 1, "infeasible": 3, "incomplete": 130}


def _report(name: str, s: dict[str, Any], out: str) -> None:
    """The verdict and its reasons on the terminal."""
    print(f"{name}: {s['verdict']}; sonar error RMS {s['sonar_error_rms_m']:.2f} m, "
          f"max {s['sonar_error_max_m']:.2f} m, depth max {s['sonar_depth_error_max_m']:.2f} m; "
          f"peak power {s['peak_power_kw']:.0f} kW (margin to the power available "
          f"{s['power_available_margin_kw']:.0f} kW); outputs in {out}")
    for v in s["violations"][:3]:
        print(f"  limit exceeded: {v['limit']} {v['value']:.4g} beyond {v['bound']:.4g} at "
              f"t = {v['t_s']:.1f} s")
    if len(s["violations"]) > 3:
        print(f"  ... {len(s['violations']) - 3} more in summary.json")
    if s["verdict"] == "feasible":
        print(f"  limiting factor: {s['limiting_factor']}")


def _run_inverse(args: argparse.Namespace, maneuver: Maneuver) -> int:
    from .inverse import inverse_simulate

    cfg = _config(args)
    if args.seed < 0:
        raise CliError(f"--seed: must be >= 0, got {args.seed}")
    _below_vne(cfg, maneuver.max_speed, f"top speed of maneuver '{maneuver.name}'")
    _check_out(args.out)
    bar = _progress_bar(maneuver.name)
    try:
        res = inverse_simulate(cfg, maneuver, turbulence=args.turbulence, seed=args.seed,
                               callback=bar)
    except KeyboardInterrupt as e:
        partial: InverseResult | None = getattr(e, "result", None)
        if partial is not None:
            write_inverse(partial, args.out)
            print(f"helitow: interrupted (verdict: incomplete); partial results in {args.out}",
                  file=sys.stderr)
        return VERDICT_EXIT["incomplete"]
    write_inverse(res, args.out)
    s = res.summary()
    _report(maneuver.name, s, args.out)
    if s["verdict"] == "unresolved":
        f = s["failure"] or {}
        print(f"helitow: error: {res.message} (a numerical failure, not a physical verdict; "
              f"partial results written). Try: {f.get('hint', '')}", file=sys.stderr)
    return VERDICT_EXIT[s["verdict"]]


def cmd_teardrop(args: argparse.Namespace) -> int:
    from .maneuvers import teardrop

    if args.clothoid is not None and not (math.isfinite(args.clothoid) and args.clothoid > 0):
        raise ConfigError(f"--clothoid: must be a positive length in m, got {args.clothoid}")
    return _run_inverse(args, teardrop() if args.clothoid is None
                        else teardrop(clothoid=args.clothoid))


def cmd_run(args: argparse.Namespace) -> int:
    from .maneuvers import load_maneuver

    return _run_inverse(args, load_maneuver(args.maneuver))


def cmd_animate(args: argparse.Namespace) -> int:
    """``helitow animate DIR``: the run's result.npz as a GIF or MP4."""
    from .animation import animate

    if not os.path.exists(args.dir):
        raise CliError(f"DIR: {args.dir}: no such directory")
    if not os.path.isdir(args.dir):
        raise CliError(f"DIR: {args.dir} is not a directory (give the --out DIR of "
                       f"'helitow teardrop' or 'helitow run')")
    for name, v in (("--fps", args.fps), ("--speedup", args.speedup), ("--dpi", args.dpi)):
        _finite(v, name, positive=True)
    _finite(args.elev, "--elev")
    _finite(args.azim, "--azim")
    _finite(args.at, "--at")
    if args.every is not None and args.every < 1:
        raise CliError(f"--every: must be an integer >= 1, got {args.every}")
    if args.out is not None and os.path.isdir(args.out):
        raise CliError(f"--out: {args.out} is a directory; give a file name")
    try:
        path = animate(args.dir, args.out, fmt=args.format, fps=args.fps,
                       speedup=args.speedup, every=args.every, view=args.view, dpi=args.dpi,
                       elev=args.elev, azim=args.azim, at=args.at,
                       progress=_progress_bar("animate"))
    except OSError as e:
        where = e.filename or args.out or args.dir
        raise CliError(f"--out: cannot write {where}: {e.strerror or e}") from None
    print(f"wrote {path} ({os.path.getsize(path) / 1e6:.1f} MB)")
    return 0


def cmd_config(args: argparse.Namespace) -> int:
    if args.config is None:
        sys.stdout.write(default_config_text())
    else:
        cfg = _config(args)
        print(json.dumps(cfg.to_dict(), indent=2))
    return 0


# --------------------------------------------------------------------------- parser

_DESCRIPTION = ("Trim, simulation and inverse simulation of a UH-60A helicopter towing a "
                "submerged sonar. Bad input exits with status 2 and one line "
                "'helitow: error: ...'.")


def _common_parser() -> _Parser:
    common = _Parser(add_help=False)
    common.add_argument("--config", metavar="FILE", default=None,
                        help="TOML file merged over the packaged defaults "
                             "('helitow config' prints them)")
    common.add_argument("--verbose", action="store_true",
                        help="on error, print details (e.g. a trim's residual table)")
    return common


def _add_trim(sub: Any, common: _Parser) -> None:
    t = sub.add_parser("trim", parents=[common], help="SM2 (cable + sonar) trim sweep, "
                       "seed Figs. 5-7", description="Trim the cable and sonar (SM2) at "
                       "each speed; writes tow_trim.csv and the seed's Figs. 5-7.")
    t.add_argument("--speeds", required=True, metavar="V,V,...", help="comma-separated "
                   "speeds [m/s], e.g. 0,1,2,3,4,5,6,7,8,9,10")
    t.add_argument("--out", required=True, metavar="DIR", help="output directory")
    t.add_argument("--n-elements", type=int, default=None, metavar="N",
                   help="number of cable elements (overrides cable.n_elements)")
    t.add_argument("--heading-deg", type=float, default=0.0, metavar="D",
                   help="direction of flight [deg]")
    t.add_argument("--depth", type=float, default=None, metavar="M",
                   help="hold this sonar depth [m] with the wing incidence")
    t.set_defaults(func=cmd_trim)


def _add_trim_heli(sub: Any, common: _Parser) -> None:
    h = sub.add_parser("trim-heli", parents=[common], help="UH-60A periodic-shooting trim "
                       "sweep against Hilbert's table (TM-85890)", description="Trim the "
                       "UH-60A (SM1) by periodic shooting at each airspeed; writes "
                       "heli_trim.csv and heli_trim.png.")
    h.add_argument("--speeds-kt", required=True, metavar="V,V,...", help="comma-separated "
                   "airspeeds [kt], e.g. 1,20,40,60,100,140")
    h.add_argument("--out", required=True, metavar="DIR", help="output directory")
    h.add_argument("--weight-kg", type=float, default=None, metavar="W",
                   help="aircraft mass [kg] (changes helicopter.mass only)")
    h.add_argument("--sideslip-zero", action="store_true",
                   help="zero sideslip at every speed (default: zero bank from 60 kt)")
    h.add_argument("--no-reference", action="store_true",
                   help="do not overlay the reference trim points")
    h.set_defaults(func=cmd_trim_heli)


def _add_inverse(sub: Any, common: _Parser) -> None:
    inv = _Parser(add_help=False)
    inv.add_argument("--out", required=True, metavar="DIR", help="output directory")
    inv.add_argument("--turbulence", choices=("none", "light", "moderate", "severe"),
                     default="none", help="Dryden turbulence on the helicopter")
    inv.add_argument("--seed", type=int, default=0, metavar="N", help="turbulence seed")
    inv.add_argument("--n-elements", type=int, default=None, metavar="N",
                     help="number of cable elements")
    epilog = ("exit status: 0 feasible, 3 infeasible (a limit exceeded; summary.json lists "
              "the violations), 1 unresolved (a numerical failure, not a physical verdict), "
              "130 incomplete (interrupted), 2 bad input")
    td = sub.add_parser("teardrop", parents=[common, inv], help="inverse simulation of the "
                        "seed's teardrop (Table 1)", description="Inverse-simulate the "
                        "seed's teardrop (Table 1) and write results and plots.",
                        epilog=epilog)
    td.add_argument("--clothoid", type=float, default=None, metavar="L",
                    help="clothoid entry/exit length of the turns [m] (continuous curvature; "
                    "default: the paper's path)")
    td.set_defaults(func=cmd_teardrop)
    rn = sub.add_parser("run", parents=[common, inv], help="inverse simulation of a "
                        "maneuver TOML file ([[segment]] tables)", description="Inverse-"
                        "simulate the maneuver of a TOML file (see examples/maneuvers/).",
                        epilog=epilog)
    rn.add_argument("maneuver", metavar="MANEUVER.toml")
    rn.set_defaults(func=cmd_run)



def _add_animate(sub: Any, common: _Parser) -> None:
    a = sub.add_parser("animate", parents=[common], help="animation of a run's result.npz "
                       "(GIF, or MP4 with ffmpeg)", description="Animate the result.npz of "
                       "'helitow teardrop/run --out DIR': the helicopter, the cable's nodes "
                       "and the sonar in 3-D with the desired path and the sea surface.")
    a.add_argument("dir", metavar="DIR", help="a run's output directory (holds result.npz)")
    a.add_argument("--out", default=None, metavar="FILE",
                   help="output file (default DIR/animation.gif, .mp4 or .png)")
    a.add_argument("--format", choices=("gif", "mp4", "png"), default=None,
                   help="gif (Pillow), mp4 (needs ffmpeg) or png (one frame, see --at); "
                        "default: from --out, else gif")
    a.add_argument("--at", type=float, default=None, metavar="T",
                   help="png: the time of the frame [s] (default: the end of the run)")
    a.add_argument("--fps", type=float, default=15.0, metavar="F",
                   help="frames per second of the animation (default 15)")
    pace = a.add_mutually_exclusive_group()
    pace.add_argument("--speedup", type=float, default=None, metavar="S",
                      help="simulated seconds per animation second (default 10)")
    pace.add_argument("--every", type=int, default=None, metavar="K",
                      help="one frame per K stored samples instead of --speedup")
    a.add_argument("--view", choices=("chase", "follow", "fixed"), default="chase",
                   help="chase: a box following the system, the camera at the cable's "
                        "right side (default); follow: the same box, the camera fixed; "
                        "fixed: the whole run")
    a.add_argument("--dpi", type=float, default=100.0, metavar="D",
                   help="resolution (the frame is 8 x 5.4 in; default 100)")
    a.add_argument("--elev", type=float, default=22.0, metavar="DEG",
                   help="camera elevation [deg] (default 22)")
    a.add_argument("--azim", type=float, default=None, metavar="DEG",
                   help="camera azimuth [deg] (matplotlib's, default -60; chase: from the "
                        "cable's right side towards aft, default 20)")
    a.set_defaults(func=cmd_animate)


def _parser() -> argparse.ArgumentParser:
    from .turn_trim import add_trim_turn_parser  # steady-turn trims (issue 12)

    common = _common_parser()
    p = _Parser(prog="helitow", description=_DESCRIPTION)
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    _add_trim(sub, common)
    _add_trim_heli(sub, common)
    _add_inverse(sub, common)
    add_trim_turn_parser(sub, [common])
    _add_animate(sub, common)
    c = sub.add_parser("config", parents=[common], help="print the default configuration "
                       "(or the merged one with --config)", description="Print the packaged "
                       "default configuration with its sources, or, with --config, the "
                       "merged configuration as JSON.")
    c.set_defaults(func=cmd_config)
    add_campaign_parser(sub)
    return p


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--speeds -1,2`` as ``--speeds=-1,2``, so that the value reaches its check."""
    out: list[str] = []
    it = iter(argv)
    for a in it:
        if a in _VALUE_OPTIONS:
            nxt = next(it, None)
            if nxt is None:
                out.append(a)
            elif nxt.startswith("-") and not nxt.startswith("--"):
                out.append(f"{a}={nxt}")
            else:
                out += [a, nxt]
        else:
            out.append(a)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = argparse.Namespace(verbose=False)
    try:
        args = parser.parse_args(_join_negative_values(
            sys.argv[1:] if argv is None else list(argv)))
        if args.version:
            from . import __version__, build_profile

            print(f"helitow {__version__} ({build_profile} core)")
            return 0
        if args.command is None:
            parser.print_help()
            return 2
        return int(args.func(args))
    except HelitowError as e:
        # the first line (split at "\n" only: str.splitlines also splits at \x85, \u2028...)
        msg = str(e).split("\n")[0] if str(e) else type(e).__name__
        if isinstance(e, TrimError) and e.residuals and not args.verbose:
            msg += " (--verbose shows the residual of each equation)"
        print(f"helitow: error: {msg}", file=sys.stderr)
        if args.verbose and str(e).strip() != msg:
            print(str(e), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("helitow: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
