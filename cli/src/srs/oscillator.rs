//! The ramp-invariant SDOF filter of one natural frequency, and its residual in closed form.

use super::Point;
use std::f64::consts::PI;

/// One oscillator discretized for one sample interval h. Its state is s = (z/h², z'/h), so
/// that the input enters with unit weight: s_{k+1} = Φ s_k + g0 a_k + g1 a_{k+1}, exact for a
/// base acceleration linear between the samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Oscillator {
    /// ω, rad/s.
    pub omega: f64,
    /// ζω, 1/s.
    pub sigma: f64,
    /// Sample interval, s.
    pub h: f64,
    pub phi: [[f64; 2]; 2],
    pub g0: [f64; 2],
    pub g1: [f64; 2],
}

/// u(1), u'(1) of u'' + p u' + q u = −(f0 + f1 τ), u(0) = c0, u'(0) = c1, by its Taylor series
/// in τ. Exact to rounding for q ≤ π² (up to the Nyquist frequency): the terms fall
/// factorially and no two nearly equal ones are subtracted, at any q (no cancellation at
/// low frequencies, where closed forms such as 1 − sin(K)/K lose digits).
fn unit_flow(p: f64, q: f64, c0: f64, c1: f64, f0: f64, f1: f64) -> [f64; 2] {
    let (mut a, mut b) = (c0, c1);
    let (mut u, mut du) = (c0 + c1, c1);
    let mut scale = c0.abs() + c1.abs() + f0.abs() + f1.abs();
    for n in 0..400 {
        let nf = n as f64;
        let f = match n {
            0 => f0,
            1 => f1,
            _ => 0.0,
        };
        let c = (-p * (nf + 1.0) * b - q * a - f) / ((nf + 1.0) * (nf + 2.0));
        u += c;
        du += (nf + 2.0) * c;
        scale = scale.max(c.abs());
        if n >= 3 && b.abs() + c.abs() <= 1e-18 * scale {
            break;
        }
        (a, b) = (b, c);
    }
    [u, du]
}

impl Oscillator {
    /// The oscillator of natural frequency `f` Hz and quality factor `q` (> 0.5) for samples
    /// `h` s apart.
    pub fn new(f: f64, q: f64, h: f64) -> Self {
        let omega = 2.0 * PI * f;
        let sigma = omega / (2.0 * q);
        let (p, w2) = (2.0 * sigma * h, (omega * h).powi(2));
        let c0 = unit_flow(p, w2, 1.0, 0.0, 0.0, 0.0);
        let c1 = unit_flow(p, w2, 0.0, 1.0, 0.0, 0.0);
        Oscillator {
            omega,
            sigma,
            h,
            phi: [[c0[0], c1[0]], [c0[1], c1[1]]],
            g0: unit_flow(p, w2, 0.0, 0.0, 1.0, -1.0),
            g1: unit_flow(p, w2, 0.0, 0.0, 0.0, 1.0),
        }
    }

    /// Damped natural frequency, rad/s.
    pub fn omega_d(&self) -> f64 {
        (self.omega * self.omega - self.sigma * self.sigma).sqrt()
    }

    /// Absolute acceleration −(2ζω z' + ω² z) of state `s`, m/s².
    fn acceleration(&self, s: [f64; 2]) -> f64 {
        let h = self.h;
        -((self.omega * h).powi(2) * s[0] + 2.0 * self.sigma * h * s[1])
    }

    /// The state after one step from `s` with the input going from `a0` to `a1`.
    #[inline]
    fn step(&self, s: [f64; 2], a0: f64, a1: f64) -> [f64; 2] {
        let (p, g0, g1) = (&self.phi, &self.g0, &self.g1);
        [
            p[0][0] * s[0] + p[0][1] * s[1] + g0[0] * a0 + g1[0] * a1,
            p[1][0] * s[0] + p[1][1] * s[1] + g0[1] * a0 + g1[1] * a1,
        ]
    }

    /// The recursion y_k = b0 a_k + b1 a_{k−1} + b2 a_{k−2} − a1 y_{k−1} − a2 y_{k−2} from a to
    /// the absolute acceleration y: `([b0, b1, b2], [a1, a2])` (ISO 18431-4's form).
    pub fn recursion(&self) -> ([f64; 3], [f64; 2]) {
        let p = &self.phi;
        let tr = p[0][0] + p[1][1];
        let det = p[0][0] * p[1][1] - p[0][1] * p[1][0];
        // C (zI + Φ − tr Φ I)(g0 + z g1) with C the output row: y = C s.
        let c = |v: [f64; 2]| self.acceleration(v);
        let m = |v: [f64; 2]| {
            [
                (p[0][0] - tr) * v[0] + p[0][1] * v[1],
                p[1][0] * v[0] + (p[1][1] - tr) * v[1],
            ]
        };
        ([c(self.g1), c(self.g0) + c(m(self.g1)), c(m(self.g0))], [-tr, det])
    }

