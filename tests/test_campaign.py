"""Campaigns on a real dask.distributed cluster (127.0.0.1 only): rows, resume, failures,
Ctrl-C, a hand-started scheduler, bad input; the statistics and the envelope figure."""

import json
import math
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
from helitow import run_campaign
from helitow.campaign import RESULT_COLUMNS, load_campaign, statistics_table
from helitow.campaign_plots import plot_envelope
from helitow.cli import main
from helitow.maneuvers import lawnmower

distributed = pytest.importorskip("distributed")

#: A few seconds of a 90 deg turn's straight: the trims and 10 inverse steps per case.
SHORT = {"maneuver": "turn90", "duration": 2.0,
         "grid": {"speed": [9.0, 10.0], "radius": [150.0, 200.0]}}


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0")
    cl = distributed.Client(cluster)
    yield cl
    cl.close()
    cluster.close()


def _rows(df):
    return df.drop(columns=["wall_s"]).to_dict("records")


def test_four_cases_give_four_rows_and_a_rerun_computes_nothing(client, tmp_path, capsys):
    out = tmp_path / "o"
    df = run_campaign(SHORT, out, client=client)
    assert len(df) == 4 and df.attrs["computed"] == 4 and df.attrs["skipped"] == 0
    assert list(df.columns) == ["speed", "radius", *RESULT_COLUMNS]
    assert list(zip(df.speed, df.radius)) == [(9, 150), (9, 200), (10, 150), (10, 200)]
    assert set(df.verdict) <= {"feasible", "infeasible"}
    assert (df.t_end_s == 2.0).all() and (df.peak_power_kw > 1000).all()
    for name in ("cases.parquet", "cases.csv", "statistics.csv", "envelope.png",
                 "campaign.json"):
        assert (out / name).stat().st_size > 0
    assert len(list((out / "cases").glob("*.json"))) == 4
    assert not list(out.rglob(".tmp*"))
    pd.testing.assert_frame_equal(pd.read_parquet(out / "cases.parquet"), df,
                                  check_like=False)
    assert len(pd.read_csv(out / "cases.csv")) == 4
    capsys.readouterr()
    again = run_campaign(SHORT, out, client=client)
    assert again.attrs["computed"] == 0 and again.attrs["skipped"] == 4
    assert "4 already done, 0 to run" in capsys.readouterr().err
    pd.testing.assert_frame_equal(again, df)


def test_a_case_that_raises_is_recorded_and_the_rest_complete(client, tmp_path):
    camp = {"maneuver": "turn90", "duration": 1.0, "grid": {"depth": [30.0, 150.0]}}
    df = run_campaign(camp, tmp_path, client=client)
    assert len(df) == 2 and df.attrs["unresolved"] == 1
    ok, bad = df.iloc[0], df.iloc[1]
    assert ok.verdict in ("feasible", "infeasible") and ok.error == ""
    assert bad.verdict == "unresolved" and bad.error.startswith("TrimError: sonar depth 150")
    assert math.isnan(bad.sonar_error_max_m)
    stats = pd.read_csv(tmp_path / "statistics.csv")
    assert list(stats.p_unresolved) == [0.0, 1.0]
    # stored: the rerun does not try it again
    assert run_campaign(camp, tmp_path, client=client).attrs["computed"] == 0


