//! The initial guess, read off the data: the resonances and their half-power bandwidths.

use super::*;
use num_complex::Complex64;
use std::f64::consts::PI;

/// ln|x| smoothed over 3 points (the ends over 2).
fn smoothed_log_magnitude(t: &[Complex64]) -> Vec<f64> {
    let l: Vec<f64> = t.iter().map(|z| z.norm().max(1e-300).ln()).collect();
    (0..l.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(l.len() - 1));
            l[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
        })
        .collect()
}

/// The damping ratio from the half-power bandwidth around the peak at `i` of the log
/// magnitude `l`: ζ = (f_hi − f_lo)/(2 f_peak), the crossings interpolated linearly (one
/// side doubled when the other is outside the data); 0.05 when neither is found.
fn half_power_zeta(f: &[f64], l: &[f64], i: usize) -> f64 {
    let level = l[i] - 0.5 * std::f64::consts::LN_2;
    let cross = |a: usize, b: usize| f[a] + (f[b] - f[a]) * (l[a] - level) / (l[a] - l[b]);
    let lo = (1..=i).rev().find(|&k| l[k - 1] < level).map(|k| cross(k, k - 1));
    let hi = (i..f.len() - 1).find(|&k| l[k + 1] < level).map(|k| cross(k, k + 1));
    let width = match (lo, hi) {
        (Some(a), Some(b)) => b - a,
        (Some(a), None) => 2.0 * (f[i] - a),
        (None, Some(b)) => 2.0 * (b - f[i]),
        (None, None) => return 0.05,
    };
    if f[i] > 0.0 && width > 0.0 {
        (0.5 * width / f[i]).clamp(1e-4, 0.5)
    } else {
        0.05
    }
}

/// The initial guess with m1 = 1 (see [`HELP`]): the natural frequencies from the peaks, the
/// loss factors from the half-power bandwidths, k2/m2 from t2/t1.
pub fn initial_guess(d: &FrfData) -> [f64; 6] {
    let f = &d.frequency_hz;
    let peaks_of = d.t2.as_ref().unwrap_or(&d.t1);
    let l = smoothed_log_magnitude(peaks_of);
    let first = (0..l.len()).max_by(|&a, &b| l[a].total_cmp(&l[b])).unwrap_or(0);
    let w_of = |hz: f64| 2.0 * PI * hz.max(1e-9);
    let za = half_power_zeta(f, &l, first);
    if !d.two() {
        let w = w_of(f[first]);
        return [1.0, 0.0, w * w, 0.0, 2.0 * za, 0.0];
    }
    // The second peak: the largest value beyond the valleys on either side of the first (a
    // valley ends where the curve has risen 25 % above its lowest, so noise is no peak).
    let valley = |step: isize| {
        let (mut k, mut low) = (first as isize, first);
        while k + step >= 0 && ((k + step) as usize) < l.len() {
            k += step;
            let ku = k as usize;
            if l[ku] < l[low] {
                low = ku;
            } else if l[ku] > l[low] + 1.25f64.ln() {
                return Some(low);
            }
        }
        None
    };
    let left = valley(-1).map_or(0..0, |v| 0..v);
    let right = valley(1).map_or(0..0, |v| v + 1..l.len());
    let second = left.chain(right).max_by(|&x, &y| l[x].total_cmp(&l[y]));
    let (fa, fb, zb) = match second {
        Some(s) => (f[first], f[s], half_power_zeta(f, &l, s)),
        // One peak in the band: place the other an octave above it.
        None => (f[first], 2.0 * f[first], za),
    };
    let (ia, ib) = if fa <= fb { (za, zb) } else { (zb, za) };
    let (wa, wb) = (w_of(fa.min(fb)), w_of(fa.max(fb)));
    let (sum, prod) = (wa * wa + wb * wb, wa * wa * wb * wb);
    // The secondary's own frequency d = k2/m2: t2/t1 = K2/(K2 − m2ω²), so d = ω²/(1 − t1/t2).
    let t2 = d.t2.as_ref().expect("two channels");
    let mut own: Vec<f64> = f
        .iter()
        .zip(d.t1.iter().zip(t2))
        .filter_map(|(&hz, (&a, &b))| {
            let q = 1.0 - a / b;
            let w = w_of(hz);
            (q.norm() > 0.2)
                .then(|| (w * w / q).re)
                .filter(|v| v.is_finite() && *v > 0.0)
        })
        .collect();
    own.sort_by(f64::total_cmp);
    let mut dd = own.get(own.len() / 2).copied().unwrap_or(wa * wb);
    // The secondary's own frequency lies between the two natural frequencies.
    dd = dd.clamp(wa * wa * 1.0001, wb * wb * 0.9999);
    let k1 = prod / dd;
    let mut k2 = sum - dd - k1;
    if k2.is_nan() || k2 <= 0.0 {
        k2 = 0.5 * k1;
    }
    [
        1.0,
        k2 / dd,
        k1,
        k2,
        (2.0 * ia).clamp(1e-3, 1.0),
        (2.0 * ib).clamp(1e-3, 1.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::frf::test_data::{exact, TRUTH};

    #[test]
    fn the_initial_guess_is_near_the_truth_on_exact_data() {
        let g = initial_guess(&exact(true));
        for i in 0..4 {
            assert!(
                (g[i] / TRUTH[i] - 1.0).abs() < 0.15,
                "{} {} {}",
                NAMES[i],
                g[i],
                TRUTH[i]
            );
        }
        for i in [ETA1, ETA2] {
            assert!(
                (g[i] / TRUTH[i] - 1.0).abs() < 0.5,
                "{} {} {}",
                NAMES[i],
                g[i],
                TRUTH[i]
            );
        }
    }
}
