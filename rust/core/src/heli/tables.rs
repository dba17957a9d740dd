//! Look-up tables for the UH-60A data (NASA CR-166309 via marek-cel/mscsim-docs): a 1-D
//! table with one or more columns on a common abscissa, a 2-D bilinear table, and the
//! SC1095 aerofoil built from them.
//!
//! Both tables interpolate linearly and clamp at the ends (the value at the first or last
//! breakpoint is held outside the range). They are built once, from `Vec`s or from a CSV
//! passed as a flat row-major `f64` array, and evaluated without allocation. Evaluating
//! at NaN returns NaN. Equally spaced breakpoints are detected at construction and then
//! located in O(1); others by binary search.

/// Where an abscissa falls: interval `i` (between breakpoints `i` and `i+1`) and the
/// fraction `t` in [0, 1] inside it. The interpolated value is `(1 − t)·y[i] + t·y[i+1]`,
/// which is exact at both ends of the interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    pub i: usize,
    pub t: f64,
}

/// A strictly increasing breakpoint vector.
#[derive(Debug, Clone)]
struct Axis {
    x: Vec<f64>,
    /// (x0, 1/Δx) when the breakpoints are equally spaced.
    uniform: Option<(f64, f64)>,
    /// 1/(x[i+1] − x[i]) per interval (a product instead of a division per look-up).
    inv_w: Vec<f64>,
}

impl Axis {
    fn new(x: Vec<f64>, what: &str) -> Result<Self, String> {
        if x.is_empty() {
            return Err(format!("{what}: no breakpoints"));
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!("{what}: breakpoint {k} is not finite ({})", x[k]));
        }
        if let Some(k) = x.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "{what}: breakpoints not strictly increasing at index {} ({} then {})",
                k + 1,
                x[k],
                x[k + 1]
            ));
        }
        let n = x.len();
        let uniform = if n >= 3 {
            let dx = (x[n - 1] - x[0]) / (n - 1) as f64;
            let tol = 1e-9 * dx;
            let ok = x
                .iter()
                .enumerate()
                .all(|(k, &v)| (v - (x[0] + k as f64 * dx)).abs() <= tol);
            ok.then_some((x[0], 1.0 / dx))
        } else {
            None
        };
        let inv_w = x.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        Ok(Self { x, uniform, inv_w })
    }

    #[inline(always)]
    fn bracket(&self, v: f64) -> Bracket {
        let x = &self.x;
        let n = x.len();
        if n == 1 {
            return Bracket { i: 0, t: 0.0 };
        }
        if v.is_nan() {
            return Bracket { i: 0, t: f64::NAN };
        }
        if v <= x[0] {
            return Bracket { i: 0, t: 0.0 };
        }
        if v >= x[n - 1] {
            return Bracket { i: n - 2, t: 1.0 };
        }
        self.bracket_inside(v)
    }
}

impl Axis {
    /// [`Axis::bracket`] for `v` known to lie in [x₀, x_last] (not NaN): the same bracket,
    /// without the end tests.
    #[inline(always)]
    fn bracket_inside(&self, v: f64) -> Bracket {
        let x = &self.x;
        let n = x.len();
        let mut i = match self.uniform {
            Some((x0, inv_dx)) => (((v - x0) * inv_dx) as usize).min(n - 2),
            None => (x.partition_point(|&xi| xi <= v) - 1).min(n - 2),
        };
        // Guard the O(1) guess against rounding at the breakpoints.
        if v < x[i] && i > 0 {
            i -= 1;
        } else if v >= x[i + 1] && i + 2 < n {
            i += 1;
        }
        Bracket {
            i,
            t: (v - x[i]) * self.inv_w[i],
        }
    }
}

impl Axis {
    /// [`Axis::bracket_inside`] on four lanes, branch-free, for an equally spaced axis
    /// (`uniform` = (x₀, 1/Δx)) and `v` in [x₀, x_last]: the same brackets.
    #[inline(always)]
    fn bracket_uniform_lanes(&self, v: &[f64; 4], x0: f64, inv_dx: f64) -> ([usize; 4], [f64; 4]) {
        let x = &self.x;
        let n = x.len();
        let (mut idx, mut t) = ([0usize; 4], [0.0; 4]);
        for l in 0..4 {
            let i0 = (((v[l] - x0) * inv_dx) as usize).min(n - 2);
            let dec = (v[l] < x[i0]) & (i0 > 0);
            let inc = !dec & (v[l] >= x[i0 + 1]) & (i0 + 2 < n);
            let i = i0 + inc as usize - dec as usize;
            idx[l] = i;
            t[l] = (v[l] - x[i]) * self.inv_w[i];
        }
        (idx, t)
    }

