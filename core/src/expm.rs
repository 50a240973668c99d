//! Matrix exponential by scaling and squaring with a [13/13] Padé approximant
//! (Higham 2005). nalgebra's `Matrix::exp` needs std; this one runs on the target.

use nalgebra::SMatrix;

/// The matrices this crate exponentiates: the 7-state isolator systems.
pub type Mat7 = SMatrix<f64, 7, 7>;

const PADE13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
/// Largest 1-norm for which the [13/13] approximant is accurate to double precision.
const THETA13: f64 = 5.371920351148152;

fn norm1(a: &Mat7) -> f64 {
    (0..7)
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `exp(A)`, or `None` if `A` is not finite (the Padé denominator is then singular).
pub fn expm(a: &Mat7) -> Option<Mat7> {
    if !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    let norm = norm1(a);
    let squarings = if norm > THETA13 {
        libm::ceil(libm::log2(norm / THETA13)) as i32
    } else {
        0
    };
    if squarings > 1000 {
        return None;
    }
    let a = a * libm::exp2(-(squarings as f64));
    let b = &PADE13;
    let id = Mat7::identity();
    let a2 = a * a;
    let a4 = a2 * a2;
    let a6 = a4 * a2;
    let u = a * (a6 * (a6 * b[13] + a4 * b[11] + a2 * b[9]) + a6 * b[7] + a4 * b[5] + a2 * b[3] + id * b[1]);
    let v = a6 * (a6 * b[12] + a4 * b[10] + a2 * b[8]) + a6 * b[6] + a4 * b[4] + a2 * b[2] + id * b[0];
    let mut r = (v - u).lu().solve(&(v + u))?;
    for _ in 0..squarings {
        r = r * r;
    }
    r.iter().all(|x| x.is_finite()).then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    fn check(a: Mat7) {
        let ours = expm(&a).unwrap();
        let reference = a.exp();
        let err = (ours - reference).abs().max() / reference.abs().max().max(1.0);
        // Both are [13/13] Padé with squaring: they agree to rounding times the norm.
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
