"""The command line, the examples and the README's code blocks."""

import csv
import pathlib
import re
import subprocess
import sys

import pytest
from helitow.cli import TOW_TRIM_COLUMNS, main

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_trim_writes_csv_and_three_plots(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["trim", "--speeds", "0,1,2,5,10", "--out", str(out)]) == 0
    with open(out / "tow_trim.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0].keys()) == TOW_TRIM_COLUMNS == (
        "speed_mps", "sonar_depth_m", "sonar_x_m", "sonar_pitch_deg", "wing_incidence_deg",
        "tension_x_n", "tension_z_n", "tension_n")
    assert [float(r["speed_mps"]) for r in rows] == [0, 1, 2, 5, 10]
    assert float(rows[0]["sonar_x_m"]) == pytest.approx(0.0, abs=1e-6)
    assert float(rows[-1]["sonar_x_m"]) < -100  # aft
    for r in rows:
        t = (float(r["tension_x_n"]) ** 2 + float(r["tension_z_n"]) ** 2) ** 0.5
        assert t == pytest.approx(float(r["tension_n"]), rel=1e-6)
    for name in ("fig5_cable_shapes.png", "fig6_sonar_pitch.png", "fig7_tension.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in out.iterdir() if p.name.startswith(".tmp")]


def test_trim_options_n_elements_config_depth(tmp_path):
    cfgf = tmp_path / "c.toml"
    cfgf.write_text("[flight]\naltitude = 40.0\n")
    out = tmp_path / "o"
    assert main(["trim", "--speeds", "10", "--out", str(out), "--n-elements", "12",
                 "--config", str(cfgf), "--depth", "20"]) == 0
    with open(out / "tow_trim.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert float(rows[0]["sonar_depth_m"]) == pytest.approx(20.0, abs=1e-6)
    assert float(rows[0]["wing_incidence_deg"]) != 0.0


@pytest.mark.parametrize("args, match", [
    (["trim", "--speeds", "1,x", "--out", "{out}"], "--speeds: expected comma-separated"),
    (["trim", "--speeds", "-1", "--out", "{out}"], "--speeds: every value must be"),
    (["trim", "--speeds", "1", "--out", "{out}", "--n-elements", "1"],
     "cable.n_elements: must be >= 2"),
    (["trim", "--speeds", "10", "--out", "{out}", "--depth", "150"], "not reachable"),
    (["trim", "--speeds", "1", "--out", "{out}", "--config", "{bad}"],
     "unknown key 'cable.lenght'"),
    (["trim", "--speeds", "1", "--out", "{out}", "--config", "{missing}"],
     "cannot read configuration file"),
])
def test_bad_input_exits_nonzero_with_one_line(tmp_path, capsys, args, match):
    bad = tmp_path / "bad.toml"
    bad.write_text("[cable]\nlenght = 3\n")
    out = tmp_path / "o"
    args = [a.format(out=out, bad=bad, missing=tmp_path / "none.toml") for a in args]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("helitow: error: ")
    assert re.search(match, err)
    assert not out.exists() or not any(out.iterdir())  # nothing half-written


def test_verbose_shows_the_residual_table(tmp_path, capsys):
    assert main(["trim", "--speeds", "10", "--out", str(tmp_path), "--depth", "150",
                 "--verbose"]) == 2
    assert "equation" in capsys.readouterr().err


def test_console_script_and_version():
    r = subprocess.run(["helitow", "--version"], capture_output=True, text=True, check=True)
    assert r.stdout.startswith("helitow ")
    r = subprocess.run(["helitow", "config"], capture_output=True, text=True, check=True)
    assert "[cable]" in r.stdout


@pytest.mark.parametrize("script", sorted((ROOT / "examples").glob("*.py")),
                         ids=lambda p: p.name)
def test_examples_run(script, tmp_path):
    r = subprocess.run([sys.executable, str(script), "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=1500)
    assert r.returncode == 0, r.stderr
    assert list(tmp_path.iterdir())


def readme_blocks():
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("i", range(len(readme_blocks())))
def test_readme_python_blocks_run(i, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(readme_blocks()[i], f"README block {i}", "exec"), {})
