//! The paper's own numbers (Ismail & Ferguson, sections 3 and 4): the cases it runs and what it
//! publishes for them, to be put beside ours. Nondimensional, as in the paper; with the
//! defaults m1 = k1 = 1 they equal the physical values (F̂ = F in N, k̂ = k2 in N/m, μ = m2 in kg).

/// The paper's amplitude U (nondimensional base input magnitude), m.
pub const U: f64 = 10.0;
/// Stiffness ratios k̂ of figures 5, 8 and Table 1.
pub const K_RATIOS: [f64; 4] = [0.4, 2.5, 10.0, 250.0];
/// Mass ratios μ of figure 8.
pub const MASS_RATIOS: [f64; 3] = [0.1, 0.32, 1.0];
/// The mass ratio μ of Table 1 and figures 5 to 7.
pub const TABLE1_MASS_RATIO: f64 = 0.1;
/// The smoothing constant a of the paper's friction law F·erf(a·v), s/m.
pub const PAPER_SMOOTHING: f64 = 1000.0;

/// One row of Table 1 as published (μ = 0.1); `None` where the text gives no number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table1Published {
    /// Stiffness ratio k̂.
    pub k2: f64,
    /// Optimum friction F̂_opt.
    pub f_opt: Option<f64>,
    /// Peak of the primary mass at F̂_opt, y1/U.
    pub peak_over_u: Option<f64>,
}

/// Table 1 as published.
pub const TABLE1_PUBLISHED: [Table1Published; 4] = [
    Table1Published {
        k2: 0.4,
        f_opt: Some(0.6),
        peak_over_u: Some(1.56),
    },
    Table1Published {
        k2: 2.5,
        f_opt: Some(3.1),
        peak_over_u: None,
    },
    Table1Published {
        k2: 10.0,
        f_opt: Some(5.3),
        peak_over_u: None,
    },
    Table1Published {
        k2: 250.0,
        f_opt: None,
        peak_over_u: Some(0.99),
    },
];

/// A published friction from which the secondary mass sticks for the whole pulse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickPublished {
    /// Stiffness ratio k̂.
    pub k2: f64,
    /// Mass ratio μ.
    pub m2: f64,
    /// Friction F̂ for full stick.
    pub f: f64,
}

impl StickPublished {
    /// The paper says "about 9" for every k̂ ≥ 2.5 (μ = 0.1) rather than giving a number.
    pub fn is_about_9(&self) -> bool {
        self.f == 9.0
    }
}

/// Published frictions for full stick of the secondary mass (figures 5, 8).
pub const STICK_PUBLISHED: [StickPublished; 6] = [
    StickPublished {
        k2: 0.4,
        m2: 0.1,
        f: 3.5,
    },
    StickPublished {
        k2: 0.4,
        m2: 0.32,
        f: 2.3,
    },
    StickPublished {
        k2: 0.4,
        m2: 1.0,
        f: 2.1,
    },
    StickPublished {
        k2: 2.5,
        m2: 0.1,
        f: 9.0,
    },
    StickPublished {
        k2: 10.0,
        m2: 0.1,
        f: 9.0,
    },
    StickPublished {
        k2: 250.0,
        m2: 0.1,
        f: 9.0,
    },
];

/// Section 3, the single-DOF benchmark: the peak y/U undamped (F̂ = 0) and at F̂ = 4, the
/// optimum F̂, and the friction above which the mass stays stuck ("about 5").
pub const SDOF_PEAK_UNDAMPED: f64 = 1.7;
pub const SDOF_PEAK_AT_F4: f64 = 0.99;
pub const SDOF_F_OPT: f64 = 4.0;
pub const SDOF_FULL_STICK: f64 = 5.0;
