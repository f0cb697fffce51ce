//! Interpolation filters of the stage road ([`crate::sweep::lane::stage_road`]):
//! K-tap filters `y(τ) ≈ Σ_t w_t y(s_t)`, nodes `s_t = t − (K/2 − 1)`, for a
//! road that is a sum of known lines, and their exact error on that road.
//!
//! Two designs per tap count: Lagrange's (exact for polynomials of degree
//! < K: maximally flat at Ω = 0) and the weighted least-squares fit to
//! `e^{iωτ}` over the road's own lines, which spends its freedom where the
//! road has its lines instead of at Ω = 0 and reaches the same error with
//! far fewer taps where the nodes are coarse. Whichever errs less is used;
//! the error is evaluated, not bounded, line by line in double-double
//! arithmetic (the weights as stored, in f64), so the choice and the plan's
//! tolerance rest on the filter that actually runs.

/// Most taps a filter may have (nodes −(K/2 − 1) ..= K/2).
pub const MAX_TAPS: usize = 64;

/// Lagrange weights at fractional position `tau` for nodes `s_t = t − pad`,
/// `w_t = Π_{u≠t} (τ − s_u) / (s_t − s_u)`, the products in double-double and
/// rounded once (in f64 their K − 1 roundings leave the filter ~1e-15 from
/// exact, as large as the errors the plan weighs).
#[must_use]
pub fn lagrange(taps: usize, pad: usize, tau: f64) -> Vec<f64> {
    let s = |t: usize| t as f64 - pad as f64;
    (0..taps)
        .map(|t| {
            let (mut num, mut den) = (Dd::from(1.0), Dd::from(1.0));
            for u in (0..taps).filter(|&u| u != t) {
                num = num.mul(two_sum(tau, -s(u)));
                den = den.scale(s(t) - s(u));
            }
            num.div(den).hi
        })
        .collect()
}

/// The remainder bound of K-tap Lagrange interpolation at `tau` (nodes
/// `t − (K/2 − 1)`) on a grid of spacing `step_m`, relative, for heights and
/// for slopes (the larger): for a line, `|E(ω)| ≤ √2 ω^K / K! · Π_t |τ − s_t|`.
/// O(N), for roads too many-lined for [`Lines::error`]; it ignores the
/// weights' own rounding.
#[must_use]
pub fn lagrange_remainder_bound(omega_rad_per_m: &[f64], amplitude_m: &[f64], step_m: f64, taps: usize, tau: f64) -> f64 {
    let pad = taps / 2 - 1;
    let factorial: f64 = (1..=taps).map(|i| i as f64).product();
    let c = std::f64::consts::SQRT_2 * (0..taps).map(|t| (tau - (t as f64 - pad as f64)).abs()).product::<f64>() / factorial;
    let sum_a: f64 = amplitude_m.iter().sum();
    let sum_aw: f64 = amplitude_m.iter().zip(omega_rad_per_m).map(|(a, w)| a * w).sum();
    let (mut bh, mut bs) = (0.0, 0.0);
    for (&a, &w) in amplitude_m.iter().zip(omega_rad_per_m) {
        let e = c * (w * step_m).powi(taps as i32);
        bh += a * e;
        bs += a * w * e;
    }
    (bh / sum_a.max(f64::MIN_POSITIVE)).max(bs / sum_aw.max(f64::MIN_POSITIVE))
}

/// The road's lines as a filter sees them on a grid of spacing `step_m`: the
/// phase advance per spacing ω_j = Ω_j step and the two weightings of the
/// relative error (heights `A_j / Σ A`, slopes `A_j Ω_j / Σ A Ω`).
#[derive(Debug, Clone)]
pub struct Lines {
    omega: Vec<f64>,
    /// `e^{iω_j s}` for s = −(MAX_TAPS/2 − 1) ..= MAX_TAPS/2, line by line, double-double.
    powers: Vec<[Cdd; MAX_TAPS]>,
    height_weight: Vec<f64>,
    slope_weight: Vec<f64>,
}