def test_a_killed_campaign_resumes(client, tmp_path):
    """SIGINT after the first case: exit 130, the cluster shut down, what is done kept,
    the next run computes only the rest. (9 cases of 8 s: long enough that the campaign
    cannot finish between the first case's file and the signal; 6 cases of 1 s once did.)"""
    psutil = pytest.importorskip("psutil")
    (tmp_path / "c.toml").write_text(
        'maneuver = "turn90"\nduration = 8.0\n[grid]\nspeed = [9.0, 10.0, 11.0]\n'
        'radius = [150.0, 200.0, 250.0]\n')
    n = 9
    out = tmp_path / "o"
    # SIGINT at its default in the child: a test run started in the background (CI under
    # nohup ... &) has it ignored, the child would inherit that and Python keep it ignored
    p = subprocess.Popen([sys.executable, "-m", "helitow.cli", "campaign",
                          str(tmp_path / "c.toml"), "--out", str(out), "--workers", "2"],
                         stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        t0 = time.monotonic()
        while not list((out / "cases").glob("*.json")):
            assert p.poll() is None, p.stderr.read() if p.stderr else ""
            assert time.monotonic() - t0 < 300
            time.sleep(0.2)
        children = psutil.Process(p.pid).children(recursive=True)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 130, err
    assert "interrupted" in err and "run again to resume" in err
    _, alive = psutil.wait_procs(children, timeout=30)
    assert not alive  # the local cluster was shut down
    done = len(list((out / "cases").glob("*.json")))
    assert 1 <= done < n
    assert len(pd.read_csv(out / "cases.csv")) == done  # the tables of what is done
    df = run_campaign(tmp_path / "c.toml", out, client=client)
    assert len(df) == n and df.attrs["skipped"] == done
    assert df.attrs["computed"] == n - done


def _die_at_radius_150(case):
    """Kill the worker process running the 150 m case; run the others."""
    from helitow.campaign import run_case

    if case.axes["radius"] == 150.0:
        os._exit(3)
    return run_case(case)


def test_a_worker_that_dies_is_recorded_and_retried_by_the_next_run(client, tmp_path,
                                                                     monkeypatch):
    import cloudpickle
    import dask
    import helitow.campaign as campaign

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import us
    monkeypatch.setattr(campaign, "_RUNNER", _die_at_radius_150)
    camp = {"maneuver": "turn90", "duration": 1.0, "grid": {"radius": [150.0, 200.0]}}
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address="127.0.0.1:0")
    try:
        with distributed.Client(cluster) as c:
            df = run_campaign(camp, tmp_path, client=c)
    finally:
        cluster.close()
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert len(df) == 2  # the campaign went on; the cases the dead worker held are recorded
    died = df[df.error != ""]
    assert 150.0 in set(died.radius) and (died.verdict == "unresolved").all()
    assert died.error.str.startswith("worker: KilledWorker").all()
    for key in died.case:
        assert json.loads((tmp_path / "cases" / f"{key}.json").read_text())["retry"] is True
    monkeypatch.setattr(campaign, "_RUNNER", campaign.run_case)
    again = run_campaign(camp, tmp_path, client=client)
    assert again.attrs["computed"] == len(died) and again.attrs["skipped"] == 2 - len(died)
    assert set(again.verdict) <= {"feasible", "infeasible"} and (again.error == "").all()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_same_rows_on_a_hand_started_scheduler_and_workers(client, tmp_path):
    camp = {"maneuver": "turn90", "duration": 1.0, "turbulence": "moderate",
            "grid": {"speed": [10.0], "seed": [0, 1]}}
    local = run_campaign(camp, tmp_path / "local", client=client)
    env = dict(os.environ)
    sched_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file",
                               str(sched_file)], env=env, stderr=subprocess.DEVNULL)]
    try:
        t0 = time.monotonic()
        while not sched_file.exists():
            assert time.monotonic() - t0 < 60 and procs[0].poll() is None
            time.sleep(0.2)
        time.sleep(0.2)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen([sys.executable, "-m", "dask", "worker", address,
                                       "--nworkers", "1", "--nthreads", "1", "--host",
                                       "127.0.0.1", "--no-dashboard"], env=env,
                                      stderr=subprocess.DEVNULL))
        with distributed.Client(address, timeout="30s") as c:
            c.wait_for_workers(1, timeout=120)
        assert main(["campaign", _toml(tmp_path, camp), "--out", str(tmp_path / "remote"),
                     "--scheduler", address]) == 0
    finally:
        for p in reversed(procs):
            p.send_signal(signal.SIGTERM)
        for p in reversed(procs):
            try:
                p.wait(timeout=60)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    remote = pd.read_parquet(tmp_path / "remote" / "cases.parquet")
    assert len(remote) == 2 and remote.sonar_error_max_m.iloc[0] != remote.sonar_error_max_m.iloc[1]
    assert _rows(remote) == _rows(local)


def _toml(tmp_path, camp) -> str:
    """The dict campaigns of these tests as a TOML file."""
    lines = []
    for k, v in camp.items():
        if k != "grid":
            lines.append(f"{k} = {json.dumps(v)}")
    lines.append("[grid]")
    lines += [f'"{k}" = {json.dumps(v)}' for k, v in camp["grid"].items()]
    path = tmp_path / "campaign.toml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


