//! Wall-clock timing on a shared machine: the best of several passes is the cost, the median
//! shows the noise.

use std::time::Instant;

/// The result of `f` and its wall time, s.
pub fn time_it<R>(f: impl FnOnce() -> R) -> (R, f64) {
    let t = Instant::now();
    let r = f();
    (r, t.elapsed().as_secs_f64())
}

/// What [`best_median`] measured.
#[derive(Clone, Copy, Debug)]
pub struct Timed<R> {
    /// The last pass's result.
    pub result: R,
    /// Best and median wall time of one pass, s.
    pub best: f64,
    pub median: f64,
}

/// Best and median wall time of `passes` (at least one) calls of `f`.
pub fn best_median<R>(passes: usize, mut f: impl FnMut() -> R) -> Timed<R> {
    let mut ts = Vec::with_capacity(passes);
    let mut last = None;
    for _ in 0..passes.max(1) {
        let (r, t) = time_it(&mut f);
        ts.push(t);
        last = Some(r);
    }
    ts.sort_by(f64::total_cmp);
    Timed {
        result: last.expect("at least one pass"),
        best: ts[0],
        median: ts[ts.len() / 2],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_is_at_most_median_and_the_result_is_the_last_pass() {
        let mut n = 0;
        let t = best_median(5, || {
            n += 1;
            n
        });
        assert_eq!(t.result, 5);
        assert!(t.best <= t.median);
    }
}