    /// [`Axis::bracket`] on four lanes for an equally spaced axis and `v` not NaN: clamped
    /// to the ends, then [`Axis::bracket_uniform_lanes`]; the same brackets.
    #[inline(always)]
    fn bracket_clamped_lanes(&self, v: &[f64; 4], x0: f64, inv_dx: f64) -> ([usize; 4], [f64; 4]) {
        let last = self.x[self.x.len() - 1];
        let vc: [f64; 4] = std::array::from_fn(|l| v[l].max(x0).min(last));
        let (idx, mut t) = self.bracket_uniform_lanes(&vc, x0, inv_dx);
        for l in 0..4 {
            t[l] = if v[l] >= last { 1.0 } else { t[l] };
        }
        (idx, t)
    }
}

#[inline(always)]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    (1.0 - t) * a + t * b
}

/// 1-D table: one abscissa, one or more columns, linear and clamped.
#[derive(Debug, Clone)]
pub struct Table1 {
    axis: Axis,
    cols: Vec<Vec<f64>>,
}

impl Table1 {
    /// Build from breakpoints `x` (strictly increasing) and `columns` (each of `x.len()`
    /// values). Rejects non-finite values, length mismatches and an empty column list.
    pub fn new(x: Vec<f64>, columns: Vec<Vec<f64>>) -> Result<Self, String> {
        let axis = Axis::new(x, "Table1 x")?;
        if columns.is_empty() {
            return Err("Table1: no columns".into());
        }
        for (c, col) in columns.iter().enumerate() {
            if col.len() != axis.x.len() {
                return Err(format!(
                    "Table1: column {c} has {} values, x has {}",
                    col.len(),
                    axis.x.len()
                ));
            }
            if let Some(k) = col.iter().position(|v| !v.is_finite()) {
                return Err(format!("Table1: column {c}, row {k} is not finite"));
            }
        }
        Ok(Self {
            axis,
            cols: columns,
        })
    }

    /// Build from a CSV as a flat row-major array of `nrows × ncols` values: column 0 is
    /// x, columns 1 … ncols−1 are the table columns (so `ncols ≥ 2`).
    pub fn from_flat(nrows: usize, ncols: usize, data: &[f64]) -> Result<Self, String> {
        if ncols < 2 {
            return Err(format!("Table1::from_flat: ncols = {ncols}, need ≥ 2"));
        }
        if data.len() != nrows * ncols {
            return Err(format!(
                "Table1::from_flat: {} values for {nrows} × {ncols}",
                data.len()
            ));
        }
        let x = (0..nrows).map(|r| data[r * ncols]).collect();
        let cols = (1..ncols)
            .map(|c| (0..nrows).map(|r| data[r * ncols + c]).collect())
            .collect();
        Self::new(x, cols)
    }

    /// Number of breakpoints.
    pub fn len(&self) -> usize {
        self.axis.x.len()
    }

    /// Always false (a table has at least one breakpoint).
    pub fn is_empty(&self) -> bool {
        self.axis.x.is_empty()
    }

    /// Number of value columns.
    pub fn ncols(&self) -> usize {
        self.cols.len()
    }

    /// Breakpoints.
    pub fn x(&self) -> &[f64] {
        &self.axis.x
    }

    /// Values of column `col`.
    pub fn column(&self, col: usize) -> &[f64] {
        &self.cols[col]
    }

    /// First and last breakpoint.
    pub fn x_range(&self) -> (f64, f64) {
        (self.axis.x[0], self.axis.x[self.axis.x.len() - 1])
    }

    /// Locate `x` once, to evaluate several columns with [`Table1::eval_at`].
    #[inline]
    pub fn bracket(&self, x: f64) -> Bracket {
        self.axis.bracket(x)
    }

    /// Value of column `col` at a located abscissa. Panics if `col ≥ ncols()`.
    #[inline]
    pub fn eval_at(&self, col: usize, b: Bracket) -> f64 {
        let y = &self.cols[col];
        if y.len() == 1 {
            return y[0];
        }
        lerp(y[b.i], y[b.i + 1], b.t)
    }

