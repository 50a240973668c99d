//! A run of quiet steps in lanes: the screens of all its steps at once, from the rows of one
//! product (see [`super::tables`] for the rows).

use super::tables::{GROUP_A1, GROUP_Q, GROUP_QDOT, LANES, LANE_ROWS};
use crate::scalar::Real;
use crate::step_matrix::MOVING;
use crate::stepper::screen::{bulge_reaches, clear_of_zero};
use crate::system::{Mode, HC, HS, N, V1, V2, Z1, Z2};
use crate::Simulator;

/// A run's product read by quantity: lane k after k internal steps.
pub(super) struct RunLanes<'a, T> {
    pub y: &'a [T; LANE_ROWS],
    /// Base displacement (m) and velocity (m/s).
    pub base: [[T; LANES]; 2],
}

impl<T: Real> RunLanes<'_, T> {
    /// Row group `g` (a moving state's index, or [`GROUP_Q`] and after) in lane `k`.
    #[inline(always)]
    pub fn at(&self, g: usize, k: usize) -> T {
        self.y[g * LANES + k]
    }

    #[inline(always)]
    pub fn state_at(&self, k: usize) -> [T; N] {
        let mut x = [T::one(); N];
        for (i, x) in x.iter_mut().enumerate().take(MOVING) {
            *x = self.at(i, k);
        }
        x
    }
}

/// `f(k)` in every lane, by a plain loop (`core::array::from_fn` is not always inlined here:
/// measured, a call per lane).
#[inline(always)]
fn in_lanes<T: Real>(f: impl Fn(usize) -> T) -> [T; LANES] {
    let mut v = [T::zero(); LANES];
    for (k, v) in v.iter_mut().enumerate() {
        *v = f(k);
    }
    v
}

/// Bits k (1 ≤ k < [`LANES`]) where the step from lane k − 1 to lane k, `h` (s) long, fails
/// [`clear_of_zero`] for the margins `g(k)` with rates `d(k)`.
#[inline(always)]
fn fast_event_test<T: Real>(g: impl Fn(usize) -> T, d: impl Fn(usize) -> T, h: T) -> u32 {
    let (g, d) = (in_lanes(g), in_lanes(d));
    let mut slow = 0;
    for k in 1..LANES {
        slow |= (!clear_of_zero(g[k - 1], d[k - 1], g[k], d[k], h) as u32) << k;
    }
    slow
}

/// Bits k where `Simulator::peaks_in_reach`'s test lets the quantity `p(k)`, of rate `v(k)`, reach
/// `peak` between lanes k − 1 and k: first where the rate turns, all lanes at once, then
/// [`bulge_reaches`] only there (a lane or two a run).
#[inline(always)]
fn fast_peak_test<T: Real>(p: impl Fn(usize) -> T, v: impl Fn(usize) -> T, peak: T, h: T) -> u32 {
    let v = in_lanes(v);
    let mut negative = 0u32;
    for (k, v) in v.iter().enumerate() {
        negative |= ((*v < T::zero()) as u32) << k;
    }
    let mut turns = (negative ^ (negative << 1)) & ((1 << LANES) - 2);
    let mut slow = 0;
    while turns != 0 {
        let k = turns.trailing_zeros() as usize;
        turns &= turns - 1;
        if bulge_reaches(p(k - 1), v[k - 1], p(k), v[k], h, peak) {
            slow |= 1 << k;
        }
    }
    slow
}

/// The base displacement (m) and velocity (m/s) in the lanes of a run's product
/// `y`: the pulse's from its c and s, or the held external input's.
#[inline(always)]
pub(super) fn run_base<T: Real>(sim: &Simulator<T>, y: &[T; LANE_ROWS], h: T) -> [[T; LANES]; 2] {
    let base = |k: usize| sim.base_at(&sim.s.x, (y[HC * LANES + k], y[HS * LANES + k]), h * T::of(k as f64));
    [in_lanes(|k| base(k).0), in_lanes(|k| base(k).1)]
}

/// The quiet step's fast tests for every step of a run in lanes: bit k set if the step to
/// lane k might cross a transition or pass a peak (the running peaks at the run's start,
/// at most those of later steps: a sound test) and so needs the whole screen.
#[inline(always)]
pub(super) fn run_screen<T: Real>(sim: &Simulator<T>, lanes: &RunLanes<T>, h: T) -> u32 {
    let m = &sim.system;
    let (q, d) = (|k| lanes.at(GROUP_Q, k), |k| lanes.at(GROUP_QDOT, k));
    let mut slow = match sim.s.mode {
        _ if !m.has_modes() => 0,
        Mode::SlipPos | Mode::SlipNeg => {
            let sg = sim.s.mode.sigma::<T>();
            fast_event_test(|k| sg * lanes.at(m.fv, k), d, h)
        }
        Mode::Stick => {
            let fs = m.f_static;
            fast_event_test(|k| fs - q(k), d, h) | fast_event_test(|k| fs + q(k), d, h)
        }
        Mode::Free => 0,
    };
    let [u, vb] = &lanes.base;
    let (z1, z2) = (|k| lanes.at(Z1, k), |k| lanes.at(Z2, k));
    let (v1, v2) = (|k| lanes.at(V1, k), |k| lanes.at(V2, k));
    let p = &sim.s.peak;
    slow |= fast_peak_test(|k| z1(k) + u[k], |k| v1(k) + vb[k], p[0], h);
    if m.two_dof() {
        slow |= fast_peak_test(|k| z2(k) + u[k], |k| v2(k) + vb[k], p[1], h);
        slow |= fast_peak_test(|k| z1(k) - z2(k), |k| v1(k) - v2(k), p[2], h);
    }
    slow
}

/// Takes a run's steps to lanes `from + 1 ..= to`, all of which passed the fast tests.
#[inline(always)]
pub(super) fn accept_lanes<T: Real>(
    sim: &mut Simulator<T>,
    spans: &[(T, T); LANES],
    lanes: &RunLanes<T>,
    from: usize,
    to: usize,
    each: &mut impl FnMut(T),
) {
    let [u, vb] = &lanes.base;
    for k in from + 1..to {
        sim.raise_peaks_at_end(lanes.at(Z1, k), lanes.at(Z2, k), u[k]);
    }
    let (x1, fz, h) = (lanes.state_at(to), sim.system.fz, sim.tables.h);
    sim.accept_with_base(
        x1[fz] - sim.s.x[fz],
        &x1,
        h * T::of((to - from) as f64),
        (u[to], vb[to]),
    );
    sim.s.window_events = 0;
    sim.add_time_exactly(spans[to - from]);
    for k in from + 1..=to {
        each(lanes.at(GROUP_A1, k));
    }
}