impl Lines {
    /// Lines `omega_rad_per_m` with amplitudes `amplitude_m` on a grid of spacing `step_m`.
    #[must_use]
    pub fn new(omega_rad_per_m: &[f64], amplitude_m: &[f64], step_m: f64) -> Self {
        let sum_a: f64 = amplitude_m.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        let sum_aw: f64 = amplitude_m.iter().zip(omega_rad_per_m).map(|(a, w)| a * w).sum::<f64>().max(f64::MIN_POSITIVE);
        let omega: Vec<f64> = omega_rad_per_m.iter().map(|w| w * step_m).collect();
        let powers = omega
            .iter()
            .map(|&w| {
                let z = Cdd::expi(Dd::from(w));
                let mut zs = z.conj().powu(MAX_TAPS / 2 - 1);
                std::array::from_fn(|_| {
                    let here = zs;
                    zs = zs.mul(z);
                    here
                })
            })
            .collect();
        Self {
            powers,
            omega,
            height_weight: amplitude_m.iter().map(|a| a / sum_a).collect(),
            slope_weight: amplitude_m.iter().zip(omega_rad_per_m).map(|(a, w)| a * w / sum_aw).collect(),
        }
    }

    /// The filter's error on the road relative to `Σ A_j` (heights) and
    /// `Σ A_j Ω_j` (slopes), the larger: `Σ_j A_j |E(ω_j)| / Σ A_j` with
    /// `E(ω) = e^{iωτ} − Σ_t w_t e^{iω s_t}`, a bound whatever the phases.
    /// E is summed in double-double: in f64 its terms' round-off (~1e-16
    /// each) would be as large as the errors compared.
    #[must_use]
    pub fn error(&self, w: &[f64], pad: usize, tau: f64) -> f64 {
        self.error_at(w, pad, &self.targets(tau))
    }

    /// `e^{iω_j τ}` of every line.
    fn targets(&self, tau: f64) -> Vec<Cdd> {
        self.omega.iter().map(|&om| Cdd::expi(Dd::prod(om, tau))).collect()
    }

    /// [`Self::error`] with the lines' `e^{iω_j τ}` given; infinite for nodes
    /// outside −(MAX_TAPS/2 − 1) ..= MAX_TAPS/2 (never chosen).
    fn error_at(&self, w: &[f64], pad: usize, targets: &[Cdd]) -> f64 {
        if !within_table(w.len(), pad) {
            return f64::INFINITY;
        }
        let (mut eh, mut es) = (0.0, 0.0);
        for (j, (&wh, &ws)) in self.height_weight.iter().zip(&self.slope_weight).enumerate() {
            let e = self.response(j, w, pad, targets[j]);
            let e = e.re.hi.hypot(e.im.hi);
            eh += wh * e;
            es += ws * e;
        }
        eh.max(es)
    }

    /// Line j's `e^{iωτ} − Σ_t w_t e^{iω(t − pad)}` in double-double.
    fn response(&self, j: usize, w: &[f64], pad: usize, target: Cdd) -> Cdd {
        // Node s_t = t − pad sits at index s_t + MAX_TAPS/2 − 1 of the table.
        let from = MAX_TAPS / 2 - 1 - pad;
        w.iter().zip(&self.powers[j][from..]).fold(target, |e, (&wt, zs)| e.sub(zs.scale(wt)))
    }

    /// The K-tap filter closest to `e^{iωτ}` on these lines in weighted least
    /// squares (row weights `√(A_j / Σ A + A_j Ω_j / Σ A Ω)`, real and
    /// imaginary parts), by Householder QR; `None` if that fails.
    #[must_use]
    pub fn least_squares(&self, taps: usize, pad: usize, tau: f64) -> Option<Vec<f64>> {
        self.least_squares_at(taps, pad, tau, &self.targets(tau))
    }

    fn least_squares_at(&self, taps: usize, pad: usize, tau: f64, targets: &[Cdd]) -> Option<Vec<f64>> {
        let rows = 2 * self.omega.len();
        if rows < taps || !within_table(taps, pad) {
            return None;
        }
        let scale: Vec<f64> = self.height_weight.iter().zip(&self.slope_weight).map(|(h, s)| (h + s).sqrt()).collect();
        let part = |r: usize, x: f64| scale[r / 2] * if r % 2 == 1 { x.sin() } else { x.cos() };
        let m = nalgebra::DMatrix::from_fn(rows, taps, |r, t| part(r, self.omega[r / 2] * (t as f64 - pad as f64)));
        let b = nalgebra::DVector::from_fn(rows, |r, _| part(r, self.omega[r / 2] * tau));
        let qr = m.qr();
        let (q, r) = (qr.q(), qr.r());
        let mut w: Vec<f64> = r.solve_upper_triangular(&(q.transpose() * b))?.iter().copied().collect();
        // Iterative refinement: the residual in double-double, the correction
        // by the same factors (f64 QR alone leaves the fit ~1e-15 from its optimum).
        for _ in 0..1 {
            let mut res = nalgebra::DVector::zeros(rows);
            for j in 0..self.omega.len() {
                let e = self.response(j, &w, pad, targets[j]);
                res[2 * j] = scale[j] * e.re.hi;
                res[2 * j + 1] = scale[j] * e.im.hi;
            }
            let dw = r.solve_upper_triangular(&(q.transpose() * res))?;
            for (x, d) in w.iter_mut().zip(dw.iter()) {
                *x += d;
            }
        }
        w.iter().all(|x| x.is_finite()).then_some(w)
    }

