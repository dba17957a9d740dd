"""Inverse simulation (seed §3): IS1 alone, IS2 alone, the loops, outputs and errors.
Short maneuvers only (the full teardrop is in the benchmark and an example)."""

import json
import math

import helitow
import helitow.plots
import numpy as np
import pytest
from helitow import inverse
from helitow.cli import main
from helitow.inverse import InverseResult, Is1, Is1State, Is2, Is2State
from helitow.maneuvers import Maneuver, Segment, load_maneuver

SHORT = """name = "short"
speed = 10.0
altitude = 50.0
[[segment]]
kind = "straight"
duration = 6.0
[[segment]]
kind = "turn"
radius = 300.0
angle_deg = 10.0
"""


@pytest.fixture(scope="module")
def short_path(tmp_path_factory):
    p = tmp_path_factory.mktemp("m") / "short.toml"
    p.write_text(SHORT)
    return p


# the seed's scheme: one IS1 target at ΔT1 with its tolerance, IS2 asked for v_J,des(t) on
# its own open-loop SM1
SEED = {"is1_method": "seed", "is1_preview": False, "is2_blend": 0.0, "is1_targets": [7.0],
        "tol_is1": 0.5}


@pytest.fixture(scope="module")
def runs(cfg, short_path):
    man = load_maneuver(short_path)
    return {name: inverse.inverse_simulate(cfg.replace(inverse=kw), man)
            for name, kw in (("all", {}), ("seed", SEED),
                             ("no_guidance", {**SEED, "guidance": False}),
                             ("no_attitude", {**SEED, "attitude_feedback": False}))}


def _is1_only(cfg, man, duration):
    """IS1 alone on SM2 from the tow trim: the sonar's own tracking error [m]."""
    tow = helitow.trim_tow(cfg, man.speed)
    man = man.with_depth(tow.sonar_depth)
    lay = helitow.sm2_layout(cfg.cable.n_elements)
    shift = np.array([*man.start]) - tow.state[lay.sonar_position][:2]
    xs = lay.translate(tow.state, shift)
    rj = tow.nodes[0].copy()
    rj[:2] += shift
    st = Is1State(t=0.0, xs=xs, rj=rj, u=np.array([man.speed, 0.0]))
    opt = cfg.inverse
    is1 = Is1(cfg, man, dt_sm2=cfg.simulation.dt)
    err = []
    for k in range(int(round(duration / opt.dt))):
        out = is1.step(st)
        st = Is1State(t=(k + 1) * opt.dt, xs=out.xs, rj=out.rj, u=out.u)
        des, _, _ = man.sample(st.t)
        err.append(np.hypot(*(out.xs[lay.sonar_position][:2] - des[:2])))
    return np.array(err)


def test_is1_alone_tracks_a_straight_line_and_a_turn(cfg):
    straight = Maneuver(speed=10.0, segments=(Segment.straight(20.0),))
    assert _is1_only(cfg, straight, 10.0).max() < 0.5  # the IS1 tolerance
    turn = Maneuver(speed=10.0, segments=(Segment.straight(2.0),
                                          Segment.turn(300.0, angle_deg=20.0)))
    e = _is1_only(cfg, turn, 12.0)
    assert e.max() < 1.0, e.max()


def test_is2_alone_tracks_a_velocity_step(cfg):
    """SM1 alone, loaded by the 10 m/s tow tension: commanded suspension-point velocity
    steps from 10 to 11 m/s; each IS2 solution reaches it at the end of ΔT2, at zero
    sideslip, and the helicopter follows."""
    tow, tr = helitow.trim(cfg, 10.0)
    opt = cfg.inverse
    is2 = Is2(cfg, tr.period)
    st = Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy())
    v_com = np.array([11.0, 0.0, 0.0])
    for k in range(15):
        st = is2.step(st, v_com, tow.tension).next_state((k + 1) * opt.dt)
    vj = is2.hook_velocity(st.xh)
    assert np.abs(vj - v_com).max() < 0.2
    assert abs(st.xh[1]) < 0.05  # no sideslip velocity
    assert st.uh[2] > tr.controls[2]  # more forward cyclic to speed up


def test_default_scheme_tracks_closely(runs):
    """IS1 ahead of IS2 by ΔT2, several IS1 targets: the suspension point stays within a
    fraction of a metre of its IS1 path."""
    full = runs["all"]
    assert full.success
    assert full.sonar_error.max() < 0.6 and full.hook_error.max() < 0.5


