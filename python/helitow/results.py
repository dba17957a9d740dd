"""Result objects: ``t`` and time-last arrays with labels, derived outputs, success/message,
metadata, exact save/load (``.npz``, written atomically) and ``.plot()``."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from .config import Config, load_config
from .states import coupled_layout, sm2_layout
from .uh60 import collective_at_075
from .verdict import LIMIT_NAMES, assess, power_available

__all__ = ["Result", "TowResult", "InverseResult", "load_result", "atomic_write", "csv_text"]


def csv_text(columns: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """A CSV table (header ``columns``, then ``rows`` of formatted cells, "\n" line ends)
    as text, the one writer of every CSV the package produces."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    w.writerows(rows)
    return buf.getvalue()


def _umask() -> int:
    """The process's umask (read without changing it where the OS allows)."""
    try:  # Linux: no window in which the umask is changed
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], object]) -> None:
    """Call ``write(tmp_path)`` then move the file onto ``path`` in one step, so that a
    reader never sees a half-written file (the temporary is removed on error).

    The file gets the mode a plain ``open(path, "w")`` would give it, ``0o666 & ~umask``
    (the temporary file is created private, 0600, and opened up only once complete).
    """
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    suffix = os.path.splitext(path)[1]
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=suffix, dir=directory)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


_REGISTRY: dict[str, type[Result]] = {}


