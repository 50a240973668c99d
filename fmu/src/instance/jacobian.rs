//! Directional and adjoint derivatives (fmi2GetDirectionalDerivative,
//! fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative): the core's exact Jacobian in the
//! current mode (`Simulator::jacobian`), its rows picked by the unknowns' value references and
//! its columns by the knowns'.

use super::{error, CallResult, Instance};
use crate::variables::{Source, Type};
use isolator_core::continuous::{KNOWN_A_IN, KNOWN_FRICTION, STATE_COUNT};

/// Where a known's partial derivatives are: a column of the Jacobian, or none (the input
/// `F_command` while `friction_source` = 0: nothing depends on it).
type Column = Option<usize>;

impl Instance {
    /// sensitivity = J·seed: the change of each unknown for the change `seed` of the knowns.
    pub fn directional_derivative(
        &mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], sensitivity: &mut [f64],
    ) -> CallResult {
        check_vectors(seed, knowns.len(), sensitivity.len(), unknowns.len())?;
        let rows = self.jacobian_rows(unknowns, knowns)?;
        for (s, row) in sensitivity.iter_mut().zip(&rows) {
            *s = row.iter().zip(seed).map(|(j, d)| j * d).sum();
        }
        Ok(())
    }

    /// sensitivity = seedᵀ·J: the adjoint, the change of a weighted sum of the unknowns
    /// (weights `seed`) per change of each known.
    pub fn adjoint_derivative(
        &mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], sensitivity: &mut [f64],
    ) -> CallResult {
        check_vectors(seed, unknowns.len(), sensitivity.len(), knowns.len())?;
        let rows = self.jacobian_rows(unknowns, knowns)?;
        for (k, s) in sensitivity.iter_mut().enumerate() {
            *s = rows.iter().zip(seed).map(|(row, w)| row[k] * w).sum();
        }
        Ok(())
    }

    /// The Jacobian's entries ∂unknown/∂known, one row per unknown, one entry per known.
    fn jacobian_rows(&mut self, unknowns: &[u32], knowns: &[u32]) -> CallResult<Vec<Vec<f64>>> {
        let rows = unknowns
            .iter()
            .map(|&vr| self.unknown_row(vr))
            .collect::<CallResult<Vec<_>>>()?;
        let columns = knowns
            .iter()
            .map(|&vr| self.known_column(vr))
            .collect::<CallResult<Vec<_>>>()?;
        let j = self
            .simulator()
            .map_err(|(s, e)| (s, format!("cannot compute the derivatives: {e}")))?
            .jacobian();
        Ok(rows
            .iter()
            .map(|&r| {
                columns
                    .iter()
                    .map(|c| {
                        c.map_or(0.0, |c| {
                            if r < STATE_COUNT {
                                j.rates[(r, c)]
                            } else {
                                j.outputs[(r - STATE_COUNT, c)]
                            }
                        })
                    })
                    .collect()
            })
            .collect())
    }

    /// The Jacobian row of an unknown: a state derivative (its state's index) or a real output
    /// ([`STATE_COUNT`] + its index).
    fn unknown_row(&self, vr: u32) -> CallResult<usize> {
        let var = self.var(vr)?;
        match var.source {
            Source::StateDerivative(k) => Ok(k),
            Source::Output(k) if var.ty == Type::Real => Ok(STATE_COUNT + k),
            _ => error(format!(
                "unknown `{}` (value reference {vr}) is not a real output or a state derivative: the \
                 derivatives are of those",
                var.name
            )),
        }
    }

    /// The Jacobian column of a known: a continuous state or an input.
    fn known_column(&self, vr: u32) -> CallResult<Column> {
        let var = self.var(vr)?;
        match var.source {
            Source::ContinuousState(k) => Ok(Some(k)),
            Source::BaseAcceleration => Ok(Some(KNOWN_A_IN)),
            Source::FrictionCommand => Ok(self.setup.friction_from_input.then_some(KNOWN_FRICTION)),
            _ => error(format!(
                "known `{}` (value reference {vr}) is not a continuous state or an input (a_in, \
                 F_command): the derivatives are with respect to those",
                var.name
            )),
        }
    }
}

/// Checks the seed's and the sensitivity's lengths against the knowns' and unknowns' counts,
/// and the seed's values.
fn check_vectors(seed: &[f64], expected_seed: usize, sensitivity: usize, expected_sensitivity: usize) -> CallResult {
    if seed.len() != expected_seed || sensitivity != expected_sensitivity {
        return error(format!(
            "{} seed and {sensitivity} sensitivity values passed, but the call needs {expected_seed} and \
             {expected_sensitivity} (one per known and one per unknown)",
            seed.len()
        ));
    }
    if let Some(bad) = seed.iter().position(|v| !v.is_finite()) {
        return error(format!("seed[{bad}] = {} is not finite", seed[bad]));
    }
    Ok(())
}
