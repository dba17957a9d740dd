"""MoorDyn (v2, PyPI ``moordyn``) as a peer code for the helitow cable benchmark.

Runs one towed-cable case in MoorDyn and returns timings and end loads in the
helitow conventions, so that ``rust/core`` (SM2 cable) and MoorDyn can be compared
side by side.  Install the peer with ``pip install moordyn numpy``.

Conventions
-----------
* Every array returned is in NED (x north, y east, z down, sea surface z = 0) [m, m/s, N].
  MoorDyn is z-up; the mapping is the 180 deg rotation about x:
  (x, y, z)_MoorDyn = (x, -y, -z)_NED, applied at the boundary only.
* Forces are "the force the cable exerts on the point" [N].
* Node index 0 is the top (suspension point), index N the lower end, as in helitow.

How the case maps onto MoorDyn
------------------------------
* One line type: Diam = d, Mass/m = m', EA, BA = -zeta (MoorDyn's damping-ratio form:
  BA = zeta * (L0/N) * sqrt(EA m') [N s], the damper force BA * strain rate, which is
  helitow's C_vd = zeta l0 sqrt(EA m')), EI = 0, Cd (normal) = Cdn, Ca = Can = 0,
  CdAx = Cdt = 0, CaAx = Cat = 0 (cross-flow drag only, no added mass).
* Time scheme ``tScheme RK4``, internal step ``dtM = dt``; the coupling step (one Python
  ``Step`` call) is ``coupling_dt`` (default 0.5 s, rounded to a whole number of dt).
  Coupled points move as r = r0 + v t inside a coupling step, so a constant-velocity
  tow is represented exactly whatever the coupling step.
* Line end A = lower end (MoorDyn point 1), end B = top (MoorDyn point 2, ``Coupled``).
  ``bottom_mode="point"``: point 1 is ``Free`` (mass, volume, CdA, Ca = 0);
  ``bottom_mode="fixed_tow"``: point 1 is ``Coupled`` too and moves with the top.
* Differences from helitow's lumping (inherent to MoorDyn): the end nodes carry half a
  segment of mass, weight, buoyancy and drag (helitow: inner nodes carry all of the
  mass, m'L0/(N-1) each); drag is evaluated per node with the node velocity and the
  tangent through the two neighbouring nodes (helitow: per element at its mid-point);
  above the sea surface a line node loses buoyancy *and* drag (submerged-length
  fraction; there is no air drag in MoorDyn); a MoorDyn point always gets its full
  buoyancy and drag, whatever its depth.  The coupled-point force returned by MoorDyn
  therefore includes the top end node's half-segment weight and drag; the pure
  spring+damper force of the end segments is returned separately (``*_tension``).

Nothing is written to the repository: the input file, MoorDyn's ``.out`` file and the
captured console output live in a ``tempfile.TemporaryDirectory`` removed on exit.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import time

import numpy as np

GRAVITY = 9.80665  # [m/s^2]
WATER_DENSITY = 1025.0  # [kg/m^3]

#: Baseline cable (python/helitow/data/default.toml, [cable]); keys as in that file,
#: plus MoorDyn's tangential drag and added-mass coefficients (all zero here).
DEFAULT_LINE = dict(
    length=240.0,  # L0 [m], unstretched
    diameter=0.008,  # d [m]
    mass_per_length=0.25,  # m' [kg/m]
    axial_stiffness=3.4e6,  # EA [N]
    damping_ratio=0.8,  # zeta [-], written as MoorDyn BA = -zeta
    drag_coefficient=1.5,  # Cdn [-], normal drag
    tangential_drag_coefficient=0.0,  # Cdt [-] (MoorDyn multiplies it by pi d)
    added_mass_normal=0.0,  # Can [-]
    added_mass_tangential=0.0,  # Cat [-]
)


def available() -> bool:
    """True if the ``moordyn`` Python package (MoorDyn v2) can be imported."""
    try:
        import moordyn  # noqa: F401
    except Exception:
        return False
    return True


def _md(v) -> list:
    """NED <-> MoorDyn z-up (x, -y, -z); the map is its own inverse [any vector]."""
    return [float(v[0]), -float(v[1]), -float(v[2])]


def _ned(v) -> np.ndarray:
    return np.array([v[0], -v[1], -v[2]], dtype=float)


@contextlib.contextmanager
def _capture_fd_output(path: str, enabled: bool = True):
    """Send the C library's stdout/stderr (file descriptors 1 and 2) to ``path``."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with open(path, "ab") as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