def test_loops_reproduce_the_papers_story(runs):
    """The seed's scheme: guidance keeps the suspension point on its IS1 path; without it
    the error grows to metres; without attitude feedback the coupled run departs further."""
    full, ng, na = runs["seed"], runs["no_guidance"], runs["no_attitude"]
    assert full.success
    assert full.sonar_error.max() < 0.6 and full.hook_error.max() < 1.0
    assert ng.hook_error.max() > 2.0 * full.hook_error.max()
    assert na.hook_error.max() > 3.0 * full.hook_error.max()


def test_outputs_and_exact_round_trip(runs, tmp_path):
    res = runs["all"]
    path = tmp_path / "r.npz"
    res.save(path)
    back = helitow.load_result(path)
    assert isinstance(back, InverseResult)
    for k in res.arrays:
        np.testing.assert_array_equal(back.arrays[k], res.arrays[k])
    assert back.metadata == res.metadata
    s = res.summary()
    assert s["verdict"] == "feasible" and s["complete"]
    assert s["peak_power_kw"] > 500 and s["peak_tension_n"] > 5000
    assert set(s["controls"]) == {"collective_root", "collective_075", "lateral_cyclic",
                                  "longitudinal_cyclic", "tail_rotor"}
    header = res.timeseries_csv().splitlines()[0].split(",")
    for col in ("t_s", "sonar_x_m", "sonar_y_m", "sonar_z_m", "sonar_x_des_m", "sonar_y_des_m",
                "sonar_z_des_m", "hook_x_m", "hook_y_m", "hook_z_m", "hook_x_des_m",
                "hook_y_des_m", "hook_z_des_m", "theta0_mr_deg", "a1s_deg", "b1s_deg",
                "theta0_tr_deg", "phi_deg", "theta_deg", "psi_deg", "tension_n", "power_kw"):
        assert col in header
    for which in helitow.plots.INVERSE_PLOTS:
        fig = res.plot(which)
        assert fig._suptitle is not None or all(a.get_title() for a in fig.axes)
        assert all(a.get_xlabel() for a in fig.axes[-1:])


def test_turbulence_same_seed_same_result(cfg, short_path):
    man = load_maneuver(short_path)
    a = inverse.inverse_simulate(cfg, man, turbulence="moderate", seed=3, duration=2.0)
    b = inverse.inverse_simulate(cfg, man, turbulence="moderate", seed=3, duration=2.0)
    c = inverse.inverse_simulate(cfg, man, turbulence="moderate", seed=4, duration=2.0)
    np.testing.assert_array_equal(a.arrays["x"], b.arrays["x"])
    assert not np.array_equal(a.arrays["x"], c.arrays["x"])
    assert np.abs(a.arrays["gust"]).max() > 0.1


