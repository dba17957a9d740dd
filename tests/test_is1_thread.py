"""IS1 in a thread of its own (``[inverse] is1_thread``): the same IS1 steps from the same
states as in the main thread, so the same run to the bit; a failure stops the run at the
step it would have stopped at; the thread ends with the run, or when the simulator is
dropped. Short runs."""

import gc
import threading
import time

import numpy as np
import pytest
from helitow import is1, maneuvers
from helitow.errors import InverseError
from helitow.inverse import InverseSimulator, inverse_simulate

DURATION = 6.0
SEED = {"is1_method": "seed", "is1_preview": False, "is2_blend": 0.0, "is1_targets": [7.0],
        "tol_is1": 0.5}


@pytest.fixture(scope="module")
def turn():
    return maneuvers.teardrop()


def _is1_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == "helitow-is1"]


def _no_is1_thread_within(seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if not any(t.is_alive() for t in _is1_threads()):
            return True
        time.sleep(0.02)
    return False


@pytest.mark.parametrize("kw", [{}, SEED], ids=["rhgn", "seed"])
def test_is1_in_its_thread_gives_the_same_run_to_the_bit(cfg, turn, kw):
    runs = {on: inverse_simulate(cfg.replace(inverse={**kw, "is1_thread": on}), turn,
                                 duration=DURATION) for on in (True, False)}
    a, b = runs[True], runs[False]
    assert a.success and b.success, (a.message, b.message)
    for k in ("x", "controls", "sonar_is1", "hook_des", "tension", "is1_iter"):
        np.testing.assert_array_equal(a.arrays[k], b.arrays[k], err_msg=k)
    assert "is1_wait_s" in a.metadata["profile"] and "is1_wait_s" not in b.metadata["profile"]
    assert a.metadata["profile"]["is1_s"] > 0.0
    assert _no_is1_thread_within(5.0)


def test_with_the_sonar_guidance_is1_stays_in_step(cfg, turn):
    """The sonar guidance feeds the coupled sonar into IS1: no thread of its own."""
    sim = InverseSimulator(cfg.replace(inverse={"sonar_guidance_gain": 0.2}), turn,
                           duration=0.4)
    assert sim._is1_feed is None
    assert sim.run().success


@pytest.mark.parametrize("error", [InverseError, RuntimeError])
def test_an_is1_failure_in_its_thread_stops_where_it_would_have(cfg, turn, monkeypatch,
                                                                 error):
    """IS1 made to fail from t = 2 s: the run stops at the same step with the same message
    either way (an InverseError ends it as a failure; any other error is raised in the
    main thread, not lost with the thread)."""
    step = is1.Is1Rhgn.step

    def failing(self, st, sonar_error=None):
        if st.t >= 2.0 - 1e-9:
            raise error(f"IS1 made to fail at t = {st.t:.1f} s")
        return step(self, st, sonar_error)

    monkeypatch.setattr(is1.Is1Rhgn, "step", failing)
    out = {}
    for on in (True, False):
        c = cfg.replace(inverse={"is1_thread": on})
        if error is InverseError:
            out[on] = inverse_simulate(c, turn, duration=DURATION)
        else:
            with pytest.raises(RuntimeError, match="IS1 made to fail at t = 2.0 s") as e:
                inverse_simulate(c, turn, duration=DURATION)
            out[on] = str(e.value)
    if error is InverseError:
        a, b = out[True], out[False]
        assert not a.success and a.message == b.message
        assert "IS1 made to fail at t = 2.0 s" in a.message
        # the preview: IS1's step at 2.0 s is needed by the inverse step at 2.0 - ΔT2
        assert a.t[-1] == pytest.approx(2.0 - cfg.inverse.settle_is2)
        np.testing.assert_array_equal(a.arrays["x"], b.arrays["x"])
    assert _no_is1_thread_within(5.0)


def test_the_is1_thread_ends_when_the_run_is_interrupted_or_dropped(cfg, turn):
    sim = InverseSimulator(cfg, turn, duration=DURATION)
    sim.step()
    sim.interrupt()
    assert _no_is1_thread_within(5.0)
    sim = InverseSimulator(cfg, turn, duration=DURATION)
    sim.step()
    sim.step()
    assert any(t.is_alive() for t in _is1_threads())
    del sim
    gc.collect()
    assert _no_is1_thread_within(5.0)


def test_the_interpreter_exits_with_a_simulator_left_mid_run(tmp_path):
    """The IS1 thread is not a daemon (it must not be killed inside a Rust call), so it
    ends by itself when the main thread has ended: a program that leaves a simulator
    mid-run, still referenced, exits at once and cleanly."""
    import subprocess
    import sys

    script = tmp_path / "left.py"
    script.write_text(
        "import helitow\n"
        "from helitow import inverse, maneuvers\n"
        "SIM = inverse.InverseSimulator(helitow.load_config(), maneuvers.teardrop(),\n"
        "                               duration=60.0)\n"
        "SIM.step()\n"
        "SIM.step()\n"
        "print('left mid-run')\n")
    t0 = time.monotonic()
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "left mid-run" and not done.stderr
    assert time.monotonic() - t0 < 60.0
