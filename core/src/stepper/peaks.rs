//! The running peaks of |x1|, |x2| and |x1 − x2|: raised at each step's end, and inside a
//! step only where [`Simulator::peaks_in_reach`] says an extremum may pass them, by a search
//! on the quantity's Taylor polynomial. Also the rest of taking a step's end state.

use super::screen::greater;
use super::Simulator;
use crate::poly::Poly;
use crate::scalar::Real;
use crate::series::Series;
use crate::system::{Mode, HC, HS, N, ONE, Z1, Z2};

/// Raises `peak` to |p| at an extremum of the polynomial p inside [0, t_stop] (`d`: scratch).
#[inline(never)]
fn raise_peak<T: Real>(p: &Poly<T>, d: &mut Poly<T>, t_stop: T, peak: &mut T) {
    // Σ|c_k|·t^k bounds |p| on [0, t_stop]: below the running peak, no extremum can matter
    // (enlarged by far more than its rounding, so rounding never skips one).
    if p.bound(t_stop) * (T::one() + T::SLACK) < *peak {
        return;
    }
    p.derivative_into(d);
    if let Some(r) = d.sign_change_within(t_stop) {
        *peak = peak.max(p.eval(r).abs());
    }
}

impl<T: Real> Simulator<T> {
    /// Takes the segment's end state: friction work, external base motion, peaks.
    pub(crate) fn accept(&mut self, x0: &[T; N], x1: &[T; N], tau: T) {
        let base = self.base_motion(x0, x1, tau);
        self.accept_with_base(x1[self.system.fz] - x0[self.system.fz], x1, tau, base[1]);
    }

    /// Takes a quiet internal step to `x1`, the friction DOF moved by `dz` (m): its peaks
    /// (searched only where they may be passed) and the rest of [`Self::accept_with_base`].
    #[inline(always)]
    pub(crate) fn accept_quiet(&mut self, dz: T, x1: &[T; N]) {
        let (x0, h) = (&self.s.x, self.tables.h);
        let base = self.base_motion(x0, x1, h);
        let reach = self.peaks_in_reach(x0, x1, h, base);
        if reach != [false; 3] {
            self.s.peak = self.peaks_over_step(x0, reach);
        }
        self.accept_with_base(dz, x1, h, base[1]);
    }

    /// [`Self::accept`] with the friction DOF's displacement increment `dz` (m) and the base
    /// displacement and velocity at the end already known.
    // Inlined into every sweep run and quiet step (feature `inline-hot`); out of line on the
    // firmware, where its frame would grow the Taylor segment's.
    #[cfg_attr(feature = "inline-hot", inline(always))]
    #[cfg_attr(not(feature = "inline-hot"), inline)]
    pub(crate) fn accept_with_base(&mut self, dz: T, x1: &[T; N], tau: T, (u, vb): (T, T)) {
        let m = &self.system;
        let sg = self.s.mode.sigma::<T>();
        if sg != T::zero() {
            // Slip direction is fixed within the segment, so the work is σF·Δz exactly.
            self.s.dissipated += m.f_kin * sg * dz;
        }
        if !m.pulse() {
            (self.s.ub, self.s.vb) = (u, vb);
        }
        self.s.x = *x1;
        self.s.just_switched = false;
        self.raise_peaks_at_end(x1[Z1], x1[Z2], u);
        if self.s.mode == Mode::Stick {
            self.s.stuck_time += tau;
        }
    }

    /// Raises the running peaks of |x1|, |x2| and |x1 − x2| to their values at a step's end, where
    /// the masses' displacements are `z1`, `z2` and the base's `u` (m).
    #[inline(always)]
    pub(crate) fn raise_peaks_at_end(&mut self, z1: T, z2: T, u: T) {
        let p = &mut self.s.peak;
        p[0] = greater(p[0], (z1 + u).abs());
        if self.system.two_dof() {
            p[1] = greater(p[1], (z2 + u).abs());
            p[2] = greater(p[2], (z1 - z2).abs());
        }
    }

    /// The running peaks raised by the extrema of |x1|, |x2| (with the base) and |x1 − x2|
    /// (those `which` selects) within [0, t_stop] of the series' segment.
    #[inline(never)]
    pub(crate) fn peaks_through(&self, series: &Series<T>, t_stop: T, which: [bool; 3]) -> [T; 3] {
        let m = &self.system;
        let (u, n) = (&series.u, series.n);
        let pulse = m.pulse();
        let (ub, vb, c0, s0) = (self.s.ub, self.s.vb, u[0][HC], u[0][HS]);
        let base = |k: usize| match (pulse, k) {
            (true, _) if self.s.pulse_active => m.half_u * (u[k][ONE] - u[k][HC]),
            (true, _) => T::zero(),
            (false, 0) => ub,
            (false, 1) => vb,
            (false, 2) => c0 * T::of(0.5),
            (false, 3) => s0 / T::of(6.0),
            (false, _) => T::zero(),
        };
        self.raise_peaks(n, t_stop, which, |i, k| match i {
            0 => u[k][Z1] + base(k),
            1 => u[k][Z2] + base(k),
            _ => u[k][Z1] - u[k][Z2],
        })
    }