def test_cli_run_writes_outputs(short_path, tmp_path):
    out = tmp_path / "o"
    assert main(["run", str(short_path), "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["controls.png", "errors.png", "euler.png", "paths.png", "profile.png",
                     "result.npz", "summary.json", "tension.png", "timeseries.csv"]
    s = json.loads((out / "summary.json").read_text())
    assert s["verdict"] in helitow.verdict.VERDICTS and "sonar_error_rms_m" in s


def test_cli_bad_maneuver_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('speed = 10.0\naltitude = 50.0\n[[segment]]\nkind = "turn"\nradius = -3.0\n'
                   'angle_deg = 10.0\n')
    out = tmp_path / "o"
    assert main(["run", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("helitow: error: ") and "radius" in err and err.count("\n") == 1
    assert not out.exists()


def test_non_converging_step_stops_with_time_and_cause_and_keeps_results(cfg, short_path,
                                                                        tmp_path, capsys):
    """IS2 allowed one Newton iteration at an unreachable tolerance: the run stops at the
    step that failed, names it, and keeps (and writes) what was computed before."""
    bad = cfg.replace(inverse={"max_iter_is2": 1, "tol_is2": 1e-12})
    res = inverse.inverse_simulate(bad, load_maneuver(short_path))
    assert not res.success
    assert res.message.startswith("stopped at t = ") and "IS2 did not converge" in res.message
    assert res.t.size >= 1 and np.all(np.isfinite(res.arrays["x"]))
    s = res.summary()
    # a numerical failure, never reported as a physical verdict
    assert not s["complete"] and s["verdict"] == "unresolved"
    assert s["failure"]["step"] == "IS2" and s["failure"]["residual"] > 1e-12
    assert s["failure"]["hint"] and s["failure"]["t_s"] == pytest.approx(res.t[-1])
    assert any("numerical failure" in r for r in s["reasons"])
    cfgf = tmp_path / "c.toml"
    cfgf.write_text("[inverse]\nmax_iter_is2 = 1\ntol_is2 = 1e-12\n")
    out = tmp_path / "o"
    assert main(["run", str(short_path), "--out", str(out), "--config", str(cfgf)]) == 1
    err = capsys.readouterr().err
    assert "IS2 did not converge" in err and "partial results written" in err
    assert not json.loads((out / "summary.json").read_text())["complete"]
    assert helitow.load_result(out / "result.npz").message == res.message


def test_diverging_coupled_run_names_time_block_and_state(cfg, short_path, monkeypatch):
    """The coupled model flown at 25 ms, above the rotor's and the cable's stable steps
    (the step guard bypassed): the run stops with the time, the block and the state that
    went non-finite, and keeps the finite part."""
    monkeypatch.setattr(inverse, "coupled_step", lambda c, dt, v: dt / 8)
    monkeypatch.setattr(inverse, "check_step", lambda c, dt, v: None)
    monkeypatch.setattr(helitow.coupled, "check_step", lambda c, dt, v: None)
    res = inverse.inverse_simulate(cfg, load_maneuver(short_path))
    assert not res.success
    assert res.message.startswith("stopped at t = ")
    assert "coupled simulation diverged at t = " in res.message, res.message
    import re

    assert re.search(r"(heli|cable|sonar) state '\w+' \(index \d+\) became non-finite",
                     res.message), res.message
    assert np.all(np.isfinite(res.arrays["x"]))
    s = res.summary()
    assert s["verdict"] == "unresolved" and s["failure"]["step"] == "coupled"


def test_callback_interrupt_keeps_partial_result(cfg, short_path):
    def stop(t, t_end):
        if t >= 1.0 - 1e-9:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as ei:
        inverse.inverse_simulate(cfg, load_maneuver(short_path), callback=stop)
    res = ei.value.result
    assert not res.success and res.message.startswith("interrupted at t = 1.0 s")
    assert res.t[-1] == pytest.approx(1.0)
    assert res.status == "interrupted" and res.summary()["verdict"] == "incomplete"


def test_ctrl_c_on_the_command_line_writes_partial_results(tmp_path):
    """A real SIGINT to `helitow run` once its progress bar shows (on a terminal): exit 130,
    the outputs written and marked incomplete, no temporary files left."""
    import os
    import pty
    import select
    import signal
    import subprocess
    import sys
    import time

    long = tmp_path / "long.toml"
    long.write_text('speed = 10.0\naltitude = 50.0\n[[segment]]\nkind = "straight"\n'
                    'duration = 120.0\n')
    out = tmp_path / "o"
    master, slave = pty.openpty()
    # the default SIGINT action in the child: a shell's background job (and so a CI runner)
    # may start with SIGINT ignored, and Python then installs no KeyboardInterrupt handler
    proc = subprocess.Popen([sys.executable, "-m", "helitow.cli", "run", str(long), "--out",
                             str(out)], stdout=subprocess.DEVNULL, stderr=slave,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    os.close(slave)
    seen = b""
    deadline = time.monotonic() + 120.0
    try:
        while b"%" not in seen and time.monotonic() < deadline:
            if select.select([master], [], [], 1.0)[0]:
                seen += os.read(master, 4096)
        assert b"%" in seen, seen
        proc.send_signal(signal.SIGINT)
        stop = time.monotonic() + 120.0
        while proc.poll() is None and time.monotonic() < stop:  # keep draining the pty, or
            if select.select([master], [], [], 0.5)[0]:         # the child blocks writing
                try:
                    seen += os.read(master, 4096)
                except OSError:
                    break
        rc = proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    assert rc == 130, seen.decode(errors="replace")[-3000:]
    s = json.loads((out / "summary.json").read_text())
    assert not s["complete"] and s["message"].startswith("interrupted at t = ")
    assert 0.0 < s["t_end_s"] < 120.0
    assert not [p for p in out.iterdir() if p.name.startswith(".tmp")]
    res = helitow.load_result(out / "result.npz")
    assert not res.success and res.t[-1] == pytest.approx(s["t_end_s"])


def test_load_result_in_a_fresh_process_gives_the_inverse_result(runs, tmp_path):
    import subprocess
    import sys

    path = tmp_path / "r.npz"
    runs["all"].save(path)
    code = ("import helitow, sys; r = helitow.load_result(sys.argv[1]); "
            "print(type(r).__name__, r.sonar_error.max())")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                         text=True, check=True).stdout.split()
    assert out[0] == "InverseResult"
    assert float(out[1]) == pytest.approx(runs["all"].sonar_error.max(), rel=1e-12)


def test_coupled_step_is_chosen_stable_and_an_unstable_one_is_refused(cfg):
    """The coupled RK4 step divides δt, is below T/36 and the cable's stable step, and
    shrinks with N (the cable's highest mode ω_n = 2(N/L0)√(EA/m′)); asking for a step
    above the limit is a ConfigError naming it."""
    from helitow.coupled import coupled_initial_state, coupled_step, simulate_coupled
    from helitow.errors import ConfigError

    steps = {n: coupled_step(cfg.replace(cable={"n_elements": n}), 0.2, 10.0)
             for n in (6, 24, 96)}
    period = 2.0 * math.pi / (4 * cfg.helicopter.main_rotor.omega)
    assert steps[6] == steps[24] > steps[96]  # the rotor's T/36 rules up to N ~ 40
    for n, dt in steps.items():
        assert abs(0.2 / dt - round(0.2 / dt)) < 1e-9 and dt <= period / 36
        c = cfg.cable
        wn = 2.0 * n / c.length * math.sqrt(c.axial_stiffness / c.mass_per_length)
        assert dt < 2.0 / wn
    tow, tr = helitow.trim(cfg, 10.0)
    x0 = coupled_initial_state(cfg, tow, tr)
    with pytest.raises(ConfigError, match=r"dt = 0\.02 s is above the stable RK4 step"):
        simulate_coupled(cfg, x0, tr.controls, 0.2, dt=0.02)
    simulate_coupled(cfg, x0, tr.controls, 0.2, dt=steps[6])  # the chosen one runs


def test_the_run_starts_in_equilibrium_with_the_hook_at_the_altitude(cfg):
    """Straight flight from the coupled start: the sonar holds its trim depth and the hook
    the configured altitude (the helicopter is placed on the SM2 trim's suspension point;
    its dynamics do not depend on its position)."""
    man = Maneuver(speed=8.0, altitude=40.0, segments=(Segment.straight(10.0),))
    res = inverse.inverse_simulate(cfg, man)
    assert res.success
    np.testing.assert_allclose(-res.hook[2], 40.0, atol=0.02)
    assert np.abs(res.sonar_depth_error).max() < 0.02
    assert res.sonar_error.max() < 0.02


def test_cli_exit_status_and_report_follow_the_verdict(short_path, tmp_path, capsys):
    """A limit exceeded: exit 3, the verdict and the violated limit on the terminal and in
    summary.json, the plots marked (the run itself completed)."""
    cfgf = tmp_path / "c.toml"
    cfgf.write_text("[limits]\nbank_max = 0.01745\n")
    out = tmp_path / "o"
    assert main(["run", str(short_path), "--out", str(out), "--config", str(cfgf)]) == 3
    printed = capsys.readouterr().out
    assert "infeasible" in printed and "limit exceeded: bank" in printed
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] and s["verdict"] == "infeasible" and s["violations"][0]["limit"] == "bank"


def test_ctrl_c_while_waiting_on_the_worker_leaves_it_usable():
    """A SIGINT while the main thread waits for the worker (numerics.wait) comes as a
    KeyboardInterrupt only once the worker's result is in: the future's lock is never left
    held (the worker then blocked in set_result and the process hung at exit)."""
    import os
    import signal
    import threading
    import time

    from helitow.numerics import submit, wait

    fut = submit(time.sleep, 0.5)
    timer = threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        wait(fut)
    timer.join()
    assert fut.done() and time.monotonic() - t0 >= 0.45  # raised after the result came
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert wait(submit(sum, [1, 2, 3])) == 6  # and the worker still runs
