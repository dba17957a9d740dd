//! A winch run resumed mid-way (the inverse simulation's receding horizon and its coupled
//! steps): the cable at the length `length` with `n_active` active elements at `t_start`,
//! instead of the configured (L0, N0).
use super::{Schedule, WinchCable, WinchLimits, MERGE_BELOW, SPLIT_ABOVE};
use crate::cable::CableParams;

impl WinchCable {
    /// [`WinchCable::new`] from the length `length` [m] with `n_active` elements at
    /// `t_start` (the state a previous run ended in): an error naming the limit when the
    /// rate, its rate of change or the length leaves `limits`, or when the top element's
    /// rest length `length − (n_active − 1) ℓ0` is outside (0, 1.5 ℓ0 + ℓ0].
    pub fn resumed(
        base: CableParams,
        limits: &WinchLimits,
        rate: Schedule,
        t_start: f64,
        t_end: f64,
        length: f64,
        n_active: usize,
    ) -> Result<Self, String> {
        let l0 = base.l0();
        let n_max = Self::n_max_for(&base, limits.max_length);
        if !(2..=n_max).contains(&n_active) {
            return Err(format!(
                "n_active = {n_active}: must be in 2 ..= {n_max} (N_max)"
            ));
        }
        let top = length - (n_active as f64 - 1.0) * l0;
        if !(top > 0.5 * MERGE_BELOW * l0 && top <= (SPLIT_ABOVE + 1.0) * l0) {
            return Err(format!(
                "length_start = {length} m with {n_active} elements: the top element's rest \
                 length {top:.3} m is outside ({:.3}, {:.3}] m",
                0.5 * MERGE_BELOW * l0,
                (SPLIT_ABOVE + 1.0) * l0
            ));
        }
        // the checks of `new` on a cable that starts at `length`: shift its start
        let mut shifted = base;
        shifted.length = length;
        let mut w = Self::new(shifted, limits, rate, t_start, t_end)?;
        w.base = base;
        w.lumping = base.lumping();
        w.n_max = n_max;
        w.f_start -= length - base.length;
        w.n_active = n_active;
        Ok(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> CableParams {
        crate::fixture::cable(6, 0.8, crate::DragModel::AblowSchechter)
    }

    #[test]
    fn resumed_continues_the_length_and_the_top_element() {
        let b = base();
        let lim = WinchLimits {
            max_rate: 2.0,
            max_acceleration: 0.5,
            min_length: 60.0,
            max_length: 400.0,
        };
        let rate = Schedule::new(vec![0.0, 10.0], vec![0.5, 0.5], "r").unwrap();
        let full = WinchCable::new(b, &lim, rate.clone(), 0.0, 20.0).unwrap();
        // the same cable resumed at t = 4 s with the length and elements it has there
        let l4 = full.length(4.0);
        let r = WinchCable::resumed(b, &lim, rate, 4.0, 20.0, l4, full.n_active).unwrap();
        for t in [4.0, 7.0, 12.0] {
            assert!((r.length(t) - full.length(t)).abs() < 1e-12);
            assert!((r.top_rest_length(t) - full.top_rest_length(t)).abs() < 1e-12);
        }
        assert!(WinchCable::resumed(b, &lim, Schedule::constant(0.0), 0.0, 1.0, 240.0, 1).is_err());
        assert!(WinchCable::resumed(b, &lim, Schedule::constant(0.0), 0.0, 1.0, 500.0, 6).is_err());
    }
}