    /// [`Self::peaks_through`] a whole quiet step from `x0`, by the peak rows (feature
    /// `peak-rows`): the quantities' terms without the state's series.
    #[cfg(feature = "peak-rows")]
    #[inline(never)]
    pub(crate) fn peaks_over_step(&self, x0: &[T; N], which: [bool; 3]) -> [T; 3] {
        let (m, tables) = (&self.system, &self.tables);
        let family = self.s.mode.family().index();
        let (rows, n) = (&tables.peak_rows[family], tables.peak_terms[family]);
        let mut x = *x0;
        x[ONE] = self.s.mode.sigma::<T>() * m.f_kin;
        let (u0, vb) = (self.base().0, self.s.vb);
        let external = !m.pulse();
        // The selected quantities' terms, from the rows a column per state (fixed lengths,
        // held in registers), then the searches.
        let mut terms = [[T::zero(); crate::scalar::MAX_TAYLOR_TERMS + 1]; 3];
        for (i, terms) in terms.iter_mut().enumerate().filter(|&(i, _)| which[i]) {
            terms[0] = match i {
                0 => x0[Z1] + u0,
                1 => x0[Z2] + u0,
                _ => x0[Z1] - x0[Z2],
            };
            for (column, &xj) in rows[i].iter().zip(&x) {
                for (t, &r) in terms[1..].iter_mut().zip(column) {
                    *t += r * xj;
                }
            }
            if external && i < 2 {
                terms[1] += vb;
            }
        }
        self.raise_peaks(n, tables.h, which, |i, k| terms[i][k])
    }

    /// [`Self::peaks_through`] a whole quiet step from `x0` by the state's series (without
    /// the peak rows: the firmware's flash).
    #[cfg(not(feature = "peak-rows"))]
    #[inline(never)]
    pub(crate) fn peaks_over_step(&self, x0: &[T; N], which: [bool; 3]) -> [T; 3] {
        self.peaks_over_step_by_series(x0, which)
    }

    /// [`Self::peaks_through`] a whole quiet step from `x0` by the state's series.
    #[cfg_attr(all(feature = "peak-rows", not(test)), allow(dead_code))]
    #[inline(always)]
    pub(crate) fn peaks_over_step_by_series(&self, x0: &[T; N], which: [bool; 3]) -> [T; 3] {
        let mut series = Series::EMPTY;
        self.tables
            .expand(&self.system, &mut series, self.s.mode, x0, self.tables.h);
        self.peaks_through(&series, self.tables.h, which)
    }

    /// The running peaks raised by the extrema within [0, t_stop] of the quantities `which`
    /// selects (of |x1|, |x2|, |x1 − x2|), whose k-th Taylor terms are `term(quantity, k)`,
    /// k = 0..=n.
    #[inline(always)]
    pub(crate) fn raise_peaks(
        &self,
        n: usize,
        t_stop: T,
        which: [bool; 3],
        term: impl Fn(usize, usize) -> T,
    ) -> [T; 3] {
        let mut peaks = self.s.peak;
        // Two polynomial buffers serve all three quantities (the firmware's stack).
        let (mut p, mut d) = (Poly::zero(n), Poly::zero(n));
        let quantities = if self.system.two_dof() { 3 } else { 1 };
        for (i, (peak, _)) in peaks
            .iter_mut()
            .zip(which)
            .enumerate()
            .take(quantities)
            .filter(|(_, (_, w))| *w)
        {
            for (k, c) in p.c.iter_mut().enumerate().take(n + 1) {
                *c = term(i, k);
            }
            raise_peak(&p, &mut d, t_stop, peak);
        }
        peaks
    }
}

#[cfg(all(test, feature = "peak-rows"))]
mod tests {
    use crate::{Params, Simulator};

    /// The two ways to a quiet step's peaks, the rows (the host's) and the series (the
    /// firmware's), agree to rounding at every step of pulses that slide, stick and move
    /// freely, in one and two DOF, with the pulse and with a held external input.
    #[test]
    fn peak_rows_agree_with_the_series() {
        let cases: &[&[(&str, f64)]] = &[
            &[("F", 0.5)],
            &[("F", 4.0), ("k2", 250.0)],
            &[("F", 0.0)],
            &[("configuration", 1.0), ("F", 2.0)],
            &[("excitation", 0.0), ("F", 0.5)],
        ];
        for sets in cases {
            let mut p = Params::default();
            for &(name, value) in *sets {
                p.set(name, value).unwrap();
            }
            let tp = p.effective_pulse_duration().max(1.0);
            let mut sim = Simulator::<f64>::new(&p, tp / 400.0).unwrap();
            if p.excitation == crate::Excitation::External {
                sim.set_base_acceleration(3.0).unwrap();
            }
            // Below the running peaks, nothing is raised: search from zero peaks instead.
            let mut searched = 0;
            for _ in 0..1200 {
                let x0 = sim.s.x;
                let peak = sim.s.peak;
                sim.s.peak = [0.0; 3];
                let (rows, series) = (
                    sim.peaks_over_step(&x0, [true; 3]),
                    sim.peaks_over_step_by_series(&x0, [true; 3]),
                );
                sim.s.peak = peak;
                for (r, s) in rows.iter().zip(&series) {
                    assert!(
                        (r - s).abs() <= 1e-12 * (1.0 + s.abs()),
                        "{sets:?} t = {}: {rows:?} vs {series:?}",
                        sim.s.t
                    );
                }
                searched += (rows != [0.0; 3]) as u32;
                sim.step().unwrap();
            }
            assert!(searched > 0, "{sets:?}: only {searched} steps with a peak inside");
        }
    }
}
