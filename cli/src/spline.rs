//! The base acceleration of a sampled base displacement, in the form the core takes.
//!
//! The core's external input is an acceleration linear between samples. Integrated twice, such
//! an acceleration is a cubic spline: so the acceleration of a displacement record u(t_i) is
//! the second derivative of the cubic spline through its samples, at the samples. Fed back to
//! the core, it moves the base through every sample exactly (to rounding), with no numerical
//! differentiation of the record. The spline starts at rest (u'(t_0) = 0, the model's base is
//! at rest at t = 0) and ends with zero acceleration (the natural end: after the record the
//! base keeps its final velocity, the core holding a_in = 0).

use anyhow::{bail, Result};

/// Second derivatives M_i (m/s²) of the cubic spline through (time_i, u_i) with u'(time_0) = 0
/// and M_n = 0: the tridiagonal system of the spline's C² conditions, solved by elimination
/// (Thomas's algorithm; diagonally dominant, so stable without pivoting). `time` must increase.
pub fn acceleration_of_displacement(time: &[f64], u: &[f64]) -> Result<Vec<f64>> {
    assert_eq!(time.len(), u.len());
    let n = time.len();
    if n < 2 {
        bail!("a displacement record needs at least 2 samples (got {n})");
    }
    let h: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (u[i + 1] - u[i]) / h[i]).collect();
    // Unknowns M_0..M_{n-2} (M_{n-1} = 0). Row 0 is the clamped start,
    // 2 h_0 M_0 + h_0 M_1 = 6 (slope_0 − 0); row i the continuity of u' at sample i,
    // h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (slope_i − slope_{i-1}).
    let m = n - 1;
    let mut diag = vec![0.0; m];
    let mut upper = vec![0.0; m];
    let mut rhs = vec![0.0; m];
    diag[0] = 2.0 * h[0];
    upper[0] = h[0];
    rhs[0] = 6.0 * slope[0];
    for i in 1..m {
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        upper[i] = h[i];
        rhs[i] = 6.0 * (slope[i] - slope[i - 1]);
    }
    // The last unknown's upper neighbour is M_{n-1} = 0: its coefficient drops out.
    upper[m - 1] = 0.0;
    // Row i's lower coefficient is h_{i-1}.
    for i in 1..m {
        let w = h[i - 1] / diag[i - 1];
        diag[i] -= w * upper[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    let mut acc = vec![0.0; n];
    for i in (0..m).rev() {
        acc[i] = (rhs[i] - upper[i] * acc[i + 1]) / diag[i];
    }
    if let Some(i) = acc.iter().position(|a| !a.is_finite()) {
        bail!(
            "the acceleration of the displacement record is not finite at time {} s (samples too close for their change)",
            time[i]
        );
    }
    Ok(acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spline through the samples of a cubic with u'(0) = 0 and u''(end) = 0 is that
    /// cubic: its second derivative comes back at every sample, on an uneven grid.
    #[test]
    fn a_cubic_that_meets_the_end_conditions_comes_back() {
        // u = 3t² − t³/2 on [0, 2]: u'(0) = 0, u'' = 6 − 3t, u''(2) = 0.
        let time = [0.0, 0.1, 0.35, 0.5, 0.9, 1.2, 1.7, 2.0];
        let u: Vec<f64> = time.iter().map(|t| 3.0 * t * t - t * t * t / 2.0).collect();
        let acc = acceleration_of_displacement(&time, &u).unwrap();
        for (t, a) in time.iter().zip(&acc) {
            assert!((a - (6.0 - 3.0 * t)).abs() < 1e-12, "t = {t}: {a}");
        }
    }

    #[test]
    fn one_sample_is_refused() {
        let e = acceleration_of_displacement(&[0.0], &[0.0]).unwrap_err();
        assert!(e.to_string().contains("at least 2 samples"), "{e}");
    }
}