    /// Value of column `col` at `x` (linear, clamped). Panics if `col ≥ ncols()`.
    #[inline]
    pub fn eval(&self, col: usize, x: f64) -> f64 {
        self.eval_at(col, self.axis.bracket(x))
    }
}

/// 2-D table on a grid: `z[i][j]` at (x_i, y_j), bilinear and clamped in each axis.
#[derive(Debug, Clone)]
pub struct Table2 {
    xa: Axis,
    ya: Axis,
    /// Row-major, `nx × ny`.
    z: Vec<f64>,
}

impl Table2 {
    /// Build from breakpoints `x` (rows) and `y` (columns) and `z[i][j]` at (x_i, y_j).
    pub fn new(x: Vec<f64>, y: Vec<f64>, z: Vec<Vec<f64>>) -> Result<Self, String> {
        let xa = Axis::new(x, "Table2 x")?;
        let ya = Axis::new(y, "Table2 y")?;
        if z.len() != xa.x.len() {
            return Err(format!(
                "Table2: {} rows of z, x has {}",
                z.len(),
                xa.x.len()
            ));
        }
        let mut flat = Vec::with_capacity(xa.x.len() * ya.x.len());
        for (i, row) in z.iter().enumerate() {
            if row.len() != ya.x.len() {
                return Err(format!(
                    "Table2: row {i} has {} values, y has {}",
                    row.len(),
                    ya.x.len()
                ));
            }
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return Err(format!("Table2: z[{i}][{j}] is not finite"));
            }
            flat.extend_from_slice(row);
        }
        Ok(Self { xa, ya, z: flat })
    }

    /// Build from a CSV as a flat row-major array of `nrows × ncols` values: column 0 is
    /// x, columns 1 … ncols−1 hold z at the breakpoints `y` (`y.len() = ncols − 1`; the
    /// CSV files carry no header, so `y` is passed separately, e.g. [`SC1095_MACH`]).
    pub fn from_flat(nrows: usize, ncols: usize, data: &[f64], y: &[f64]) -> Result<Self, String> {
        if ncols < 2 || y.len() != ncols - 1 {
            return Err(format!(
                "Table2::from_flat: ncols = {ncols} needs {} y breakpoints, got {}",
                ncols.saturating_sub(1),
                y.len()
            ));
        }
        if data.len() != nrows * ncols {
            return Err(format!(
                "Table2::from_flat: {} values for {nrows} × {ncols}",
                data.len()
            ));
        }
        let x = (0..nrows).map(|r| data[r * ncols]).collect();
        let z = (0..nrows)
            .map(|r| data[r * ncols + 1..(r + 1) * ncols].to_vec())
            .collect();
        Self::new(x, y.to_vec(), z)
    }

    /// Row and column breakpoints.
    pub fn x(&self) -> &[f64] {
        &self.xa.x
    }
    pub fn y(&self) -> &[f64] {
        &self.ya.x
    }

    /// Bilinear value at (x, y), clamped to the grid.
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        self.eval_located(&self.locate(x, y))
    }

    /// Locate (x, y) once, to evaluate several tables on the same grid with
    /// [`Table2::eval_located`].
    #[inline(always)]
    pub fn locate(&self, x: f64, y: f64) -> (Bracket, Bracket) {
        (self.xa.bracket(x), self.ya.bracket(y))
    }

    /// Bilinear value at a located point (of this table or one with the same breakpoints).
    #[inline(always)]
    pub fn eval_located(&self, at: &(Bracket, Bracket)) -> f64 {
        let (bx, by) = at;
        let ny = self.ya.x.len();
        let (i1, j1) = ((bx.i + 1).min(self.xa.x.len() - 1), (by.i + 1).min(ny - 1));
        let z = &self.z;
        let a = lerp(z[bx.i * ny + by.i], z[bx.i * ny + j1], by.t);
        let b = lerp(z[i1 * ny + by.i], z[i1 * ny + j1], by.t);
        lerp(a, b, bx.t)
    }
}

/// Mach breakpoints of the SC1095 C81 tables: 0.0, 0.1, …, 1.0 (the data book's last
/// heading "10.0" is a typo for 1.0; NASA CR-166309 via mscsim-docs).
pub const SC1095_MACH: [f64; 11] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

