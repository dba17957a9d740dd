"""IS2's step: the state it advances to is SM1 flown over dt with the controls it found
(taken from the last residual integration, not integrated again)."""

import helitow
import numpy as np
from helitow.inverse import Is2, Is2State


def test_is2_step_state_is_sm1_flown_over_dt_with_its_controls():
    cfg = helitow.load_config()
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = Is2(cfg, tr.period)
    st = Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy())
    for v in (10.5, 11.0):
        s2 = is2.step(st, np.array([v, 0.0, 0.0]), tow.tension)
        x_dt, _, fail = is2.fly(st.xh, s2.u, tow.tension, is2.n_step)
        assert fail is None
        np.testing.assert_array_equal(s2.xh, x_dt)
        assert not np.array_equal(s2.u, st.uh)  # a new velocity needs new controls
        st = s2.next_state(st.t + cfg.inverse.dt)