    /// The K-tap filter at `tau` (nodes `t − (K/2 − 1)`) of the two designs
    /// with the smaller error, and that error.
    #[must_use]
    pub fn best_filter(&self, taps: usize, tau: f64) -> (Vec<f64>, f64) {
        assert!((2..=MAX_TAPS).contains(&taps) && taps % 2 == 0, "an even tap count up to {MAX_TAPS}: {taps}");
        let pad = taps / 2 - 1;
        let targets = self.targets(tau);
        let lag = lagrange(taps, pad, tau);
        let e_lag = self.error_at(&lag, pad, &targets);
        if let Some(ls) = self.least_squares_at(taps, pad, tau, &targets) {
            let e_ls = self.error_at(&ls, pad, &targets);
            if e_ls < e_lag {
                return (ls, e_ls);
            }
        }
        (lag, e_lag)
    }
}

/// Nodes `t − pad`, t < taps, lie in the power table.
fn within_table(taps: usize, pad: usize) -> bool {
    pad < MAX_TAPS / 2 && taps <= MAX_TAPS / 2 + 1 + pad
}

/// A double-double number `hi + lo`, |lo| ≤ ulp(hi)/2 (about 32 digits).
#[derive(Debug, Clone, Copy)]
struct Dd {
    hi: f64,
    lo: f64,
}

impl From<f64> for Dd {
    fn from(hi: f64) -> Self {
        Self { hi, lo: 0.0 }
    }
}

/// `a + b` exactly as a sum of two doubles (Knuth).
fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd { hi: s, lo: (a - (s - bb)) + (b - bb) }
}

/// `s + e` renormalised, for |e| small beside |s|.
fn quick_two_sum(s: f64, e: f64) -> Dd {
    let hi = s + e;
    Dd { hi, lo: e - (hi - s) }
}

impl Dd {
    /// `a · b` exactly (the FMA gives the product's rounding error).
    fn prod(a: f64, b: f64) -> Self {
        let p = a * b;
        Self { hi: p, lo: a.mul_add(b, -p) }
    }
    fn add(self, o: Self) -> Self {
        let s = two_sum(self.hi, o.hi);
        quick_two_sum(s.hi, s.lo + self.lo + o.lo)
    }
    fn neg(self) -> Self {
        Self { hi: -self.hi, lo: -self.lo }
    }
    fn mul(self, o: Self) -> Self {
        let p = Self::prod(self.hi, o.hi);
        quick_two_sum(p.hi, p.lo + self.hi * o.lo + self.lo * o.hi)
    }
    fn scale(self, f: f64) -> Self {
        let p = Self::prod(self.hi, f);
        quick_two_sum(p.hi, p.lo + self.lo * f)
    }
    /// `self / o`: the f64 quotient and one correction from the remainder.
    fn div(self, o: Self) -> Self {
        let q1 = self.hi / o.hi;
        let r = self.add(o.scale(q1).neg());
        let q2 = r.hi / o.hi;
        quick_two_sum(q1, q2)
    }
}

/// A complex double-double.
#[derive(Debug, Clone, Copy)]
struct Cdd {
    re: Dd,
    im: Dd,
}

