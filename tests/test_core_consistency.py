"""The Rust right-hand side against an independent NumPy implementation of the same
equations (tests/oracles/numpy_sm2.py, written separately from docs/physics-sm2.md)."""

import helitow
import numpy as np
import pytest
from helitow.tow import sm2_model
from oracles import numpy_sm1, numpy_sm2


def random_state(rng, n, z0):
    """A generic SM2 state: nodes roughly on a line below the suspension point, with
    random velocities, the sonar with random attitude, rates and velocity."""
    r0 = np.array([0.0, 0.0, z0])
    cab = []
    for i in range(1, n):
        r = r0 + np.array([-30.0 * i, 3.0 * rng.normal(), 35.0 * i]) + rng.normal(size=3)
        cab += list(rng.normal(scale=2.0, size=3)) + list(r)
    son = np.concatenate([rng.normal(scale=2.0, size=3), rng.normal(scale=0.5, size=3),
                          rng.normal(scale=0.4, size=3),
                          r0 + np.array([-30.0 * n, 0.0, 35.0 * n])])
    return np.concatenate([cab, son])


@pytest.mark.parametrize("n", [2, 6, 50])
@pytest.mark.parametrize("model", ["ablow_schechter", "normal"])
@pytest.mark.parametrize("air", [True, False])
def test_rust_rhs_equals_numpy_reference(cfg, n, model, air):
    c = cfg.replace(cable={"n_elements": n, "drag_model": model, "air_drag": air})
    rust = sm2_model(c)
    P = numpy_sm2.params_from_dict(c.to_dict())
    rng = np.random.default_rng(n)
    for k in range(10):
        x = random_state(rng, n, z0=-60.0 + 10 * k)
        u = np.concatenate([[0.0, 0.0, -60.0 + 10 * k], rng.normal(size=3) * 5,
                            rng.normal(size=3), rng.normal(size=3) * 3, [0.1 * rng.normal()]])
        dx_r, f_r, t_r = rust.rhs(x, u)
        dx_n, f_n, t_n = numpy_sm2.rhs(x, u, P)
        scale = np.abs(dx_n).max()
        np.testing.assert_allclose(dx_r, dx_n, rtol=1e-10, atol=1e-10 * scale)
        np.testing.assert_allclose(f_r, f_n, rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(t_r, t_n, rtol=1e-10, atol=1e-9)


def test_state_names_are_the_index_source(cfg):
    names = helitow.sm2_state_names(6)
    assert len(names) == 6 * 5 + 12 == sm2_model(cfg).n_states
    assert names[:6] == ("cable.vx_e_1", "cable.vy_e_1", "cable.vz_e_1", "cable.x_e_1",
                         "cable.y_e_1", "cable.z_e_1")
    assert names[-12:] == tuple("sonar." + s for s in helitow.SONAR_STATE_NAMES)
    assert helitow.SONAR_STATE_NAMES[0] == "u_b" and helitow.SONAR_STATE_NAMES[-1] == "z_e"
    rng = np.random.default_rng(0)
    v, r, s = rng.normal(size=(5, 3)), rng.normal(size=(5, 3)), rng.normal(size=12)
    x = helitow.pack_sm2(v, r, s)
    parts = helitow.unpack_sm2(x, 6)
    np.testing.assert_array_equal(parts["node_velocity"], v)
    np.testing.assert_array_equal(parts["node_position"], r)
    np.testing.assert_array_equal(parts["sonar"], s)
    assert x[names.index("cable.z_e_2")] == r[1, 2]


def test_build_facts_visible():
    from importlib.metadata import version

    assert helitow.build_profile in ("release", "debug")
    # the compiled core (Cargo's version) is the installed distribution's
    assert helitow._core.__version__ == version("helitow")


def test_every_schema_field_reaches_rust_and_back(cfg):
    """The schema is one edit per parameter: what Python sends (``Config.core_json``) is
    what the Rust structs of ``rust/core/src/config.rs`` re-serialise, key for key and
    value for value, so a field added on one side only cannot pass."""
    import json

    sent = json.loads(cfg.core_json())
    assert json.loads(helitow._core.schema_roundtrip(cfg.core_json())) == sent
    assert set(sent) == {"environment", "cable", "sonar", "helicopter", "winch"}


@pytest.mark.parametrize("section", ["cable", "sonar", "helicopter"])
def test_the_schema_rejects_a_key_missing_or_unknown_on_either_side(cfg, section):
    import json

    sent = json.loads(cfg.core_json())
    target = sent[section] if section != "helicopter" else sent[section]["tail_rotor"]
    target["stiffness"] = 1.0  # Python has a key the Rust schema lacks
    with pytest.raises(ValueError, match="unknown field `stiffness`"):
        helitow._core.Sm2Model(json.dumps(sent))
    del target["stiffness"]
    missing = next(iter(target))  # the Rust schema has a key Python did not send
    del target[missing]
    with pytest.raises(ValueError, match=f"missing field `{missing}`"):
        helitow._core.schema_roundtrip(json.dumps(sent))


def test_state_layout_comes_from_the_core():
    lay = helitow._core.state_layout("coupled", 6)
    assert lay == [("heli", 0, 25), ("cable", 25, 30), ("sonar", 55, 12)]
    assert helitow._core.state_layout("sm2", 6) == [("cable", 0, 30), ("sonar", 30, 12)]
    assert helitow._core.state_layout("heli") == [("heli", 0, 25)]
    names = helitow._core.state_names("coupled", 6)
    assert names[25] == "cable.vx_e_1" and names[-1] == "sonar.z_e" and len(names) == 67
    assert tuple(names[25:]) == helitow.sm2_state_names(6)
    from helitow.coupled import coupled_state_names

    assert tuple(names) == coupled_state_names(6)
    with pytest.raises(ValueError, match="not sm2"):
        helitow._core.state_layout("winch", 6)


def test_a_failure_names_time_block_and_state(cfg):
    """The one failure contract: every run returns a Trajectory whose ``failure`` names
    the first non-finite state (a hanging cable with NaN as the velocity of node 1)."""
    model, core = sm2_model(cfg), helitow._core
    r0, rn = np.array([0.0, 0.0, -50.0]), np.array([0.0, 0.0, 190.0])
    sonar = np.zeros(12)
    sonar[11] = 190.25
    x0 = np.concatenate([model.straight_cable(r0, rn, np.zeros(3)), sonar])
    x0[0] = np.nan
    run = model.simulate(x0, core.Steps(0.005, 100, 10), core.Path.linear(r0, np.zeros(3)),
                         core.Sm2Inputs(np.zeros(3), np.zeros(3), 0.0))
    f = run.failure
    assert (f.t, f.step, f.index, f.block, f.state) == (0.005, 1, 0, "cable", "vx_e_1")
    assert run.steps_done == 1
    assert run.samples.shape == (0, model.n_states) and run.outputs.shape == (0, 6)


def test_rust_helicopter_rhs_equals_numpy_port(cfg):
    """The 25-state SM1 right-hand side against the independent NumPy port
    (tests/oracles/numpy_sm1.py) on random physical states: hover, forward, sideward and
    rearward flight, wind and tow force."""
    from helitow.heli import heli_model

    P = numpy_sm1.params_from_config(cfg.to_dict())
    model = heli_model(cfg)
    cases = numpy_sm1.random_states(8, seed=3)
    worst = 0.0
    dr_all, dn_all = [], []
    for x, u, wind, ext in cases:
        dr, gr = model.rhs(x, helitow._core.HeliInputs(u, wind, ext))
        dn, gn = numpy_sm1.rhs(x, u, wind, ext, P)
        dr_all.append(dr)
        dn_all.append(dn)
        np.testing.assert_allclose(gr, gn, rtol=1e-9, atol=1e-9 * np.abs(gr).max())
    dr_all, dn_all = np.array(dr_all), np.array(dn_all)
    scale = np.maximum(np.abs(dr_all).max(axis=0), 1e-12)
    worst = (np.abs(dr_all - dn_all) / scale).max()
    assert worst < 1e-9


def test_rust_helicopter_frozen_body_equals_numpy_port(cfg):
    """The same with the fuselage held still (the trim's azimuth-averaged start)."""
    from helitow.heli import heli_model

    P = numpy_sm1.params_from_config(cfg.to_dict())
    model = heli_model(cfg)
    for x, u, wind, ext in numpy_sm1.random_states(4, seed=5):
        dr, gr = model.rhs(x, helitow._core.HeliInputs(u, wind, ext, True))
        dn, gn = numpy_sm1.rhs(x, u, wind, ext, P, frozen_body=True)
        assert np.all(dr[:12] == 0.0)
        np.testing.assert_allclose(dr, dn, rtol=1e-9, atol=1e-9 * np.abs(dr).max())
        np.testing.assert_allclose(gr, gn, rtol=1e-9, atol=1e-9 * np.abs(gr).max())


def test_one_helicopter_parameter_set_per_configuration(cfg):
    """The UH-60A tables are read once per configuration: SM1, the coupled model and the
    inverse simulation share one ``HeliParams``, whose derived quantities come from Rust."""
    from helitow.uh60 import heli_params

    p = heli_params(cfg)
    assert heli_params(cfg) is p
    h = cfg.helicopter
    assert p.fuselage_mass == h.mass - helitow._core.N_BLADES * h.main_rotor.blade_mass
    assert p.suspension_point.shape == (3,)


def test_a_missing_table_is_a_config_error_naming_the_key(cfg):
    from helitow.errors import ConfigError
    from helitow.uh60 import heli_params

    bad = cfg.replace(helicopter={"main_rotor": {"twist_table": "uh60/missing.csv"}})
    with pytest.raises(ConfigError, match="helicopter.main_rotor.twist_table"):
        heli_params(bad)