class Result:
    """A time history. ``t`` is (n_t,) [s]; each array in ``arrays`` is time-last with its
    row labels in ``labels``; ``success``/``message`` say how the run ended; ``metadata``
    holds the version, the configuration, the step and anything needed to reproduce it."""

    kind = "result"

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        _REGISTRY[cls.kind] = cls

    def __init__(self, t, arrays: dict[str, np.ndarray], labels: dict[str, tuple[str, ...]],
                 *, success: bool = True, message: str = "", metadata: dict | None = None):
        self.t = np.asarray(t, dtype=float)
        self.arrays = {k: np.asarray(v) for k, v in arrays.items()}
        self.labels = {k: tuple(v) for k, v in labels.items()}
        self.success = bool(success)
        self.message = message
        self.metadata = dict(metadata or {})
        for k, a in self.arrays.items():
            if a.shape[-1] != self.t.shape[0]:
                raise ValueError(f"array '{k}' is not time-last: {a.shape} vs {self.t.shape}")

    def __repr__(self) -> str:
        span = f"t = {self.t[0]:.3g} … {self.t[-1]:.3g} s" if self.t.size else "empty"
        return (f"{type(self).__name__}({span}, {self.t.size} samples, success={self.success}"
                f"{', ' + repr(self.message) if self.message else ''})")

    def get(self, array: str, label: str) -> np.ndarray:
        """One labelled row of an array, e.g. ``res.get("x", "sonar.z_e")``."""
        return self.arrays[array][self.labels[array].index(label)]

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write everything to a ``.npz`` file (atomically); ``load_result`` reads it back
        exactly."""
        header = {
            "kind": self.kind,
            "labels": self.labels,
            "success": self.success,
            "message": self.message,
            "metadata": self.metadata,
        }
        payload: dict[str, Any] = {f"array_{k}": v for k, v in self.arrays.items()}

        payload["t"] = self.t
        payload["header"] = np.array(json.dumps(header))

        def write(tmp: str) -> None:
            with open(tmp, "wb") as fh:
                np.savez(fh, **payload)

        atomic_write(path, write)

    def to_pandas(self, array: str = "x"):
        """A DataFrame of one array indexed by time (pandas imported lazily)."""
        import pandas as pd

        return pd.DataFrame(self.arrays[array].T, index=pd.Index(self.t, name="t_s"),
                            columns=list(self.labels[array]))


def load_result(path: str | os.PathLike[str]) -> Result:
    """Read a result written by ``Result.save``."""
    with np.load(os.fspath(path), allow_pickle=False) as data:
        header = json.loads(str(data["header"]))
        arrays = {k[len("array_"):]: data[k] for k in data.files if k.startswith("array_")}
        t = data["t"]
    cls = _REGISTRY.get(header["kind"], Result)
    obj = cls.__new__(cls)
    Result.__init__(obj, t, arrays, header["labels"], success=header["success"],
                    message=header["message"], metadata=header["metadata"])
    return obj


class TowResult(Result):
    """Forward simulation of SM2 (cable + sonar) with a prescribed suspension-point path.

    Arrays: ``x`` (the SM2 state, labels ``helitow.sm2_state_names(N)``),
    ``suspension_force`` (force of the cable on the suspension point, NED [N]),
    ``suspension_position`` (NED [m])."""

    kind = "tow"

    @property
    def x(self) -> np.ndarray:
        return self.arrays["x"]

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.labels["x"]

    @property
    def n_elements(self) -> int:
        return int(self.metadata["n_elements"])

    @property
    def suspension_force(self) -> np.ndarray:
        """(3, n_t) force the cable exerts on the suspension point, NED [N]."""
        return self.arrays["suspension_force"]

    @property
    def suspension_position(self) -> np.ndarray:
        """(3, n_t) suspension point, NED [m]."""
        return self.arrays["suspension_position"]

    @property
    def tension(self) -> np.ndarray:
        """(n_t,) magnitude of the force at the suspension point [N]."""
        return np.linalg.norm(self.suspension_force, axis=0)

    @property
    def sonar_position(self) -> np.ndarray:
        """(3, n_t) sonar CG, NED [m]."""
        return self.x[sm2_layout(self.n_elements).sonar_position]

    @property
    def sonar_depth(self) -> np.ndarray:
        """(n_t,) sonar CG depth below the sea surface [m]."""
        return self.sonar_position[2]

    @property
    def sonar_attitude(self) -> np.ndarray:
        """(3, n_t) sonar roll, pitch, yaw [rad]."""
        return self.x[sm2_layout(self.n_elements).sonar_attitude]

    def node_positions(self) -> np.ndarray:
        """(N-1, 3, n_t) inner cable nodes, NED [m]."""
        return self.x[sm2_layout(self.n_elements).node_position]

    def plot(self, fig=None):
        """Depth, tension and sonar pitch against time; returns the figure."""
        from .plots import plot_tow_result

        return plot_tow_result(self, fig=fig)

    def summary(self) -> dict[str, Any]:
        return {
            "t_end_s": float(self.t[-1]) if self.t.size else 0.0,
            "success": self.success,
            "message": self.message,
            "tension_max_n": float(self.tension.max()) if self.t.size else float("nan"),
        }


class InverseResult(Result):
    """The inverse simulation of a maneuver. Time-last arrays (``t`` every δt):
    ``sonar``/``sonar_des`` (3, NED [m]), ``hook``/``hook_des`` (suspension point, 3),
    ``controls`` (4 applied: θ0 root, A1s, B1s, θ0TR [rad]), ``controls_is2`` (4),
    ``euler``/``euler_ref`` (3 [rad]), ``tension`` (3, NED force on the helicopter [N]),
    ``power`` (main, tail [W]), ``x`` (the coupled state), ``gust`` (3 [m/s]); derived:
    tracking errors. ``metadata`` holds the version, configuration, maneuver, seed, gains."""

    kind = "inverse"

    @property
    def sonar(self):
        return self.arrays["sonar"]

    @property
    def sonar_des(self):
        return self.arrays["sonar_des"]

    @property
    def hook(self):
        return self.arrays["hook"]

    @property
    def hook_des(self):
        return self.arrays["hook_des"]

    @property
    def controls(self):
        return self.arrays["controls"]

    @property
    def euler(self):
        return self.arrays["euler"]

    @property
    def tension(self):
        return self.arrays["tension"]

    @property
    def power(self):
        """(n_t,) total shaft power [W]."""
        return self.arrays["power"].sum(axis=0)

    @property
    def sonar_error(self):
        """(n_t,) horizontal distance of the sonar from its desired position [m]."""
        d = self.sonar[:2] - self.sonar_des[:2]
        return np.hypot(d[0], d[1])

    @property
    def sonar_depth_error(self):
        """(n_t,) sonar depth minus its desired depth [m] (positive: too deep)."""
        return self.sonar[2] - self.sonar_des[2]

    @property
    def cable_length(self):
        """(n_t,) unstretched cable length [m] (the winch's; constant without it)."""
        if "cable_length" in self.arrays:
            return self.arrays["cable_length"][0]
        return np.full(self.t.size, self._config().cable.length)

    @property
    def wing_incidence(self):
        """(n_t,) the sonar's wing incidence [rad] as flown (constant unless the depth is
        controlled by the wing)."""
        if "wing_incidence" in self.arrays:
            return self.arrays["wing_incidence"][0]
        return np.full(self.t.size, self._config().sonar.wing_incidence)

    def _depth_summary(self, cfg: Config) -> dict[str, Any]:
        """The depth control: the means, the actuators' extremes and the depth error
        against the maneuver's depth profile."""
        dz = self.sonar_depth_error
        wing, length, h = np.degrees(self.wing_incidence), self.cable_length, -self.hook[2]
        return {"means": cfg.inverse.depth_control,
                "depth_error_max_m": float(np.abs(dz).max()),
                "depth_error_rms_m": float(np.sqrt(np.mean(dz ** 2))),
                "depth_profile_m": [float(self.sonar_des[2].min()),
                                    float(self.sonar_des[2].max())],
                "wing_incidence_deg": [float(wing.min()), float(wing.max())],
                "cable_length_m": [float(length.min()), float(length.max())],
                "hook_height_m": [float(h.min()), float(h.max())]}

    @property
    def hook_error(self):
        """(n_t,) distance of the suspension point from its IS1 path [m]."""
        return np.linalg.norm(self.hook - self.hook_des, axis=0)

    def plot(self, which: str = "paths", fig=None):
        """``which``: one of ``helitow.plots.INVERSE_PLOTS``: "paths" (seed Figs. 10-11),
        "controls" (Fig. 12), "euler" (Fig. 13), "tension", "errors" or "profile" (power,
        depth and speeds); returns the figure."""
        from .plots import plot_inverse

        return plot_inverse(self, which, fig=fig)

    # ------------------------------------------------------------------ outputs
    TIMESERIES_COLUMNS = (
        "t_s", "sonar_x_m", "sonar_y_m", "sonar_z_m", "sonar_x_des_m", "sonar_y_des_m",
        "sonar_z_des_m", "hook_x_m", "hook_y_m", "hook_z_m", "hook_x_des_m", "hook_y_des_m",
        "hook_z_des_m", "theta0_mr_deg", "a1s_deg", "b1s_deg", "theta0_tr_deg", "phi_deg",
        "theta_deg", "psi_deg", "tension_n", "power_kw", "sonar_error_m", "hook_error_m",
        "sonar_depth_error_m", "cable_length_m", "wing_incidence_deg")

    def collective_075(self) -> np.ndarray:
        """Main-rotor collective at 0.75 R [rad] of the applied controls."""
        return collective_at_075(self._config(), self.controls[0])

    def _config(self) -> Config:
        """The run's configuration (keys a result saved by an older version lacks take
        today's defaults)."""
        return load_config().replace(**self.metadata["config"])

    def timeseries_csv(self) -> str:
        """One row per δt with the columns of ``TIMESERIES_COLUMNS`` (NED metres;
        collectives at 0.75 R, cyclics signed as in ``trim-heli``)."""
        th75 = self.collective_075()
        cols = [self.t, *self.sonar, *self.sonar_des, *self.hook, *self.hook_des,
                np.degrees(th75), np.degrees(self.controls[1]), np.degrees(self.controls[2]),
                np.degrees(self.controls[3]), *np.degrees(self.euler),
                np.linalg.norm(self.tension, axis=0), self.power / 1e3, self.sonar_error,
                self.hook_error, self.sonar_depth_error, self.cable_length,
                np.degrees(self.wing_incidence)]
        return csv_text(self.TIMESERIES_COLUMNS,
                        ([f"{v:.6g}" for v in row] for row in np.column_stack(cols)))

    @property
    def status(self) -> str:
        """How the run ended: "finished", "failed" (a numerical failure) or "interrupted"."""
        st = self.metadata.get("status")
        if st is None:  # results saved before the status was recorded
            st = ("finished" if self.success else
                  "interrupted" if self.message.startswith("interrupted") else "failed")
        return str(st)

    def assess(self) -> dict[str, Any]:
        """Violations, margins, the limits used and the limiting factor
        (:func:`helitow.verdict.assess`)."""
        cfg = self._config()
        return assess(self, cfg, self.layout)

    @property
    def layout(self):
        """The coupled state's layout of the recorded ``x`` (with a winch: N_max elements,
        the inactive nodes parked at the suspension point)."""
        return coupled_layout((self.arrays["x"].shape[0] - len(coupled_layout(2))) // 6 + 2)

    @property
    def verdict(self) -> str:
        """One of ``helitow.verdict.VERDICTS``: feasible, infeasible (a limit was
        exceeded), unresolved (the numerical method failed) or incomplete (interrupted)."""
        return self.summary()["verdict"]

    def _controls_summary(self, cfg: Config) -> dict[str, Any]:
        lim = cfg.helicopter.limits
        th75 = self.collective_075()
        r75 = tuple(collective_at_075(cfg, x) for x in lim.collective_root)
        out = {}
        for name, u, (lo, hi) in (("collective_root", self.controls[0], lim.collective_root),
                                  ("collective_075", th75, r75),
                                  ("lateral_cyclic", self.controls[1], lim.lateral_cyclic),
                                  ("longitudinal_cyclic", self.controls[2],
                                   lim.longitudinal_cyclic),
                                  ("tail_rotor", self.controls[3], lim.tail_rotor)):
            margin = float(min(u.min() - lo, hi - u.max()))
            out[name] = {"min_deg": math.degrees(u.min()), "max_deg": math.degrees(u.max()),
                         "range_deg": [math.degrees(lo), math.degrees(hi)],
                         "margin_deg": math.degrees(margin)}
        return out

    def _verdict(self, checks: dict[str, Any]) -> tuple[str, list[str]]:
        viol = checks["violations"]
        reasons = [f"{v['limit']}: {v['reason']} at t = {v['t_s']:.1f} s" if "reason" in v else
                   f"{v['limit']}: {v['value']:.4g} beyond {v['bound']:.4g} at t = "
                   f"{v['t_s']:.1f} s ({LIMIT_NAMES[v['limit']]})" for v in viol]
        status = self.status
        if status == "interrupted":
            return "incomplete", reasons + [f"run incomplete: {self.message}"]
        if status == "failed":
            if viol:  # a limit exceeded on the converged part of the run: that is physical
                return "infeasible", reasons + [f"then the method failed (beyond the limits "
                                                f"above): {self.message}"]
            close = [n for n, m in checks["margins"].items() if m["relative"] < 0.05]
            note = (f"; the method failed close to the limits of {', '.join(close)}"
                    if close else "")
            return "unresolved", reasons + [f"numerical failure, not a physical verdict: "
                                            f"{self.message}{note}"]
        return ("infeasible" if viol else "feasible"), reasons

    def summary(self) -> dict:
        """Tracking errors (horizontal and depth), control extremes and margins, power
        against the transmission limit and the engines' power available, peak tension, the
        violations of every limit in force, and the verdict (``helitow.verdict``)."""
        cfg = self._config()
        lim = cfg.helicopter.limits
        e, h, dz = self.sonar_error, self.hook_error, np.abs(self.sonar_depth_error)
        checks = self.assess()
        verdict, reasons = self._verdict(checks)
        p_max = float(self.power.max())
        p_avail, p_oei = power_available(cfg), power_available(cfg, 1)
        return {
            "complete": self.success,
            "message": self.message,
            "t_end_s": float(self.t[-1]),
            "maneuver_duration_s": float(self.metadata["maneuver_duration"]),
            "sonar_error_rms_m": float(np.sqrt(np.mean(e ** 2))),
            "sonar_error_max_m": float(e.max()),
            "sonar_depth_error_rms_m": float(np.sqrt(np.mean(dz ** 2))),
            "sonar_depth_error_max_m": float(dz.max()),
            "hook_error_rms_m": float(np.sqrt(np.mean(h ** 2))),
            "hook_error_max_m": float(h.max()),
            "controls": self._controls_summary(cfg),
            "depth_control": self._depth_summary(cfg),
            "peak_power_kw": p_max / 1e3,
            "transmission_limit_kw": lim.transmission_power / 1e3,
            "power_margin_kw": (lim.transmission_power - p_max) / 1e3,
            "power_available_kw": p_avail / 1e3,
            "power_available_margin_kw": (p_avail - p_max) / 1e3,
            "oei_power_available_kw": p_oei / 1e3,
            "oei_power_margin_kw": (p_oei - p_max) / 1e3,
            "isa_deviation_k": cfg.environment.isa_deviation,
            "peak_tension_n": float(np.linalg.norm(self.tension, axis=0).max()),
            "roll_max_deg": float(np.degrees(np.abs(self.euler[0]).max())),
            "pitch_range_deg": [float(np.degrees(self.euler[1].min())),
                                float(np.degrees(self.euler[1].max()))],
            "turbulence": self.metadata.get("turbulence"),
            "seed": self.metadata.get("seed"),
            "wall_s": self.metadata.get("wall_s"),
            "feasible": verdict == "feasible",
            "verdict": verdict,
            "limiting_factor": checks["limiting_factor"],
            "violations": checks["violations"],
            "failure": self.metadata.get("failure"),
            "limits": checks["limits"],
            "margins": checks["margins"],
            "reasons": reasons,
        }