@pytest.mark.parametrize("grid, match", [
    ({"speeed": [10.0]}, r"grid\.speeed: unknown axis.*did you mean 'speed'"),
    ({"cable.n_elemnts": [6, 8]}, r"grid\.cable\.n_elemnts = 6: unknown key "
                                  r"'cable\.n_elemnts'"),
    ({}, r"grid: empty"),
    ({"speed": [10.0, -5.0]}, r"grid\.speed = -5\.0: speed: must be > 0"),
    ({"speed": []}, r"grid\.speed: empty list"),
    ({"turbulence": ["strong"]}, r"grid\.turbulence: must be one of"),
    ({"angle_deg": [45.0]}, None),  # valid: checked by load_campaign below
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, grid, match):
    camp = {"maneuver": "turn90", "duration": 1.0, "grid": grid}
    if match is None:
        c = load_campaign(camp)
        assert c.cases[0].maneuver.segments[1].angle == pytest.approx(math.pi / 4)
        return
    out = tmp_path / "o"
    assert main(["campaign", _toml(tmp_path, camp), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("helitow: error: "), err
    assert pytest.importorskip("re").search(match, err), err
    assert not out.exists()


def test_an_unreachable_scheduler_is_one_line_exit_2(tmp_path, capsys):
    out = tmp_path / "o"
    address = f"tcp://127.0.0.1:{_free_port()}"
    assert main(["campaign", _toml(tmp_path, SHORT), "--out", str(out), "--scheduler",
                 address]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"helitow: error: --scheduler {address}")
    assert not out.exists()


def test_builtin_parameters_and_unknown_ones():
    c = load_campaign({"maneuver": {"builtin": "lawnmower", "legs": 2},
                       "grid": {"leg_length": [100.0, 200.0], "cable_length": [200.0]}})
    assert [x.maneuver.length for x in c.cases] == pytest.approx(
        [200 + 200 * math.pi, 400 + 200 * math.pi])
    assert c.cases[0].maneuver.cable_length == 200.0
    with pytest.raises(Exception, match="radius: not a parameter of the maneuver 'teardrop'"):
        load_campaign({"maneuver": "teardrop", "grid": {"radius": [100.0]}})
    # dotted keys: as quoted keys or as TOML sub-tables, and the seeds
    c = load_campaign({"maneuver": "turn90", "grid": {"environment": {"isa_deviation": [0, 20]},
                                                      "seeds": 3}})
    assert c.axis_names == ("environment.isa_deviation", "seed") and len(c.cases) == 6
    assert c.cases[-1].config.environment.isa_deviation == 20 and c.cases[-1].seed == 2
    assert len({x.key for x in c.cases}) == 6


def test_lawnmower_is_parallel_legs_joined_by_alternate_180_turns():
    m = lawnmower(speed=10.0, radius=100.0, legs=3, leg_length=500.0)
    kinds = [s.kind for s in m.segments]
    assert kinds == ["straight", "turn", "straight", "turn", "straight"]
    assert [math.degrees(s.angle) for s in m.segments if s.kind == "turn"] == [180.0, -180.0]
    assert m.length == pytest.approx(1500 + 2 * 100 * math.pi)
    assert m.heading_change == pytest.approx(0.0)
    end, psi = m.end
    assert end == pytest.approx([500.0, 400.0], abs=1e-9)  # two line spacings to the right
    assert lawnmower(legs=1).segments == (lawnmower(legs=1).segments[0],)
    with pytest.raises(Exception, match="legs"):
        lawnmower(legs=0)


def _synthetic(n_seeds=20):
    rng = np.random.default_rng(0)
    recs = []
    for speed in (8.0, 10.0):
        for radius in (150.0, 200.0, 300.0):
            for s in range(n_seeds):
                ok = not (speed == 10.0 and radius == 150.0 and s % 2)
                recs.append({"speed": speed, "radius": radius, "seed": s,
                             "verdict": "feasible" if ok else "infeasible",
                             "limiting_factor": "transmission_power" if ok else "bank",
                             **{c: float(rng.uniform(0, 2)) for c in (
                                 "sonar_error_max_m", "sonar_error_rms_m",
                                 "sonar_depth_error_max_m", "sonar_depth_error_rms_m",
                                 "power_margin_kw", "power_available_margin_kw",
                                 "oei_power_margin_kw")}})
    return pd.DataFrame(recs)


def test_statistics_are_percentiles_over_seeds_and_verdict_probabilities():
    df = _synthetic()
    df.loc[:19, "sonar_error_max_m"] = np.arange(1.0, 21.0)
    df.loc[5, "verdict"] = "unresolved"  # not in the error statistics
    st = statistics_table(df, ("speed", "radius", "seed"))
    assert len(st) == 6 and (st.n == 20).all()
    first = st.iloc[0]
    v = np.delete(np.arange(1.0, 21.0), 5)
    assert first.n_completed == 19
    assert first.sonar_error_max_m_p50 == pytest.approx(np.percentile(v, 50))
    assert first.sonar_error_max_m_p95 == pytest.approx(np.percentile(v, 95))
    assert first.sonar_error_max_m_max == 20.0
    assert first.p_unresolved == pytest.approx(0.05) and first.p_feasible == pytest.approx(0.95)
    mixed = st[(st.speed == 10.0) & (st.radius == 150.0)].iloc[0]
    assert mixed.p_feasible == 0.5 and mixed.p_infeasible == 0.5


def test_envelope_figures(tmp_path):
    df = _synthetic(4)
    axes = ("speed", "radius", "seed")
    fig = plot_envelope(df, statistics_table(df, axes), axes, title="t", total=24)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert len(texts) == 6 and any("feasible 50%" in t for t in texts)
    fig.savefig(tmp_path / "a.png")
    mc = _synthetic(20).query("speed == 8.0 and radius == 150.0").drop(
        columns=["speed", "radius"])
    fig = plot_envelope(mc, statistics_table(mc, ("seed",)), ("seed",), title="mc")
    assert "fraction of seeds" in fig.axes[0].get_ylabel()
    df3 = _synthetic(1).assign(turbulence="none")
    axes3 = ("speed", "radius", "turbulence", "seed")
    fig = plot_envelope(df3, statistics_table(df3, axes3), axes3, title="3")
    assert "turbulence = none" in fig.axes[0].get_title()


def test_the_package_does_not_import_the_campaign_below_it():
    root = pathlib.Path(__file__).resolve().parents[1] / "python" / "helitow"
    for f in root.glob("*.py"):
        if f.name in ("__init__.py", "cli.py", "campaign.py", "campaign_plots.py"):
            continue
        assert "campaign" not in f.read_text(), f.name