    /// The spectrum point of the samples `a` (h apart; the oscillator at rest at the first).
    pub fn response(&self, a: &[f64]) -> Point {
        let mut s = [0.0, 0.0];
        let (mut hi, mut lo, mut zmax) = (0.0f64, 0.0f64, 0.0f64);
        for w in a.windows(2) {
            s = self.step(s, w[0], w[1]);
            let y = self.acceleration(s);
            hi = hi.max(y);
            lo = lo.min(y);
            zmax = zmax.max(s[0].abs());
        }
        let h = self.h;
        let (z, dz) = (s[0] * h * h, s[1] * h);
        let (w2, sg) = (self.omega * self.omega, self.sigma);
        // After the record (a = 0): y and z both decay freely; y' = z'(4σ² − ω²) + 2σω² z.
        let y0 = -(w2 * z + 2.0 * sg * dz);
        let dy0 = dz * (4.0 * sg * sg - w2) + 2.0 * sg * w2 * z;
        let (rhi, rlo) = self.free_decay_extrema(y0, dy0);
        let (zhi, zlo) = self.free_decay_extrema(z, dz);
        let zprimary = zmax * h * h;
        Point {
            frequency_hz: self.omega / (2.0 * PI),
            primary_positive: hi,
            primary_negative: -lo,
            residual_positive: rhi,
            residual_negative: -rlo,
            pvss: self.omega * zprimary.max(zhi).max(-zlo),
            pvss_primary: self.omega * zprimary,
        }
    }

    /// Largest and smallest value over τ ≥ 0 of the free damped vibration x(τ) with x(0) = x0,
    /// x'(0) = dx0: x(0) and the first two stationary points (later ones are smaller in
    /// magnitude by e^(−σπ/ω_d) a half period). Exact, in closed form.
    pub fn free_decay_extrema(&self, x0: f64, dx0: f64) -> (f64, f64) {
        let (sg, wd) = (self.sigma, self.omega_d());
        // x = e^(−στ)(A cos ω_d τ + B sin ω_d τ); x' = e^(−στ)(P cos − R sin).
        let (a, b) = (x0, (dx0 + sg * x0) / wd);
        let (p, r) = (b * wd - sg * a, a * wd + sg * b);
        let x = |theta: f64| (-sg * theta / wd).exp() * (a * theta.cos() + b * theta.sin());
        let (mut hi, mut lo) = (x0, x0);
        if p != 0.0 || r != 0.0 {
            let first = p.atan2(r).rem_euclid(PI);
            for theta in [first, first + PI] {
                let v = x(theta);
                hi = hi.max(v);
                lo = lo.min(v);
            }
        }
        (hi, lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 18431-4 / Smallwood's closed-form coefficients for the absolute acceleration.
    fn smallwood(f: f64, q: f64, h: f64) -> ([f64; 3], [f64; 2]) {
        let w = 2.0 * PI * f;
        let z = 1.0 / (2.0 * q);
        let e = (-z * w * h).exp();
        let k = w * (1.0 - z * z).sqrt() * h;
        let (c, s) = (e * k.cos(), e * k.sin());
        let sp = s / k;
        ([1.0 - sp, 2.0 * (sp - c), e * e - sp], [-2.0 * c, e * e])
    }

    #[test]
    fn the_state_space_filter_is_smallwoods_recursion() {
        // Tolerance: 1e-12 of the largest coefficient where ωh ≥ 0.05, where the closed forms
        // lose few digits; measured ≤ 3e-15. At ωh = 1e-3 the closed form's 1 − sin K/K loses
        // about 6 digits, so 1e-9 there.
        for (f, q, h, tol) in [
            (100.0, 10.0, 1e-4, 1e-12),
            (1000.0, 2.0, 1e-4, 1e-12),
            (2000.0, 50.0, 1e-4, 1e-12),
            (4999.0, 0.6, 1e-4, 1e-12),
            (1.6, 10.0, 1e-4, 1e-9),
        ] {
            let (b, a) = Oscillator::new(f, q, h).recursion();
            let (sb, sa) = smallwood(f, q, h);
            let scale = sb.iter().chain(&sa).fold(0.0f64, |m, v| m.max(v.abs()));
            for (x, y) in b.iter().chain(&a).zip(sb.iter().chain(&sa)) {
                assert!(
                    (x - y).abs() <= tol * scale,
                    "f {f} q {q}: {b:?} {a:?} vs {sb:?} {sa:?}"
                );
            }
        }
    }

    #[test]
    fn free_decay_extrema_match_a_dense_scan() {
        // Tolerance 1e-6 relative: the scan's grid of 2e5 points a period finds each extremum
        // within (π/2e5)²/2 ≈ 1e-10 of its value.
        let o = Oscillator::new(3.0, 5.0, 1e-3);
        let (sg, wd) = (o.sigma, o.omega_d());
        for (x0, dx0) in [(1.0, 0.0), (0.0, 1.0), (-0.3, 20.0), (2.0, -50.0), (-1.0, 0.5)] {
            let (a, b) = (x0, (dx0 + sg * x0) / wd);
            let (mut hi, mut lo) = (f64::MIN, f64::MAX);
            for i in 0..1_000_000 {
                let t = i as f64 * (5.0 * 2.0 * PI / wd) / 1e6;
                let v = (-sg * t).exp() * (a * (wd * t).cos() + b * (wd * t).sin());
                (hi, lo) = (hi.max(v), lo.min(v));
            }
            let (h2, l2) = o.free_decay_extrema(x0, dx0);
            let m = hi.abs().max(lo.abs());
            assert!(
                (h2 - hi).abs() <= 1e-6 * m && (l2 - lo).abs() <= 1e-6 * m,
                "{x0} {dx0}: {h2} {l2} vs {hi} {lo}"
            );
        }
    }
}