impl Cdd {
    /// `e^{iθ}`: Taylor series of `e^{iθ/2^m}` (|θ/2^m| ≤ 1/8, 30 terms
    /// leave < 1e-40) squared m times.
    fn expi(theta: Dd) -> Self {
        let mut m = 0;
        let mut x = theta;
        while x.hi.abs() > 0.125 {
            x = x.scale(0.5);
            m += 1;
        }
        let (mut re, mut im) = (Dd::from(1.0), Dd::from(0.0));
        let mut term = Cdd { re: Dd::from(1.0), im: Dd::from(0.0) };
        for k in 1..30 {
            // term ← term · iθ / k
            let next = Cdd { re: term.im.mul(x).neg(), im: term.re.mul(x) };
            term = Cdd { re: next.re.scale(1.0 / k as f64), im: next.im.scale(1.0 / k as f64) };
            re = re.add(term.re);
            im = im.add(term.im);
        }
        let mut z = Cdd { re, im };
        for _ in 0..m {
            z = z.mul(z);
        }
        z
    }
    fn mul(self, o: Self) -> Self {
        Self { re: self.re.mul(o.re).add(self.im.mul(o.im).neg()), im: self.re.mul(o.im).add(self.im.mul(o.re)) }
    }
    fn powu(self, n: usize) -> Self {
        let mut z = Cdd { re: Dd::from(1.0), im: Dd::from(0.0) };
        for _ in 0..n {
            z = z.mul(self);
        }
        z
    }
    fn scale(self, f: f64) -> Self {
        Self { re: self.re.scale(f), im: self.im.scale(f) }
    }
    fn conj(self) -> Self {
        Self { re: self.re, im: self.im.neg() }
    }
    fn sub(self, o: Self) -> Self {
        Self { re: self.re.add(o.re.neg()), im: self.im.add(o.im.neg()) }
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::iso8608::Iso8608Spec;

    /// Lagrange's weights reproduce polynomials of degree < K at the midpoint
    /// and at a fraction, to round-off.
    #[test]
    fn lagrange_is_exact_for_polynomials() {
        for (taps, tau) in [(8, 0.5), (12, 0.37), (26, 0.5)] {
            let pad = taps / 2 - 1;
            let w = lagrange(taps, pad, tau);
            for p in 0..taps as i32 {
                let exact = tau.powi(p);
                let got: f64 = w.iter().enumerate().map(|(t, wt)| wt * (t as f64 - pad as f64).powi(p)).sum();
                let scale: f64 = w.iter().enumerate().map(|(t, wt)| (wt * (t as f64 - pad as f64).powi(p)).abs()).sum();
                assert!((got - exact).abs() <= 1e-13 * scale.max(1.0), "K {taps} τ {tau} degree {p}: {got} vs {exact}");
            }
        }
    }

    /// On a coarse grid the least-squares filter errs far less than Lagrange's
    /// with as many taps, and each filter's computed error bounds what it does
    /// to a realisation of the road (direct summation of its sines at the
    /// nodes and at τ, any phases).
    #[test]
    fn error_bounds_the_interpolated_road() {
        let mut spec = Iso8608Spec::new(2e-6);
        spec.n_sines = 200;
        let step = 16.0 * 25.0 / 3.6 * 1e-3 / 2.0;
        let real0 = spec.realise(3, 0).unwrap_or_else(|e| panic!("{e}"));
        let lines = Lines::new(&real0.omega_rad_per_m, &real0.amplitude_m, step);
        for (taps, tau) in [(26, 0.5), (20, 0.3)] {
            let pad = taps / 2 - 1;
            let lag = lagrange(taps, pad, tau);
            let Some(ls) = lines.least_squares(taps, pad, tau) else { panic!("least squares failed") };
            let (e_lag, e_ls) = (lines.error(&lag, pad, tau), lines.error(&ls, pad, tau));
            assert!(e_ls < 1e-3 * e_lag, "K {taps}: least squares {e_ls:e}, Lagrange {e_lag:e}");
            for r in 0..4 {
                let real = spec.realise(5, r).unwrap_or_else(|e| panic!("{e}"));
                let scale = real.amplitude_sum_m();
                for x0 in [0.0, 1.234, 57.5] {
                    let exact = real.direct(x0 + tau * step).0;
                    for (w, bound) in [(&lag, e_lag), (&ls, e_ls)] {
                        let got: f64 = w.iter().enumerate().map(|(t, wt)| wt * real.direct(x0 + (t as f64 - pad as f64) * step).0).sum();
                        // Direct summation's own round-off: ~1e-15 of Σ A.
                        assert!(
                            (got - exact).abs() / scale <= bound + 1e-14,
                            "K {taps} x0 {x0}: {:e} > {bound:e}",
                            (got - exact).abs() / scale
                        );
                    }
                }
            }
        }
    }
}