def _input_file(
    *,
    line: dict,
    n_elements: int,
    dt: float,
    bottom_type: str,
    bottom_md: list,
    top_md: list,
    point_mass: float,
    point_volume: float,
    point_cda: float,
    water_depth: float,
    gravity: float,
    water_density: float,
    ic: str,
    ic_tmax: float,
    ic_thresh: float,
) -> str:
    """Text of a MoorDyn v2 input file for the two-point, one-line system."""
    if bottom_type == "Free":
        pm, pv, pc = point_mass, point_volume, point_cda
    else:
        pm, pv, pc = 0.0, 0.0, 0.0
    f = "{:.17g}".format
    rows = [
        "--------------------- MoorDyn Input File ------------------------------------",
        "helitow peer benchmark: towed cable (written by benchmarks/moordyn_peer.py)",
        "----------------------- LINE TYPES ------------------------------------------",
        "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
        "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
        " ".join(
            [
                "cable",
                f(line["diameter"]),
                f(line["mass_per_length"]),
                f(line["axial_stiffness"]),
                f(-abs(line["damping_ratio"])) if line["damping_ratio"] != 0 else "0",
                "0",
                f(line["drag_coefficient"]),
                f(line["added_mass_normal"]),
                f(line["tangential_drag_coefficient"]),
                f(line["added_mass_tangential"]),
            ]
        ),
        "---------------------- POINT PROPERTIES --------------------------------",
        "ID Type X Y Z Mass Volume CdA Ca",
        "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)",
        " ".join(["1", bottom_type] + [f(c) for c in bottom_md] + [f(pm), f(pv), f(pc), "0"]),
        " ".join(["2", "Coupled"] + [f(c) for c in top_md] + ["0", "0", "0", "0"]),
        "---------------------- LINES ----------------------------------------",
        "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
        "(#) (name) (#) (#) (m) (-) (-)",
        f"1 cable 1 2 {f(line['length'])} {int(n_elements)} -",
        "---------------------- OPTIONS -----------------------------------------",
        "0 writeLog",
        f"{f(dt)} dtM",
        "RK4 tScheme",
        f"{f(gravity)} g",
        f"{f(water_density)} WtrDnsty",
        f"{f(water_depth)} WtrDpth",
        "1 disableOutput",
        "1 disableOutTime",
    ]
    if ic != "none":
        rows += [
            f"{'1' if ic == 'dynamic' else '0'} ICgenDynamic",
            "1.0 dtIC",
            f"{f(ic_tmax)} TmaxIC",
            f"{f(ic_thresh)} threshIC",
        ]
    rows.append("------------------------- need this line --------------------------------------")
    return "\n".join(rows) + "\n"


