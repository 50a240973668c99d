//! The core's model in the fitted parameters, and its derivatives in their logarithms.

use super::*;
use num_complex::Complex64;
use std::f64::consts::PI;

use isolator_core::frequency::{transmissibility, Contact, Hysteretic};
use isolator_core::{Configuration, Params};

/// The core's parameters and loss factors of `v` (in [`NAMES`] order; c1 = c2 = 0).
pub fn model_params(v: &[f64; 6], two: bool) -> (Params, Hysteretic) {
    let p = Params {
        configuration: if two {
            Configuration::TwoDof
        } else {
            Configuration::SingleDof
        },
        m1: v[M1],
        m2: v[M2],
        k1: v[K1],
        k2: v[K2],
        c1: 0.0,
        c2: 0.0,
        ..Params::default()
    };
    (
        p,
        Hysteretic {
            eta1: v[ETA1],
            eta2: v[ETA2],
        },
    )
}

/// The model's (t1, t2) at `frequency_hz` (t2 = 0 for one mass), by the core.
pub fn model(v: &[f64; 6], two: bool, frequency_hz: f64) -> (Complex64, Complex64) {
    let (p, h) = model_params(v, two);
    let t = transmissibility(&p, &h, Contact::Free, 2.0 * PI * frequency_hz);
    (t.t1, t.t2)
}

/// The derivatives of (t1, t2) with respect to the logarithm of each parameter (p ∂/∂p), at
/// circular frequency `w`. With K1 = k1(1 + jη1), K2 = k2(1 + jη2), s2 = K2 − m2ω²,
/// s1 = K1 + K2 − m1ω², D = s1 s2 − K2²: t1 = K1 s2/D, t2 = K1 K2/D.
pub fn log_derivatives(v: &[f64; 6], two: bool, w: f64) -> [(Complex64, Complex64); 6] {
    let j = Complex64::new(0.0, 1.0);
    let w2 = w * w;
    let k1 = Complex64::new(v[K1], v[K1] * v[ETA1]);
    let zero = Complex64::new(0.0, 0.0);
    let mut out = [(zero, zero); 6];
    // dK/d ln k = K, dK/d ln η = j k η.
    let (dk1_lk, dk1_le) = (k1, j * v[K1] * v[ETA1]);
    if !two {
        let d = k1 - v[M1] * w2;
        let t = k1 / d;
        let dt_dk1 = (1.0 - t) / d;
        out[M1].0 = t * w2 / d * v[M1];
        out[K1].0 = dt_dk1 * dk1_lk;
        out[ETA1].0 = dt_dk1 * dk1_le;
        return out;
    }
    let k2 = Complex64::new(v[K2], v[K2] * v[ETA2]);
    let (dk2_lk, dk2_le) = (k2, j * v[K2] * v[ETA2]);
    let s2 = k2 - v[M2] * w2;
    let s1 = k1 + k2 - v[M1] * w2;
    let d = s1 * s2 - k2 * k2;
    let (t1, t2) = (k1 * s2 / d, k1 * k2 / d);
    // ∂D/∂K1 = s2, ∂D/∂K2 = s1 + s2 − 2K2, ∂D/∂m1 = −ω² s2, ∂D/∂m2 = −ω² s1.
    let dd_k2 = s1 + s2 - k2 * 2.0;
    let t1_k1 = (s2 - t1 * s2) / d;
    let t1_k2 = (k1 - t1 * dd_k2) / d;
    let t2_k1 = (k2 - t2 * s2) / d;
    let t2_k2 = (k1 - t2 * dd_k2) / d;
    out[M1] = (t1 * w2 * s2 / d * v[M1], t2 * w2 * s2 / d * v[M1]);
    out[M2] = ((t1 * w2 * s1 - k1 * w2) / d * v[M2], t2 * w2 * s1 / d * v[M2]);
    out[K1] = (t1_k1 * dk1_lk, t2_k1 * dk1_lk);
    out[ETA1] = (t1_k1 * dk1_le, t2_k1 * dk1_le);
    out[K2] = (t1_k2 * dk2_lk, t2_k2 * dk2_lk);
    out[ETA2] = (t1_k2 * dk2_le, t2_k2 * dk2_le);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::frf::test_data::TRUTH;

    #[test]
    fn log_derivatives_match_finite_differences_of_the_core_model() {
        for two in [true, false] {
            for hz in [10.0, 55.0, 80.0, 108.0, 200.0] {
                let d = log_derivatives(&TRUTH, two, 2.0 * PI * hz);
                for i in 0..6 {
                    let h: f64 = 1e-6;
                    let (mut up, mut dn) = (TRUTH, TRUTH);
                    up[i] *= h.exp();
                    dn[i] *= (-h).exp();
                    let (a, b) = (model(&up, two, hz), model(&dn, two, hz));
                    let fd = ((a.0 - b.0) / (2.0 * h), (a.1 - b.1) / (2.0 * h));
                    let scale = model(&TRUTH, two, hz).0.norm() + 1.0;
                    assert!(
                        (fd.0 - d[i].0).norm() < 1e-6 * scale,
                        "{two} {hz} {i}: {} {}",
                        fd.0,
                        d[i].0
                    );
                    assert!(
                        (fd.1 - d[i].1).norm() < 1e-6 * scale,
                        "{two} {hz} {i}: {} {}",
                        fd.1,
                        d[i].1
                    );
                }
            }
        }
    }
}
