//! The least-squares fit (Levenberg–Marquardt) and its standard errors.

use super::*;
use anyhow::{anyhow, bail, Result};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{storage::Owned, DMatrix, DVector, Dyn};
use std::f64::consts::PI;

use isolator_core::frequency::{modes, Modal};

/// Parses `--fix NAME=VALUE` values for data with `two` channels or one.
pub fn parse_fixes(fixes: &[String], two: bool) -> Result<Vec<(usize, f64)>> {
    let mut out: Vec<(usize, f64)> = vec![];
    for s in fixes {
        let (name, value) = s
            .split_once('=')
            .ok_or_else(|| anyhow!("--fix {s}: expected NAME=VALUE, e.g. --fix m1=0.5"))?;
        let name = name.trim();
        let i = NAMES.iter().position(|n| *n == name).ok_or_else(|| {
            anyhow!(
                "--fix {s}: unknown parameter `{name}`; the fitted ones are {}",
                NAMES.join(", ")
            )
        })?;
        if !two && !SINGLE.contains(&i) {
            bail!("--fix {s}: `{name}` is not in a configuration-1 fit (no t2 columns): only m1, k1, eta1");
        }
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| anyhow!("--fix {s}: `{}` is not a number", value.trim()))?;
        if !(v.is_finite() && v > 0.0) {
            bail!("--fix {s}: the value must be positive and finite (the fit is in log-parameters)");
        }
        if out.iter().any(|(j, _)| *j == i) {
            bail!("--fix {s}: `{name}` is given twice");
        }
        out.push((i, v));
    }
    Ok(out)
}

/// A fit's result.
#[derive(Clone, Debug)]
pub struct Fit {
    /// All six values (in [`NAMES`] order; m2, k2, eta2 are 0 for one mass).
    pub values: [f64; 6],
    /// Indices of the fitted (free) parameters, and their standard errors.
    pub free: Vec<usize>,
    pub std_err: Vec<f64>,
    /// The heteroscedasticity-robust (sandwich) standard errors (see [`fit`]).
    pub std_err_robust: Vec<f64>,
    /// Fixed parameters, with whether the fix was the default m1 = 1.
    pub fixed: Vec<(usize, f64)>,
    pub default_scale: bool,
    /// √(Σ residual²) at the solution, and the number of residuals.
    pub residual_norm: f64,
    pub residuals: usize,
    pub termination: String,
    pub evaluations: usize,
    pub modes: [Modal; 2],
}

struct Problem<'a> {
    data: &'a FrfData,
    values: [f64; 6],
    free: Vec<usize>,
}

impl Problem<'_> {
    fn rows(&self) -> usize {
        self.data.frequency_hz.len() * if self.data.two() { 4 } else { 2 }
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        for (&i, &l) in self.free.iter().zip(x.iter()) {
            self.values[i] = l.exp();
        }
    }

    fn params(&self) -> DVector<f64> {
        DVector::from_iterator(self.free.len(), self.free.iter().map(|&i| self.values[i].ln()))
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let two = self.data.two();
        let mut r = DVector::zeros(self.rows());
        let per = if two { 4 } else { 2 };
        for (k, &hz) in self.data.frequency_hz.iter().enumerate() {
            let (t1, t2) = model(&self.values, two, hz);
            let e1 = t1 - self.data.t1[k];
            r[per * k] = e1.re;
            r[per * k + 1] = e1.im;
            if let Some(m2) = &self.data.t2 {
                let e2 = t2 - m2[k];
                r[per * k + 2] = e2.re;
                r[per * k + 3] = e2.im;
            }
        }
        // A trial step that overflows the model is an uphill step, not the end of the fit:
        // a huge finite residual makes the algorithm reject it and shrink its trust region.
        for v in r.iter_mut().filter(|v| !v.is_finite()) {
            *v = 1e100;
        }
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let two = self.data.two();
        let per = if two { 4 } else { 2 };
        let mut jac = DMatrix::zeros(self.rows(), self.free.len());
        for (k, &hz) in self.data.frequency_hz.iter().enumerate() {
            let d = log_derivatives(&self.values, two, 2.0 * PI * hz);
            for (c, &i) in self.free.iter().enumerate() {
                jac[(per * k, c)] = d[i].0.re;
                jac[(per * k + 1, c)] = d[i].0.im;
                if two {
                    jac[(per * k + 2, c)] = d[i].1.re;
                    jac[(per * k + 3, c)] = d[i].1.im;
                }
            }
        }
        jac.iter().all(|v| v.is_finite()).then_some(jac)
    }
}