/// Wrap an angle [deg] to (−180, 180].
#[inline(always)]
pub fn wrap_deg(a: f64) -> f64 {
    let w = a - 360.0 * ((a + 180.0) / 360.0).floor();
    if w <= -180.0 {
        w + 360.0
    } else {
        w
    }
}

/// Section aerofoil from C81-style tables (SC1095, CR-166309).
///
/// - |α| inside the C81 range (±32° for SC1095): bilinear in (α [deg], Mach) from the lift
///   (`_cz`) and drag (`_cx`) tables.
/// - Outside: the low-Mach ±180° table (`SC1095_CR-166309.csv`: α, CL, CD) plus the
///   mismatch between the two tables at the nearer C81 edge, at the current Mach, fading
///   linearly to zero over `blend_deg` beyond the edge. The coefficients are therefore
///   continuous at the edge for any data. For the CR-166309 tables the mismatch is zero
///   (at ±32° both tables give CL = ±0.9675, CD = 0.6975 at every Mach), so the blend
///   changes nothing there.
///
/// Mach is clamped to the table range; α is wrapped to (−180°, 180°].
#[derive(Debug, Clone)]
pub struct Airfoil {
    /// CL(α [deg], Mach).
    pub lift: Table2,
    /// CD(α [deg], Mach).
    pub drag: Table2,
    /// α [deg] over −180…180 → (CL, CD).
    pub full: Table1,
    /// Width of the blend beyond the C81 edge [deg].
    pub blend_deg: f64,
    /// The lift and drag tables have the same breakpoints: one location serves both.
    same_grid: bool,
}

impl Airfoil {
    /// Build from the three tables; `blend_deg` = 8°. The lift and drag tables must share
    /// their α range; `full` needs two columns (CL, CD).
    pub fn new(lift: Table2, drag: Table2, full: Table1) -> Result<Self, String> {
        let (l, d) = (lift.x(), drag.x());
        if l[0] != d[0] || l[l.len() - 1] != d[d.len() - 1] {
            return Err("Airfoil: lift and drag tables cover different α ranges".into());
        }
        if full.ncols() < 2 {
            return Err("Airfoil: the ±180° table needs columns CL, CD".into());
        }
        let same_grid = lift.x() == drag.x() && lift.y() == drag.y();
        Ok(Self {
            lift,
            drag,
            full,
            blend_deg: 8.0,
            same_grid,
        })
    }

    /// Build from CSVs passed flat: `cz`, `cx` with `n_alpha` rows of (α, value at each
    /// of `mach`), and `full` with rows (α, CL, CD).
    pub fn from_flat(
        cz: &[f64],
        cx: &[f64],
        n_alpha: usize,
        mach: &[f64],
        full: &[f64],
    ) -> Result<Self, String> {
        let nc = mach.len() + 1;
        let lift = Table2::from_flat(n_alpha, nc, cz, mach)?;
        let drag = Table2::from_flat(n_alpha, nc, cx, mach)?;
        if !full.len().is_multiple_of(3) {
            return Err("Airfoil::from_flat: the ±180° table needs 3 columns".into());
        }
        let full = Table1::from_flat(full.len() / 3, 3, full)?;
        Self::new(lift, drag, full)
    }

