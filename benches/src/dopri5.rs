//! Dormand–Prince 5(4), the method of MATLAB's ode45 and SciPy's RK45: seven stages, FSAL, the
//! error of the embedded 4th-order solution per component against atol + rtol·|y| (RMS norm),
//! step factor 0.9·err^(−1/5) within [0.2, 5]. Steps are clipped to the output times and to the
//! system's kink (where its right-hand side jumps), so every step's stages see one smooth piece.

/// An ODE y' = f(t, y) with N states, smooth except possibly at one time (a kink).
pub trait System<const N: usize> {
    /// f(t, y); `before_kink`: the step lies before [`System::kink`] (or there is none and
    /// this is true until then). A step never straddles the kink, so this says which side.
    fn derivative(&self, t: f64, y: &[f64; N], before_kink: bool) -> [f64; N];

    /// The time at which f jumps, if any (s): steps land on it and restart after it.
    fn kink(&self) -> Option<f64> {
        None
    }
}

/// Counts of one adaptive integration.
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
}

/// The integrator's tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dopri5 {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, in the states' units.
    pub atol: f64,
}

/// The first step tried, s.
const FIRST_STEP: f64 = 1e-5;

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// The 5th-order weights are the last row of [`A`] (FSAL); E = b5 − b4.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

impl Dopri5 {
    /// Integrates `system` from `y0` at t = 0 to the last of `times` (increasing, ≥ 0, s) and
    /// returns the states at `times` with the step counts. `on_step(t, y)` sees every accepted
    /// step (what an ode45 user's event or peak tracking sees).
    pub fn integrate<const N: usize, S: System<N>>(
        &self,
        system: &S,
        y0: [f64; N],
        times: &[f64],
        mut on_step: impl FnMut(f64, &[f64; N]),
    ) -> (Vec<[f64; N]>, Stats) {
        let Some(&t_end) = times.last() else {
            return (vec![], Stats::default());
        };
        let kink = system.kink();
        let before_kink = |t: f64| kink.is_some_and(|k| t < k);
        let mut y = y0;
        let mut t = 0.0;
        let mut h = FIRST_STEP;
        let mut k = [[0.0f64; N]; 7];
        k[0] = system.derivative(t, &y, before_kink(t));
        let mut out = Vec::with_capacity(times.len());
        let mut next = 0;
        let mut st = Stats::default();
        while next < times.len() && times[next] <= 0.0 {
            out.push(y);
            next += 1;
        }
        while t < t_end * (1.0 - 1e-15) {
            let before = before_kink(t);
            let target = match kink {
                Some(tk) if before => times[next].min(tk),
                _ => times[next].min(t_end),
            };
            let clipped = t + h >= target;
            let hs = if clipped { target - t } else { h };
            for s in 1..7 {
                let mut ys = y;
                for (j, kj) in k.iter().enumerate().take(s) {
                    let a = A[s][j];
                    if a != 0.0 {
                        for i in 0..N {
                            ys[i] += hs * a * kj[i];
                        }
                    }
                }
                k[s] = system.derivative(t + C[s] * hs, &ys, before);
            }
            let mut yn = y;
            for (j, kj) in k.iter().enumerate().take(6) {
                let b = A[6][j];
                if b != 0.0 {
                    for i in 0..N {
                        yn[i] += hs * b * kj[i];
                    }
                }
            }
            // k[6] = f(t + h, yn) was computed as the 7th stage (FSAL).
            let mut err = 0.0f64;
            for i in 0..N {
                let mut e = 0.0;
                for (j, kj) in k.iter().enumerate() {
                    e += E[j] * kj[i];
                }
                let sc = self.atol + self.rtol * y[i].abs().max(yn[i].abs());
                err += (hs * e / sc).powi(2);
            }
            let err = (err / N as f64).sqrt();
            if err <= 1.0 {
                t = if clipped { target } else { t + hs };
                y = yn;
                k[0] = k[6];
                st.accepted += 1;
                on_step(t, &y);
                if clipped && next < times.len() && target == times[next] {
                    out.push(y);
                    next += 1;
                }
                if before && !before_kink(t) {
                    // f jumps at the kink: restart the stages after it.
                    k[0] = system.derivative(t, &y, false);
                }
                let fac = if err == 0.0 {
                    5.0
                } else {
                    (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                };
                // A step shortened to land on an output time does not shrink the next one.
                h = if clipped && hs < h { h.max(hs * fac) } else { hs * fac };
            } else {
                st.rejected += 1;
                h = hs * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
            }
        }
        (out, st)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x'' = −ω² x, forced by a constant acceleration `push` until `kink` (then free).
    struct Oscillator {
        omega: f64,
        push: f64,
        kink: Option<f64>,
    }

    impl System<2> for Oscillator {
        fn derivative(&self, _t: f64, y: &[f64; 2], before_kink: bool) -> [f64; 2] {
            let push = if before_kink { self.push } else { 0.0 };
            [y[1], -self.omega * self.omega * y[0] + push]
        }

        fn kink(&self) -> Option<f64> {
            self.kink
        }
    }

    fn times(t_end: f64, n: usize) -> Vec<f64> {
        (0..=n).map(|i| t_end * i as f64 / n as f64).collect()
    }

    #[test]
    fn undamped_oscillator_follows_cos_to_its_tolerance() {
        // x(0) = 1, v(0) = 0: x = cos ωt, v = −ω sin ωt, over five periods.
        let omega = 2.0;
        let sys = Oscillator {
            omega,
            push: 0.0,
            kink: None,
        };
        let ts = times(5.0 * std::f64::consts::TAU / omega, 100);
        for (rtol, tol) in [(1e-6, 1e-4), (1e-9, 1e-7)] {
            let mut steps = 0;
            let dp = Dopri5 {
                rtol,
                atol: rtol * 1e-3,
            };
            let (ys, st) = dp.integrate(&sys, [1.0, 0.0], &ts, |_, _| steps += 1);
            assert_eq!(ys.len(), ts.len());
            assert_eq!(st.accepted, steps);
            // A global error of about 100 times the local tolerance over five periods.
            for (t, y) in ts.iter().zip(&ys) {
                let (x, v) = ((omega * t).cos(), -omega * (omega * t).sin());
                assert!(
                    (y[0] - x).abs() < tol && (y[1] - v).abs() < tol * omega,
                    "rtol {rtol}: t = {t}: {y:?} against ({x}, {v})"
                );
            }
        }
    }

    #[test]
    fn a_kink_is_landed_on_and_the_free_motion_after_it_is_exact_to_the_tolerance() {
        // A constant push a until t_k from rest: x = a/ω² (1 − cos ωt); afterwards free
        // vibration from the state at t_k.
        let (omega, a, tk) = (1.0, 3.0, 2.5);
        let sys = Oscillator {
            omega,
            push: a,
            kink: Some(tk),
        };
        let ts = times(10.0, 40);
        let mut landed = false;
        let dp = Dopri5 {
            rtol: 1e-10,
            atol: 1e-12,
        };
        let (ys, _) = dp.integrate(&sys, [0.0, 0.0], &ts, |t, _| landed |= t == tk);
        assert!(landed, "no step ended on the kink");
        let (xk, vk) = (
            a / omega.powi(2) * (1.0 - (omega * tk).cos()),
            a / omega * (omega * tk).sin(),
        );
        for (t, y) in ts.iter().zip(&ys) {
            let x = if *t <= tk {
                a / omega.powi(2) * (1.0 - (omega * t).cos())
            } else {
                let s = omega * (t - tk);
                xk * s.cos() + vk / omega * s.sin()
            };
            assert!((y[0] - x).abs() < 1e-8, "t = {t}: x {} against {x}", y[0]);
        }
    }
}
