//! The frequency-domain model of the paper's §5.3: the complex acceleration transmissibilities
//! of the friction-free system with hysteretic (structural) damping, its modes, and the
//! equivalent viscous dampers for the time domain. Standalone (f64, no allocation): nothing
//! here touches the stepper.
//!
//! # The model
//! Absolute displacements x1, x2 and base displacement u (eqs. 4.1–4.2, F = 0), each spring
//! with a complex stiffness that also carries the viscous damper of [`Params`] in parallel:
//!
//! ```text
//! K1(ω) = k1(1 + jη1) + jωc1,   K2(ω) = k2(1 + jη2) + jωc2
//! (K1 + K2 − m1ω²) X1 − K2 X2 = K1 U
//!        −K2 X1 + (K2 − m2ω²) X2 = 0
//! ```
//!
//! Accelerations are −ω² times displacements, so the acceleration transmissibilities equal
//! the displacement ones:
//!
//! ```text
//! T1 = ẍ1/ü = K1 (K2 − m2ω²) / D,   D = (K1 + K2 − m1ω²)(K2 − m2ω²) − K2²      (eq. 5.2)
//! T2 = ẍ2/ü = K2 / (K2 − m2ω²) · T1                                           (eq. 5.3)
//! ```
//!
//! Eq. 5.2 as transcribed has `ẍ1/u̇` on the left (read `ẍ1/ü`); its denominator's last two
//! terms, −k2²(1+jη2) − jk2²η2(1+jη2), are −K2² = −k2²(1+jη2)² written out, so it agrees with
//! the derivation above. Eq. 5.4's last term reads "model − model": it is measured − model,
//! as for the other three. Configuration 1 (m1 on k1 only): T1 = K1 / (K1 − m1ω²).
//!
//! # Friction
//! Friction is not in the linear model. The paper measured its FRFs "with friction set to
//! zero" (§5.3): that is [`Contact::Free`] (F = 0). [`Contact::Stuck`] is the other linear
//! limit: the friction DOF held to the base (in configuration 2 friction acts between m2 and
//! the base, eq. 4.2, so x2 = u: T2 = 1 and m1 sits on K1 + K2; in configuration 1 m1 itself
//! is held, T1 = 1).
//!
//! # Equivalent viscous damping
//! A hysteretic spring k(1 + jη) dissipates π η k X² per cycle of amplitude X at any
//! frequency; a viscous damper c dissipates π c ω X². They agree at ω when c = η k / ω; at a
//! mode's natural frequency ω_n, `c_eq = η k / ω_n` ([`equivalent_viscous`]).

use crate::params::{Configuration, Params};
use num_complex::Complex64;

/// The hysteretic loss factors of the two springs, k1(1 + jη1) and k2(1 + jη2). Frequency
/// domain only (not in [`crate::PARAMETERS`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Hysteretic {
    pub eta1: f64,
    pub eta2: f64,
}

/// Which linear limit of the friction contact the FRF is of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Contact {
    /// No friction (F = 0): the paper's FRF measurement (§5.3).
    #[default]
    Free,
    /// The friction DOF stuck to the base (m2 in configuration 2, m1 in configuration 1).
    Stuck,
}

/// The two acceleration transmissibilities at one frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transmissibility {
    /// ẍ1/ü, absolute over base acceleration.
    pub t1: Complex64,
    /// ẍ2/ü (0 in configuration 1: no second mass).
    pub t2: Complex64,
}

/// The complex stiffness k(1 + jη) + jωc of one spring with its parallel damper.
fn stiffness(k: f64, eta: f64, c: f64, omega: f64) -> Complex64 {
    Complex64::new(k, k * eta + c * omega)
}

/// The transmissibilities of `p` (masses, stiffnesses, viscous c1/c2, configuration; friction
/// and excitation are ignored) with loss factors `h`, at circular frequency `omega` (rad/s).
pub fn transmissibility(p: &Params, h: &Hysteretic, contact: Contact, omega: f64) -> Transmissibility {
    let w2 = omega * omega;
    let k1 = stiffness(p.k1, h.eta1, p.c1, omega);
    let zero = Complex64::new(0.0, 0.0);
    match (p.configuration, contact) {
        (Configuration::SingleDof, Contact::Free) => Transmissibility {
            t1: k1 / (k1 - p.m1 * w2),
            t2: zero,
        },
        (Configuration::SingleDof, Contact::Stuck) => Transmissibility {
            t1: Complex64::new(1.0, 0.0),
            t2: zero,
        },
        (Configuration::TwoDof, contact) => {
            let k2 = stiffness(p.k2, h.eta2, p.c2, omega);
            if contact == Contact::Stuck {
                let k = k1 + k2;
                return Transmissibility {
                    t1: k / (k - p.m1 * w2),
                    t2: Complex64::new(1.0, 0.0),
                };
            }
            let s2 = k2 - p.m2 * w2;
            let d = (k1 + k2 - p.m1 * w2) * s2 - k2 * k2;
            let t1 = k1 * s2 / d;
            Transmissibility { t1, t2: k2 / s2 * t1 }
        }
    }
}