    /// [`Airfoil::cl_cd`] at four (α, Mach) pairs: the same values. When all four α are
    /// inside the C81 range (the usual case), one location per lane serves both tables and
    /// the wrap to (−180°, 180°] is skipped where it is the identity (|α| < 180°).
    #[inline(always)]
    pub fn cl_cd_lanes(&self, alpha: &[f64; 4], mach: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
        let xs = self.lift.x();
        let (lo, hi) = (xs[0], xs[xs.len() - 1]);
        let mut a = [0.0; 4];
        let mut inside = self.same_grid && xs.len() >= 2;
        for l in 0..4 {
            let d = alpha[l].to_degrees();
            a[l] = if d.abs() < 180.0 { d } else { wrap_deg(d) };
            inside &= a[l] >= lo && a[l] <= hi;
        }
        let (mut cl, mut cd) = ([0.0; 4], [0.0; 4]);
        if !inside {
            for l in 0..4 {
                (cl[l], cd[l]) = self.cl_cd(alpha[l], mach[l]);
            }
            return (cl, cd);
        }
        if let (Some((xa0, xa_inv)), Some((ym0, ym_inv))) =
            (self.lift.xa.uniform, self.lift.ya.uniform)
        {
            // both axes equally spaced (SC1095): branch-free on the four lanes
            let (ia, ta) = self.lift.xa.bracket_uniform_lanes(&a, xa0, xa_inv);
            let (im, tm) = self.lift.ya.bracket_clamped_lanes(mach, ym0, ym_inv);
            let ny = self.lift.ya.x.len();
            let (zl, zd) = (&self.lift.z, &self.drag.z);
            for l in 0..4 {
                let k = ia[l] * ny + im[l];
                let bil = |z: &[f64]| {
                    let lo = lerp(z[k], z[k + 1], tm[l]);
                    let hi = lerp(z[k + ny], z[k + ny + 1], tm[l]);
                    lerp(lo, hi, ta[l])
                };
                cl[l] = bil(zl);
                cd[l] = bil(zd);
            }
            return (cl, cd);
        }
        for l in 0..4 {
            let at = (
                self.lift.xa.bracket_inside(a[l]),
                self.lift.ya.bracket(mach[l]),
            );
            cl[l] = self.lift.eval_located(&at);
            cd[l] = self.drag.eval_located(&at);
        }
        (cl, cd)
    }