def run_tow(
    n_elements: int,
    dt: float,
    t_end: float,
    speed: float,
    *,
    top=(0.0, 0.0, -50.0),
    bottom_mode: str = "point",
    bottom_start=None,
    line: dict | None = None,
    point_mass: float = 450.0,
    point_volume: float = 0.0982,
    point_cda: float = 0.049,
    water_depth: float = 1000.0,
    coupling_dt: float | None = None,
    ic: str = "static",
    ic_tmax: float = 200.0,
    ic_thresh: float = 1e-5,
    average_s: float = 5.0,
    gravity: float = GRAVITY,
    water_density: float = WATER_DENSITY,
    quiet: bool = True,
) -> dict:
    """Tow one cable in MoorDyn (RK4, dtM = dt) and report timing and end loads.

    The top end is a MoorDyn coupled point moving at (speed, 0, 0) NED from ``top``.

    Parameters
    ----------
    n_elements : number of line segments N [-]
    dt : MoorDyn internal RK4 step dtM [s]
    t_end : simulated time after the initial condition [s]
    speed : tow speed along +x (north) [m/s]
    top : NED start position of the top (coupled) point [m]; z = -50 is 50 m above the sea
    bottom_mode : ``"point"`` - lower end is a free point (``point_mass`` [kg],
        ``point_volume`` [m^3], ``point_cda`` [m^2], no added mass), the structure of
        helitow's cable + sonar; ``"fixed_tow"`` - lower end is a coupled point moving
        with the same velocity from ``bottom_start``: the cable towed between two
        prescribed ends.
    bottom_start : NED start position of the lower end [m].  Default: straight below
        ``top``, at L0 (fixed_tow) or at L0 stretched by the estimated hanging tension
        (point).
    line : overrides of :data:`DEFAULT_LINE` (keys ``length`` [m], ``diameter`` [m],
        ``mass_per_length`` [kg/m], ``axial_stiffness`` [N], ``damping_ratio`` [-],
        ``drag_coefficient`` [-], ``tangential_drag_coefficient`` [-],
        ``added_mass_normal`` [-], ``added_mass_tangential`` [-])
    water_depth : seabed depth [m] (keep it below everything: no seabed contact wanted)
    coupling_dt : time per MoorDyn ``Step`` call [s], rounded to a multiple of dt;
        default 0.5 s (large, so that Python overhead is negligible in ``wall_s``)
    ic : ``"static"`` (MoorDyn's stationary IC solver, at rest, from the positions
        above), ``"dynamic"`` (MoorDyn's legacy dynamic relaxation), ``"none"``
        (``Init_NoIC``: MoorDyn's initial line profile between the two ends, i.e. a
        straight line when the ends are L0 or more apart).  The IC is always computed
        with the points at rest; the tow starts impulsively at t = 0.
    ic_tmax, ic_thresh : MoorDyn ``TmaxIC`` [s] and ``threshIC`` [m/s^2 for the
        stationary solver]
    average_s : window at the end of the run over which forces are averaged [s]
    gravity [m/s^2], water_density [kg/m^3] : environment
    quiet : capture MoorDyn's console output (returned as ``moordyn_log``)

    Returns
    -------
    dict with
        ``wall_s`` [s] time spent inside the MoorDyn ``Step`` calls only,
        ``sim_s`` [s] simulated time, ``n_steps`` [-] internal RK4 steps,
        ``ns_per_segment_eval`` [ns] = wall_s*1e9/(n_steps*4*N),
        ``ns_per_segment_eval_cpu`` [ns]: the same from this thread's CPU time (what a
        loaded machine gives to other processes does not count),
        ``sim_s_per_wall_s`` [-],
        ``top_force`` [N] (3,) NED force of the cable on the top point, averaged over
        the last ``average_s`` (MoorDyn's coupled-point force: end-segment tension +
        the top end node's half-segment weight and drag),
        ``top_force_std`` [N] (3,) standard deviation over that window,
        ``top_force_last`` [N] (3,) value at t_end,
        ``top_tension`` [N] (3,) spring+damper force of the top segment on the top
        point (no end-node lumping), averaged like ``top_force``,
        ``bottom_force`` [N] (3,) NED force of the cable on the lower point (line end
        node net force: tension + half-segment weight, buoyancy and drag), averaged,
        ``bottom_tension`` [N] (3,) spring+damper force of the lowest segment on the
        lower point, averaged,
        ``bottom_position`` [m] (3,) NED at t_end, ``top_position`` [m] (3,) NED at t_end,
        ``node_positions`` [m] (N+1, 3) NED at t_end, row 0 = top, row N = lower end,
        ``node_velocities`` [m/s] (N+1, 3) NED at t_end,
        ``t`` [s] (K,) coupling-step times, ``top_force_series`` [N] (K, 3),
        ``bottom_force_series`` [N] (K, 3), ``bottom_position_series`` [m] (K, 3),
        ``settings`` dict of what was used (dt, coupling_dt, n_sub, ic, ...),
        ``moordyn_log`` str, MoorDyn's console output (Create/Init/Close).
    """
    import moordyn

    if bottom_mode not in ("point", "fixed_tow"):
        raise ValueError(f"bottom_mode must be 'point' or 'fixed_tow', not {bottom_mode!r}")
    if ic not in ("static", "dynamic", "none"):
        raise ValueError(f"ic must be 'static', 'dynamic' or 'none', not {ic!r}")
    n = int(n_elements)
    if n < 1 or dt <= 0 or t_end <= 0:
        raise ValueError("need n_elements >= 1, dt > 0, t_end > 0")

    ln = dict(DEFAULT_LINE)
    if line:
        unknown = set(line) - set(DEFAULT_LINE)
        if unknown:
            raise ValueError(f"unknown line keys: {sorted(unknown)}")
        ln.update(line)

    top0 = np.asarray(top, dtype=float)
    vel = np.array([float(speed), 0.0, 0.0])
    if bottom_start is None:
        L0 = ln["length"]
        if bottom_mode == "point":
            net_point = (point_mass - water_density * point_volume) * gravity
            w_cable = ln["mass_per_length"] * L0 * gravity
            strain = max(net_point + 0.5 * w_cable, 0.0) / ln["axial_stiffness"]
            L0 *= 1.0 + strain
        bot0 = top0 + np.array([0.0, 0.0, L0])
    else:
        bot0 = np.asarray(bottom_start, dtype=float)

    cdt_req = 0.5 if coupling_dt is None else float(coupling_dt)
    n_sub = max(1, int(round(cdt_req / dt)))
    n_couple = int(math.ceil(t_end / (n_sub * dt) - 1e-9))
    cdt = n_sub * dt
    # MoorDyn sub-steps a Step call as dt, dt, ... while the remainder is > 0; a float
    # round-off remainder would add one extra (tiny) RK4 step per call, so the call
    # length is shortened by a negligible 1e-10 relative (the last sub-step is
    # dt*(1 - n_sub*1e-10)).  The prescribed motion is recomputed exactly each call.
    cdt_call = cdt * (1.0 - 1e-10)
    n_steps = n_couple * n_sub
    sim_s = n_couple * cdt

    cpl_top = 1  # index of the top point in the coupled DOF vector
    with tempfile.TemporaryDirectory(prefix="helitow_moordyn_") as tmp:
        path = os.path.join(tmp, "tow.txt")
        logpath = os.path.join(tmp, "console.txt")
        with open(path, "w") as fh:
            fh.write(
                _input_file(
                    line=ln,
                    n_elements=n,
                    dt=dt,
                    bottom_type="Free" if bottom_mode == "point" else "Coupled",
                    bottom_md=_md(bot0),
                    top_md=_md(top0),
                    point_mass=point_mass,
                    point_volume=point_volume,
                    point_cda=point_cda,
                    water_depth=water_depth,
                    gravity=gravity,
                    water_density=water_density,
                    ic=ic,
                    ic_tmax=ic_tmax,
                    ic_thresh=ic_thresh,
                )
            )

        def coupled_state(t):
            """Coupled DOF vectors (MoorDyn frame) at time t [s]."""
            x_top = _md(top0 + vel * t)
            v_top = _md(vel)
            if bottom_mode == "fixed_tow":
                # MoorDyn orders coupled points by ID: point 1 (bottom) then 2 (top)
                return _md(bot0 + vel * t) + x_top, _md(vel) + v_top
            return x_top, v_top

        t_series, ftop_s, fbot_s, pbot_s, ttop_s, tbot_s = [], [], [], [], [], []
        wall = cpu = 0.0
        system = None
        try:
            with _capture_fd_output(logpath, quiet):
                system = moordyn.Create(path)
                x0, _ = coupled_state(0.0)
                zeros = [0.0] * len(x0)
                err = (moordyn.Init_NoIC if ic == "none" else moordyn.Init)(system, x0, zeros)
            if err != 0:
                raise RuntimeError(f"MoorDyn Init failed with code {err}")
            if quiet:
                moordyn.SetVerbosity(system, moordyn.LEVEL_ERR)
            mline = moordyn.GetLine(system, 1)
            pbot = moordyn.GetPoint(system, 1)
            ptop = moordyn.GetPoint(system, 2)

            t = 0.0
            for k in range(n_couple):
                x, v = coupled_state(t)
                t0, c0 = time.perf_counter(), time.thread_time()
                f = moordyn.Step(system, x, v, t, cdt_call)
                wall += time.perf_counter() - t0
                cpu += time.thread_time() - c0
                t = (k + 1) * cdt
                if f is None:
                    raise RuntimeError(f"MoorDyn Step failed at t = {t:.3f} s")
                f = np.asarray(f, dtype=float)
                if not np.all(np.isfinite(f)):
                    raise FloatingPointError(
                        f"MoorDyn diverged at t = {t:.3f} s (N = {n}, dt = {dt} s)"
                    )
                ftop = f[3 * cpl_top : 3 * cpl_top + 3] if bottom_mode == "fixed_tow" else f[:3]
                t_series.append(t)
                ftop_s.append(_ned(ftop))
                fbot_s.append(_ned(moordyn.GetLineNodeForce(mline, 0)))
                pbot_s.append(_ned(moordyn.GetPointPos(pbot)))
                # segment tension vectors point from node i to i+1 (bottom -> top)
                ttop_s.append(-_ned(moordyn.GetLineNodeTen(mline, n)))
                tbot_s.append(_ned(moordyn.GetLineNodeTen(mline, 0)))

            nodes = np.array(
                [_ned(moordyn.GetLineNodePos(mline, i)) for i in range(n, -1, -1)]
            )
            node_vel = np.array(
                [_ned(moordyn.GetLineNodeVel(mline, i)) for i in range(n, -1, -1)]
            )
            top_pos = _ned(moordyn.GetPointPos(ptop))
        finally:
            if system is not None:
                with _capture_fd_output(logpath, quiet):
                    moordyn.Close(system)
        log = ""
        if os.path.exists(logpath):
            with open(logpath, errors="replace") as fh:
                log = fh.read()

    t_arr = np.asarray(t_series)
    window = t_arr >= t_arr[-1] - average_s - 1e-9
    ftop_a, fbot_a = np.asarray(ftop_s), np.asarray(fbot_s)
    ttop_a, tbot_a = np.asarray(ttop_s), np.asarray(tbot_s)
    return dict(
        wall_s=wall,
        sim_s=sim_s,
        n_steps=n_steps,
        ns_per_segment_eval=wall * 1e9 / (n_steps * 4 * n),
        ns_per_segment_eval_cpu=cpu * 1e9 / (n_steps * 4 * n),
        sim_s_per_wall_s=sim_s / wall if wall > 0 else float("inf"),
        top_force=ftop_a[window].mean(axis=0),
        top_force_std=ftop_a[window].std(axis=0),
        top_force_last=ftop_a[-1],
        top_tension=ttop_a[window].mean(axis=0),
        bottom_force=fbot_a[window].mean(axis=0),
        bottom_tension=tbot_a[window].mean(axis=0),
        bottom_position=np.asarray(pbot_s[-1]),
        top_position=top_pos,
        node_positions=nodes,
        node_velocities=node_vel,
        t=t_arr,
        top_force_series=ftop_a,
        bottom_force_series=fbot_a,
        bottom_position_series=np.asarray(pbot_s),
        settings=dict(
            n_elements=n,
            dt=dt,
            coupling_dt=cdt,
            n_sub=n_sub,
            t_end=sim_s,
            speed=float(speed),
            bottom_mode=bottom_mode,
            top_start=top0,
            bottom_start=bot0,
            ic=ic,
            time_scheme="RK4",
            line=ln,
            moordyn_BA=-abs(ln["damping_ratio"]),
            moordyn_version=_version(),
        ),
        moordyn_log=log,
    )


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("moordyn")
    except Exception:
        return "unknown"