/// The viscous damper that dissipates per cycle what a hysteretic spring k(1 + jη) does, at
/// circular frequency `omega` (rad/s): c_eq = η k / ω, N·s/m.
pub fn equivalent_viscous(eta: f64, k: f64, omega: f64) -> f64 {
    eta * k / omega
}

/// One mode of the friction-free system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Modal {
    /// Undamped natural frequency, rad/s (of the real eigenproblem K − ω²M).
    pub omega_undamped: f64,
    /// Natural frequency of the hysteretic system, rad/s: λ = ω_n²(1 + jη_n) is an eigenvalue
    /// of K* − λM with K* the complex stiffness matrix (viscous c1/c2 not included).
    pub omega: f64,
    /// Modal loss factor η_n = Im λ / Re λ.
    pub loss_factor: f64,
    /// Modal damping ratio ζ = η_n / 2 (equal peak amplitude at resonance for light damping).
    pub damping_ratio: f64,
    /// Equivalent viscous dampers (c1, c2) at this mode: c_i = η_i k_i / ω_n, N·s/m.
    pub c_eq: (f64, f64),
}

/// The modes of `p` with loss factors `h`, ascending in frequency; configuration 1 has one
/// (returned twice). Closed form: the roots of m1 m2 λ² − (m1 K2 + m2 (K1 + K2)) λ + K1 K2 = 0.
pub fn modes(p: &Params, h: &Hysteretic) -> [Modal; 2] {
    let k1 = Complex64::new(p.k1, p.k1 * h.eta1);
    let mode = |lambda: Complex64, undamped: f64| {
        let omega = libm::sqrt(lambda.re.max(0.0));
        let eta = if lambda.re > 0.0 { lambda.im / lambda.re } else { 0.0 };
        Modal {
            omega_undamped: undamped,
            omega,
            loss_factor: eta,
            damping_ratio: 0.5 * eta,
            c_eq: (
                equivalent_viscous(h.eta1, p.k1, omega),
                if p.configuration == Configuration::TwoDof {
                    equivalent_viscous(h.eta2, p.k2, omega)
                } else {
                    0.0
                },
            ),
        }
    };
    let (lo, hi) = p.natural_frequencies_squared();
    let (ulo, uhi) = (libm::sqrt(lo.max(0.0)), libm::sqrt(hi.max(0.0)));
    match p.configuration {
        Configuration::SingleDof => {
            let m = mode(k1 / p.m1, ulo);
            [m, m]
        }
        Configuration::TwoDof => {
            let k2 = Complex64::new(p.k2, p.k2 * h.eta2);
            let a = Complex64::new(p.m1 * p.m2, 0.0);
            let b = -(k2 * p.m1 + (k1 + k2) * p.m2);
            let c = k1 * k2;
            let disc = (b * b - a * c * 4.0).sqrt();
            // The larger root without cancellation, the smaller from the product c/a.
            let q = if (b.conj() * disc).re >= 0.0 {
                -(b + disc) * 0.5
            } else {
                -(b - disc) * 0.5
            };
            let (r1, r2) = (q / a, c / q);
            let (l1, l2) = if r1.re <= r2.re { (r1, r2) } else { (r2, r1) };
            [mode(l1, ulo), mode(l2, uhi)]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Simulator, PARAMETERS};
    use core::f64::consts::PI;

    fn two_dof(m1: f64, m2: f64, k1: f64, k2: f64) -> Params {
        let mut p = Params::default();
        for (n, v) in [
            ("configuration", 2.0),
            ("m1", m1),
            ("m2", m2),
            ("k1", k1),
            ("k2", k2),
            ("F", 0.0),
        ] {
            p.set(n, v).unwrap();
        }
        p.c1 = 0.0;
        p.c2 = 0.0;
        p
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    const H: Hysteretic = Hysteretic { eta1: 0.12, eta2: 0.08 };

    #[test]
    fn low_frequency_limit_is_one() {
        let p = two_dof(1.0, 0.3, 1e5, 4e4);
        let t = transmissibility(&p, &H, Contact::Free, 1e-3);
        assert!((t.t1 - 1.0).norm() < 1e-9 && (t.t2 - 1.0).norm() < 1e-9, "{t:?}");
        let mut p1 = p;
        p1.configuration = Configuration::SingleDof;
        assert!((transmissibility(&p1, &H, Contact::Free, 1e-3).t1 - 1.0).norm() < 1e-9);
        assert!((transmissibility(&p, &H, Contact::Stuck, 1e-3).t1 - 1.0).norm() < 1e-9);
    }

    #[test]
    fn high_frequency_slopes() {
        // Hysteretic only: T1 → −K1/(m1ω²) (−40 dB/decade), T2 → K1K2/(m1m2ω⁴) (−80 dB/decade).
        let p = two_dof(1.0, 0.3, 1e5, 4e4);
        let w = 1e5;
        let t = transmissibility(&p, &H, Contact::Free, w);
        let k1 = Complex64::new(p.k1, p.k1 * H.eta1);
        let k2 = Complex64::new(p.k2, p.k2 * H.eta2);
        assert!((t.t1 / (-k1 / (p.m1 * w * w)) - 1.0).norm() < 1e-4);
        assert!((t.t2 / (k1 * k2 / (p.m1 * p.m2 * w.powi(4))) - 1.0).norm() < 1e-4);
        let t10 = transmissibility(&p, &H, Contact::Free, 10.0 * w);
        assert!(rel(t.t1.norm() / t10.t1.norm(), 100.0) < 1e-4);
        assert!(rel(t.t2.norm() / t10.t2.norm(), 1e4) < 1e-4);
        // A viscous damper makes T1 fall as 1/ω: K1 → jωc1.
        let mut pv = p;
        pv.c1 = 10.0;
        let (a, b) = (
            transmissibility(&pv, &H, Contact::Free, 1e7).t1.norm(),
            transmissibility(&pv, &H, Contact::Free, 1e8).t1.norm(),
        );
        assert!(rel(a / b, 10.0) < 1e-3, "{}", a / b);
    }

    #[test]
    fn single_dof_peak_is_sqrt_one_plus_eta_squared_over_eta() {
        let mut p = two_dof(2.0, 1.0, 8e4, 0.0);
        p.configuration = Configuration::SingleDof;
        for eta in [0.02, 0.1, 0.5] {
            let h = Hysteretic { eta1: eta, eta2: 0.0 };
            let wn = libm::sqrt(p.k1 / p.m1);
            let peak = transmissibility(&p, &h, Contact::Free, wn).t1.norm();
            let expect = libm::sqrt(1.0 + eta * eta) / eta;
            assert!(rel(peak, expect) < 1e-12, "{peak} {expect}");
            // ω_n is the maximum (the numerator's modulus does not depend on ω).
            for f in [0.99, 1.01] {
                assert!(transmissibility(&p, &h, Contact::Free, f * wn).t1.norm() < peak);
            }
            let m = modes(&p, &h)[0];
            assert!(rel(m.omega, wn) < 1e-12 && rel(m.loss_factor, eta) < 1e-12);
        }
    }

    #[test]
    fn equivalent_viscous_matches_at_the_natural_frequency() {
        // c_eq = ηk/ω_n: the same imaginary stiffness, so the same T (and energy per cycle,
        // π·Im K·X²) at ω_n; away from it they differ.
        let mut p = two_dof(2.0, 1.0, 8e4, 0.0);
        p.configuration = Configuration::SingleDof;
        let h = Hysteretic { eta1: 0.1, eta2: 0.0 };
        let m = modes(&p, &h)[0];
        let wn = m.omega;
        assert!(rel(m.c_eq.0, 0.1 * 8e4 / wn) < 1e-15);
        let mut pv = p;
        pv.c1 = equivalent_viscous(h.eta1, p.k1, wn);
        let none = Hysteretic::default();
        let (th, tv) = (
            transmissibility(&p, &h, Contact::Free, wn).t1,
            transmissibility(&pv, &none, Contact::Free, wn).t1,
        );
        assert!((th - tv).norm() < 1e-12 * th.norm());
        // Energy per cycle of X = 1 mm: π η k X² and ∮ c ẋ dx by quadrature.
        let (x, n) = (1e-3, 4000);
        let dt = 2.0 * PI / wn / n as f64;
        let visc: f64 = (0..n)
            .map(|i| pv.c1 * libm::pow(x * wn * libm::cos(wn * i as f64 * dt), 2.0) * dt)
            .sum();
        assert!(rel(visc, PI * h.eta1 * p.k1 * x * x) < 1e-9);
    }

    #[test]
    fn modes_match_the_undamped_and_the_peaks() {
        let p = two_dof(1.0, 0.3, 1e5, 4e4);
        let ms = modes(&p, &Hysteretic::default());
        let (lo, hi) = p.natural_frequencies_squared();
        assert!(rel(ms[0].omega, libm::sqrt(lo)) < 1e-12 && rel(ms[1].omega, libm::sqrt(hi)) < 1e-12);
        assert!(ms[0].loss_factor.abs() < 1e-15);
        // Equal loss factors: proportional damping, each mode's loss factor is η.
        let h = Hysteretic { eta1: 0.05, eta2: 0.05 };
        for m in modes(&p, &h) {
            assert!(rel(m.loss_factor, 0.05) < 1e-12 && rel(m.omega, m.omega_undamped) < 1e-12);
        }
        // The eigenvalues make det(K* − λM) vanish.
        for m in modes(&p, &H) {
            let l = Complex64::new(m.omega * m.omega, m.omega * m.omega * m.loss_factor);
            let k1 = Complex64::new(p.k1, p.k1 * H.eta1);
            let k2 = Complex64::new(p.k2, p.k2 * H.eta2);
            let det = (k1 + k2 - l * p.m1) * (k2 - l * p.m2) - k2 * k2;
            assert!(det.norm() < 1e-9 * (p.k1 * p.k2), "{det}");
        }
        // The names of the parameters used are the core's.
        assert!(["m1", "m2", "k1", "k2", "c1", "c2"]
            .iter()
            .all(|n| PARAMETERS.iter().any(|q| q.name == *n)));
    }

    #[test]
    fn stuck_secondary_is_a_single_dof_on_both_springs() {
        let p = two_dof(1.0, 0.3, 1e5, 4e4);
        let w = 250.0;
        let t = transmissibility(&p, &H, Contact::Stuck, w);
        let k = Complex64::new(p.k1 + p.k2, p.k1 * H.eta1 + p.k2 * H.eta2);
        assert!((t.t1 - k / (k - p.m1 * w * w)).norm() < 1e-12 && t.t2 == Complex64::new(1.0, 0.0));
    }

    /// Steady-state amplitude and phase of a1 of the exact stepper under a_in = sin ωt (ramps
    /// over 400 steps a period) against T1 (viscous c1/c2, η = 0), at five frequencies through
    /// both resonances: the complex error over |T1| is below 1e-6 (measured 5e-10 – 6e-8, the
    /// rest of the transients) once the ramps' sinc² is applied, 2.06e-5 without it.
    #[test]
    fn agrees_with_the_time_domain_core() {
        let mut p = two_dof(1.0, 0.4, 1e5, 3e4);
        p.set("excitation", 0.0).unwrap();
        p.c1 = 25.0;
        p.c2 = 6.0;
        let none = Hysteretic::default();
        let ms = modes(&p, &none);
        for w in [
            0.5 * ms[0].omega,
            ms[0].omega,
            0.5 * (ms[0].omega + ms[1].omega),
            ms[1].omega,
            3.0 * ms[1].omega,
        ] {
            let period = 2.0 * PI / w;
            let n = 400; // steps per period: the ramps' fundamental is sinc² = 1 − 1e-5 off
            let dt = period / n as f64;
            let mut sim = Simulator::<f64>::new(&p, dt).unwrap();
            // Transients decay as exp(−ζωt), ζ ≥ 0.03 here: 3 s is ample.
            let settle = (3.0 / period).ceil() as usize;
            let mut t_prev = 0.0;
            for i in 0..settle * n {
                let t = (i + 1) as f64 * dt;
                sim.advance(dt, libm::sin(w * t_prev), libm::sin(w * t)).unwrap();
                t_prev = t;
            }
            // Project a1 on sin and cos over 4 whole periods: a1 = Re(T1 e^{jωt})/j-form.
            let (mut s, mut c) = (0.0, 0.0);
            let cycles = 4 * n;
            for i in 0..cycles {
                let t = (settle * n + i + 1) as f64 * dt;
                sim.advance(dt, libm::sin(w * t_prev), libm::sin(w * t)).unwrap();
                t_prev = t;
                let a1 = sim.a1();
                s += a1 * libm::sin(w * t);
                c += a1 * libm::cos(w * t);
            }
            // sin ωt = Im e^{jωt}, so a1 = Im(T1 e^{jωt}) = Re T1 sin ωt + Im T1 cos ωt.
            let measured = Complex64::new(2.0 * s / cycles as f64, 2.0 * c / cycles as f64);
            // The ramps are the piecewise-linear interpolant of sin ωt, whose component at ω is
            // sinc²(ω dt/2) = 1 − (π/n)²/3 + … (2.06e-5 low): the stepper is exact for it.
            let x = 0.5 * w * dt;
            let sinc2 = libm::pow(libm::sin(x) / x, 2.0);
            let model = transmissibility(&p, &none, Contact::Free, w).t1;
            let err = (measured - model * sinc2).norm() / model.norm();
            assert!(err < 1e-6, "ω = {w}: {measured} vs {model}, {err:e}");
        }
    }
}
