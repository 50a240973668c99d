//! Matrix exponential by scaling and squaring with a Taylor kernel. nalgebra's `Matrix::exp`
//! needs std (and a dozen temporaries); this one runs on the target in three matrices.

use nalgebra::SMatrix;

/// The matrices this crate exponentiates: the 7-state isolator systems.
pub(crate) type Mat7 = SMatrix<f64, 7, 7>;

/// Scaled norm bound and Taylor degree: for ‖A/2^s‖₁ ≤ 1/2 the truncation error of degree 18
/// is below 0.5^19/19! ≈ 2e-23, far under double precision.
const SCALED_NORM: f64 = 0.5;
const DEGREE: usize = 18;
/// Largest first omitted Taylor term, relative (2^-56: an eighth of an f64 ulp).
const TRUNCATION: f64 = 1.0 / (1u64 << 56) as f64;

fn norm1(a: &Mat7) -> f64 {
    (0..7)
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `exp(A) − I` in place: `m` holds A on entry and, if true is returned, exp(A) − I on exit
/// (false: A is not finite or too large to exponentiate; `m` is then scratch).
///
/// Scaling and squaring with a Taylor kernel evaluated by Horner's rule in `m` and the two
/// matrices of `work` (the firmware runs this within a 4 KiB stack), and the result minus the
/// identity directly, so its small entries keep full relative precision. Squaring uses
/// (I + E)² − I = E·(2I + E) = 2E + E².
pub(crate) fn expm_minus_identity_in_place(m: &mut Mat7, work: &mut [Mat7; 2]) -> bool {
    if !m.iter().all(|x| x.is_finite()) {
        return false;
    }
    let mut squarings = 0;
    let mut norm = norm1(m);
    while norm > SCALED_NORM {
        // Halving is exact: no libm::exp2 (and its table) needed.
        *m *= 0.5;
        norm *= 0.5;
        squarings += 1;
        if squarings > 1100 {
            return false;
        }
    }
    // The lowest degree whose first omitted term θ^(m+1)/(m+1)! (θ = ‖A/2^s‖₁) is below 2^-56:
    // short steps need about 11 instead of 18 (each degree is one 7×7 product).
    let mut degree = 1;
    let mut omitted = norm * norm / 2.0;
    while degree < DEGREE && omitted > TRUNCATION {
        degree += 1;
        omitted *= norm / (degree + 1) as f64;
    }
    // E = A (I + A/2 (I + A/3 (… (I + A/n)))) − I  =  A·P with P = I + A/2·(…)
    let [p, t] = work;
    p.fill_with_identity();
    for k in (2..=degree).rev() {
        m.mul_to(p, t);
        *t /= k as f64;
        p.copy_from(t);
        for i in 0..7 {
            p[(i, i)] += 1.0;
        }
    }
    m.mul_to(p, t);
    for _ in 0..squarings {
        t.mul_to(t, p);
        *t *= 2.0;
        *t += &*p;
    }
    m.copy_from(t);
    m.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `exp(A)`, or `None` if `A` is not finite or too large to exponentiate.
    fn expm(a: &Mat7) -> Option<Mat7> {
        let (mut m, mut work) = (*a, [Mat7::zeros(); 2]);
        expm_minus_identity_in_place(&mut m, &mut work).then(|| m + Mat7::identity())
    }
    fn check(a: Mat7) {
        let ours = expm(&a).unwrap();
        let reference = a.exp();
        let err = (ours - reference).abs().max() / reference.abs().max().max(1.0);
        // nalgebra uses [13/13] Padé with fewer squarings: both agree to rounding times the norm.
        let tol = 1e-15 * norm1(&a).max(10.0);
        assert!(err < tol, "relative error {err:e} > {tol:e} for\n{a}");
    }

    #[test]
    fn matches_nalgebra_on_isolator_like_matrices() {
        // Harmonic block, spring-mass rows with a stiff k2 and a constant friction column.
        for &(scale, k2) in &[(0.01, 2.5), (0.3, 0.4), (1.0, 250.0), (4.0, 10.0), (30.0, 2.5)] {
            let mut a = Mat7::zeros();
            a[(0, 2)] = 1.0;
            a[(1, 3)] = 1.0;
            a[(2, 0)] = -(1.0 + k2);
            a[(2, 1)] = k2;
            a[(3, 0)] = k2 / 0.1;
            a[(3, 1)] = -k2 / 0.1;
            a[(2, 2)] = -0.05;
            a[(2, 4)] = -5.0;
            a[(3, 4)] = -5.0;
            a[(3, 6)] = -31.0;
            a[(4, 5)] = -0.9;
            a[(5, 4)] = 0.9;
            check(a * scale);
        }
    }

    #[test]
    fn matches_nalgebra_on_pseudo_random_matrices() {
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for scale in [1e-6, 0.1, 1.0, 3.0, 8.0] {
            let a = Mat7::from_fn(|_, _| next() * scale);
            check(a);
        }
    }

    #[test]
    fn rejects_non_finite() {
        let mut a = Mat7::zeros();
        a[(1, 2)] = f64::NAN;
        assert!(expm(&a).is_none());
    }
}