/// Fits the free parameters of `d` with `fixes` held (m1 = 1 added unless m1 or k1 is fixed).
pub fn fit(d: &FrfData, fixes: &[(usize, f64)]) -> Result<Fit> {
    let name = &d.name;
    let mut fixed = fixes.to_vec();
    let default_scale = !fixed.iter().any(|(i, _)| *i == M1 || *i == K1);
    if default_scale {
        fixed.push((M1, 1.0));
    }
    let free: Vec<usize> = d
        .parameters()
        .iter()
        .copied()
        .filter(|i| !fixed.iter().any(|(j, _)| j == i))
        .collect();
    let n = d.frequency_hz.len();
    if free.is_empty() {
        bail!("{name}: every parameter is fixed: nothing to fit");
    }
    if n < free.len() {
        bail!(
            "{name}: {n} frequency point(s), fewer than the {} parameters to fit ({})",
            free.len(),
            free.iter().map(|&i| NAMES[i]).collect::<Vec<_>>().join(", ")
        );
    }
    // The guess in m1 = 1 units, scaled to the fixed m1 (or k1), then the fixed values.
    let mut values = initial_guess(d);
    let scale = match (fixed.iter().find(|f| f.0 == M1), fixed.iter().find(|f| f.0 == K1)) {
        (Some(&(_, m1)), _) => m1,
        (None, Some(&(_, k1))) => k1 / values[K1],
        (None, None) => 1.0,
    };
    for i in [M1, M2, K1, K2] {
        values[i] *= scale;
    }
    for &(i, v) in &fixed {
        values[i] = v;
    }
    let problem = Problem { data: d, values, free };
    let (problem, report) = LevenbergMarquardt::new().with_patience(200).minimize(problem);
    if !report.termination.was_successful() {
        bail!(
            "{name}: the fit did not converge: {:?} (levenberg-marquardt, after {} evaluations)",
            report.termination,
            report.number_of_evaluations
        );
    }
    let r = problem
        .residuals()
        .ok_or_else(|| anyhow!("{name}: the fit did not converge: the model is not finite at the solution"))?;
    let jac = problem
        .jacobian()
        .ok_or_else(|| anyhow!("{name}: the fit did not converge: the Jacobian is not finite at the solution"))?;
    let (m, p) = (r.len(), problem.free.len());
    let rss = r.norm_squared();
    let sigma2 = if m > p { rss / (m - p) as f64 } else { f64::NAN };
    let cov = (jac.transpose() * &jac).try_inverse().ok_or_else(|| {
        anyhow!(
            "{name}: the fit did not converge: JᵀJ is singular at the solution (a parameter has no effect on the data; fix it with --fix)"
        )
    })?;
    if !r.iter().all(|v| v.is_finite() && v.abs() < 1e100) {
        bail!("{name}: the fit did not converge: the model is not finite at the solution");
    }
    // The sandwich (JᵀJ)⁻¹ Jᵀ diag(r²) J (JᵀJ)⁻¹: the same without assuming one noise level
    // at every frequency (multiplicative noise is largest at the resonances).
    let mut jr = jac.clone();
    for (mut row, &ri) in jr.row_iter_mut().zip(r.iter()) {
        row *= ri;
    }
    let robust = &cov * (jr.transpose() * &jr) * &cov;
    let delta = |var: f64, i: usize| problem.values[i] * var.max(0.0).sqrt();
    let std_err: Vec<f64> = problem
        .free
        .iter()
        .enumerate()
        .map(|(c, &i)| delta(sigma2 * cov[(c, c)], i))
        .collect();
    let std_err_robust: Vec<f64> = problem
        .free
        .iter()
        .enumerate()
        .map(|(c, &i)| delta(robust[(c, c)], i))
        .collect();
    let (params, h) = model_params(&problem.values, d.two());
    Ok(Fit {
        values: problem.values,
        free: problem.free.clone(),
        std_err,
        std_err_robust,
        fixed,
        default_scale,
        residual_norm: rss.sqrt(),
        residuals: m,
        termination: format!("{:?}", report.termination),
        evaluations: report.number_of_evaluations,
        modes: modes(&params, &h),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::frf::test_data::{exact, TRUTH};

    #[test]
    fn exact_data_are_fitted_exactly() {
        for two in [true, false] {
            let d = exact(two);
            let fit = fit(&d, &[]).unwrap();
            for &i in d.parameters() {
                assert!(
                    (fit.values[i] / TRUTH[i] - 1.0).abs() < 1e-8,
                    "{} {}",
                    NAMES[i],
                    fit.values[i]
                );
            }
        }
        // Fixing k1 instead sets the scale from it.
        let fit = fit(&exact(true), &[(K1, 4.4e5)]).unwrap();
        assert!((fit.values[M1] / 2.0 - 1.0).abs() < 1e-8 && (fit.values[M2] / 0.88 - 1.0).abs() < 1e-8);
    }
}
