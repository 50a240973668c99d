//! The core, linked in, in f64.

use super::Backend;
use crate::scenario::Scenario;
use crate::trajectory::{Trajectory, COLUMNS};
use anyhow::{anyhow, Result};
use isolator_core::{Excitation, Simulator};

pub struct Native;

/// One output row from the simulator's current state.
pub fn row(sim: &Simulator<f64>, t: f64) -> [f64; COLUMNS] {
    let mut r = [0.0; COLUMNS];
    r[0] = t;
    r[1..].copy_from_slice(&sim.outputs().to_array());
    r
}

impl Backend for Native {
    fn name(&self) -> &str {
        "native"
    }

    fn run(&mut self, sc: &Scenario) -> Result<Trajectory> {
        let mut sim = Simulator::<f64>::new(&sc.params, sc.output_interval)?;
        let external = sc.params.excitation == Excitation::External;
        if external {
            sim.set_base_acceleration(sc.a_in(0.0))?;
        }
        let times = sc.output_times();
        let mut out = Trajectory {
            rows: Vec::with_capacity(times.len()),
        };
        out.rows.push(row(&sim, 0.0));
        for w in times.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if external {
                // Piecewise linear input: split the interval at every sample inside it.
                let mut a = t0;
                for b in sc
                    .input
                    .iter()
                    .flat_map(|s| s.breakpoints(t0, t1))
                    .chain(std::iter::once(t1))
                {
                    if b > a {
                        sim.advance(b - a, sc.a_in(a), sc.a_in(b))
                            .map_err(|e| anyhow!("at t = {a}: {e}"))?;
                        a = b;
                    }
                }
            } else {
                sim.advance(t1 - t0, 0.0, 0.0)
                    .map_err(|e| anyhow!("at t = {t0}: {e}"))?;
            }
            out.rows.push(row(&sim, t1));
        }
        Ok(out)
    }
}