    /// Lift and drag coefficients at angle of attack `alpha` [rad] and Mach number `mach`.
    #[inline(always)]
    pub fn cl_cd(&self, alpha: f64, mach: f64) -> (f64, f64) {
        let a = wrap_deg(alpha.to_degrees());
        let xs = self.lift.x();
        let (lo, hi) = (xs[0], xs[xs.len() - 1]);
        if (lo..=hi).contains(&a) {
            if self.same_grid {
                let at = self.lift.locate(a, mach);
                return (self.lift.eval_located(&at), self.drag.eval_located(&at));
            }
            return (self.lift.eval(a, mach), self.drag.eval(a, mach));
        }
        if a.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        let edge = if a > hi { hi } else { lo };
        let b = self.full.bracket(a);
        let (cl, cd) = (self.full.eval_at(0, b), self.full.eval_at(1, b));
        let w = (1.0 - (a - edge).abs() / self.blend_deg).max(0.0);
        if w == 0.0 {
            return (cl, cd);
        }
        let be = self.full.bracket(edge);
        let dcl = self.lift.eval(edge, mach) - self.full.eval_at(0, be);
        let dcd = self.drag.eval(edge, mach) - self.full.eval_at(1, be);
        (cl + w * dcl, cd + w * dcd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heli::fixture::{self as uh60_csv, parse_csv};

    fn sc1095() -> Airfoil {
        let (cz, n, _) = parse_csv(uh60_csv::CZ);
        let (cx, _, _) = parse_csv(uh60_csv::CX);
        let (full, _, _) = parse_csv(uh60_csv::FULL);
        Airfoil::from_flat(&cz, &cx, n, &SC1095_MACH, &full).unwrap()
    }

    #[test]
    fn table1_exact_at_nodes_linear_between_clamped_outside() {
        for x in [vec![0.0, 1.0, 3.0, 4.5], vec![-2.0, -1.0, 0.0, 1.0]] {
            let y0 = vec![1.0, -2.0, 5.0, 0.5];
            let y1 = vec![0.1, 0.2, 0.3, 0.4];
            let t = Table1::new(x.clone(), vec![y0.clone(), y1.clone()]).unwrap();
            for k in 0..x.len() {
                assert_eq!(t.eval(0, x[k]), y0[k]);
                assert_eq!(t.eval(1, x[k]), y1[k]);
            }
            for k in 0..x.len() - 1 {
                for s in [0.1, 0.25, 0.5, 0.9] {
                    let xv = x[k] + s * (x[k + 1] - x[k]);
                    let want = y0[k] + s * (y0[k + 1] - y0[k]);
                    assert!((t.eval(0, xv) - want).abs() < 1e-12);
                }
            }
            assert_eq!(t.eval(0, x[0] - 10.0), y0[0]);
            assert_eq!(t.eval(0, x[3] + 10.0), y0[3]);
            assert_eq!(t.eval(0, f64::NEG_INFINITY), y0[0]);
            assert!(t.eval(0, f64::NAN).is_nan());
        }
    }

    #[test]
    fn table1_uniform_fast_path_matches_binary_search() {
        let x: Vec<f64> = (0..33).map(|k| -32.0 + 2.0 * k as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| (v * 0.1).sin()).collect();
        let t = Table1::new(x.clone(), vec![y.clone()]).unwrap();
        assert!(t.axis.uniform.is_some());
        // Same data with one breakpoint nudged: binary-search path.
        let mut x2 = x.clone();
        x2[5] += 1e-3;
        let t2 = Table1::new(x2, vec![y.clone()]).unwrap();
        assert!(t2.axis.uniform.is_none());
        for k in 0..=640 {
            let v = -33.0 + 0.1037 * k as f64;
            let b = t.bracket(v);
            assert!(b.t >= 0.0 && b.t <= 1.0);
            if !(-24.0..=-20.0).contains(&v) {
                assert!((t.eval(0, v) - t2.eval(0, v)).abs() < 1e-12, "{v}");
            }
        }
        for (k, &xv) in x.iter().enumerate() {
            assert_eq!(t.eval(0, xv), y[k]);
        }
    }

    #[test]
    fn table_constructors_reject_bad_input() {
        assert!(Table1::new(vec![0.0, 0.0, 1.0], vec![vec![1.0; 3]]).is_err());
        assert!(Table1::new(vec![0.0, 2.0, 1.0], vec![vec![1.0; 3]]).is_err());
        assert!(Table1::new(vec![0.0, 1.0], vec![vec![1.0; 3]]).is_err());
        assert!(Table1::new(vec![0.0, f64::NAN], vec![vec![1.0; 2]]).is_err());
        assert!(Table1::new(vec![0.0, 1.0], vec![vec![1.0, f64::NAN]]).is_err());
        assert!(Table1::new(vec![0.0, 1.0], vec![]).is_err());
        assert!(Table1::from_flat(2, 2, &[0.0, 1.0, 1.0]).is_err());
        assert!(Table2::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![vec![0.0; 2]]).is_err());
        assert!(Table2::new(vec![0.0, 1.0], vec![1.0, 0.0], vec![vec![0.0; 2]; 2]).is_err());
        assert!(Table2::from_flat(2, 3, &[0.0; 6], &[0.0]).is_err());
        // The ψ_WF table with blanks (psiwf3 style) is rejected.
        assert!(crate::config::Csv::parse("0,1,\n1,2,3\n").is_err());
    }

    #[test]
    fn table2_bilinear_exact_at_nodes_and_clamped() {
        // z = 1 + 2x + 3y + 0.5xy is reproduced exactly by bilinear interpolation.
        let f = |x: f64, y: f64| 1.0 + 2.0 * x + 3.0 * y + 0.5 * x * y;
        let xs = vec![-6.0, 0.0, 6.0, 20.0];
        let ys = vec![0.0, 0.5, 2.0];
        let z = xs
            .iter()
            .map(|&x| ys.iter().map(|&y| f(x, y)).collect())
            .collect();
        let t = Table2::new(xs.clone(), ys.clone(), z).unwrap();
        for &x in &xs {
            for &y in &ys {
                assert_eq!(t.eval(x, y), f(x, y));
            }
        }
        for (x, y) in [(-3.0, 0.25), (1.0, 1.9), (19.0, 0.01)] {
            assert!((t.eval(x, y) - f(x, y)).abs() < 1e-12);
        }
        assert_eq!(t.eval(-100.0, -1.0), f(-6.0, 0.0));
        assert_eq!(t.eval(100.0, 9.0), f(20.0, 2.0));
        assert!((t.eval(3.0, 9.0) - f(3.0, 2.0)).abs() < 1e-12);
        assert!(t.eval(f64::NAN, 0.0).is_nan());
    }

    #[test]
    fn one_location_serves_tables_on_the_same_grid() {
        let af = sc1095();
        assert!(af.same_grid);
        for k in 0..=200 {
            let a = -31.9 + 0.319 * k as f64;
            for m in [0.0, 0.05, 0.33, 0.71, 1.0, 1.3] {
                let at = af.lift.locate(a, m);
                assert_eq!(af.lift.eval_located(&at), af.lift.eval(a, m));
                assert_eq!(af.drag.eval_located(&at), af.drag.eval(a, m));
                let (cl, cd) = af.cl_cd(a.to_radians(), m);
                let ad = wrap_deg(a.to_radians().to_degrees());
                assert_eq!((cl, cd), (af.lift.eval(ad, m), af.drag.eval(ad, m)));
            }
        }
    }

    #[test]
    fn wrap_deg_range() {
        for (a, w) in [
            (0.0, 0.0),
            (180.0, 180.0),
            (-180.0, 180.0),
            (190.0, -170.0),
            (-190.0, 170.0),
            (540.0, 180.0),
            (-725.0, -5.0),
        ] {
            assert!((wrap_deg(a) - w).abs() < 1e-12, "{a} -> {}", wrap_deg(a));
        }
    }

    #[test]
    fn sc1095_low_mach_lift_slope_and_cd0() {
        let af = sc1095();
        let h = 1.0f64.to_radians();
        for m in [0.0, 0.2, 0.3] {
            let slope = (af.cl_cd(h, m).0 - af.cl_cd(-h, m).0) / (2.0 * h);
            assert!((slope - 6.2).abs() < 0.1, "slope {slope} at M {m}");
            let cd0 = af.cl_cd(0.0, m).1;
            assert!((cd0 - 0.0075).abs() < 2e-4, "cd0 {cd0}");
        }
        // Compressibility: the drag rise at M 0.9.
        assert!(af.cl_cd(0.0, 0.9).1 > 5.0 * af.cl_cd(0.0, 0.3).1);
    }

    #[test]
    fn sc1095_continuous_at_the_c81_edge_and_uses_the_360_table_beyond() {
        let af = sc1095();
        let e = 1e-7;
        for m in [0.0, 0.35, 0.6, 0.85, 1.2] {
            for edge in [32.0f64, -32.0] {
                let a_in = (edge - e * edge.signum()).to_radians();
                let a_out = (edge + e * edge.signum()).to_radians();
                let (l1, d1) = af.cl_cd(a_in, m);
                let (l2, d2) = af.cl_cd(a_out, m);
                assert!((l1 - l2).abs() < 1e-6 && (d1 - d2).abs() < 1e-6);
            }
        }
        // Beyond the blend, the ±180° table alone; α wraps.
        let (cl, cd) = af.cl_cd(100f64.to_radians(), 0.5);
        let b = af.full.bracket(100.0);
        assert_eq!((cl, cd), (af.full.eval_at(0, b), af.full.eval_at(1, b)));
        let (cl2, cd2) = af.cl_cd((100.0f64 - 720.0).to_radians(), 0.5);
        assert!((cl - cl2).abs() < 1e-12 && (cd - cd2).abs() < 1e-12);
        // Reverse flow: α near 180° gives CL of opposite sign to α near 0.
        assert!(af.cl_cd(170f64.to_radians(), 0.1).0 < 0.0);
    }

    #[test]
    fn airfoil_blend_makes_mismatched_tables_continuous() {
        // A C81 table whose edge values differ from the 360° table.
        let a = vec![-10.0, 0.0, 10.0];
        let m = vec![0.0, 1.0];
        let lift = Table2::new(
            a.clone(),
            m.clone(),
            vec![vec![-1.0, -1.2], vec![0.0; 2], vec![1.0, 1.2]],
        )
        .unwrap();
        let drag = Table2::new(a, m, vec![vec![0.1, 0.2], vec![0.01; 2], vec![0.1, 0.2]]).unwrap();
        let full = Table1::new(
            vec![-180.0, -10.0, 0.0, 10.0, 180.0],
            vec![
                vec![0.0, -0.8, 0.0, 0.8, 0.0],
                vec![0.0, 0.3, 0.0, 0.3, 0.0],
            ],
        )
        .unwrap();
        let af = Airfoil::new(lift, drag, full).unwrap();
        for mach in [0.0, 0.5, 1.0] {
            let (l_in, d_in) = af.cl_cd(10f64.to_radians() - 1e-9, mach);
            let (l_out, d_out) = af.cl_cd(10f64.to_radians() + 1e-9, mach);
            assert!((l_in - l_out).abs() < 1e-6 && (d_in - d_out).abs() < 1e-6);
            let (l_far, _) = af.cl_cd(30f64.to_radians(), mach);
            assert!((l_far - af.full.eval(0, 30.0)).abs() < 1e-12);
        }
    }
}