def hover_top_tension(
    *,
    top_z: float = -50.0,
    line: dict | None = None,
    point_mass: float = 450.0,
    point_volume: float = 0.0982,
    gravity: float = GRAVITY,
    water_density: float = WATER_DENSITY,
) -> float:
    """Static top tension of a plumb line with a point at its end [N].

    Cable weight in air above the sea surface (no buoyancy), submerged weight below,
    plus the point's weight minus buoyancy; ``top_z`` is the NED top height [m]
    (negative = above the sea).  Stretch is neglected (its effect here is < 0.01 %).
    """
    ln = dict(DEFAULT_LINE)
    ln.update(line or {})
    L0, d, mp = ln["length"], ln["diameter"], ln["mass_per_length"]
    in_air = min(max(-top_z, 0.0), L0)
    wet = L0 - in_air
    area = math.pi * d * d / 4.0
    return gravity * (
        mp * in_air + (mp - water_density * area) * wet + point_mass - water_density * point_volume
    )


def critical_angle(
    speed: float,
    *,
    line: dict | None = None,
    gravity: float = GRAVITY,
    water_density: float = WATER_DENSITY,
) -> float:
    """Critical angle of a towed cable with normal drag only [rad] from the horizontal.

    cos(phi_c) = [-w/R + sqrt((w/R)^2 + 4)]/2, R = 0.5 rho Cd d V^2 [N/m],
    w = submerged weight per length [N/m].
    """
    ln = dict(DEFAULT_LINE)
    ln.update(line or {})
    d = ln["diameter"]
    w = (ln["mass_per_length"] - water_density * math.pi * d * d / 4.0) * gravity
    r = 0.5 * water_density * ln["drag_coefficient"] * d * speed**2
    a = w / r
    return math.acos((-a + math.sqrt(a * a + 4.0)) / 2.0)


if __name__ == "__main__":  # quick smoke run: python benchmarks/moordyn_peer.py
    if not available():
        sys.exit("moordyn is not installed: pip install moordyn numpy")
    for n_el, step in ((6, 0.005), (50, 0.001)):
        r = run_tow(n_el, step, 60.0, 0.0)
        print(
            f"N={n_el:3d} dt={step:g}: {r['ns_per_segment_eval']:.1f} ns/segment-eval, "
            f"{r['sim_s_per_wall_s']:.0f} sim s/wall s, top force {r['top_force']} N "
            f"(static {hover_top_tension():.2f} N)"
        )
