//! Values with units on the command line: `--set pulse_duration=11ms`, `--set F=2kN`,
//! `--sweep m2=50g:10g:200g`. A value is a number, optionally followed by one of the spellings
//! of its parameter's SI unit (the `unit` of `isolator_core::PARAMETERS`); a bare number is in
//! the SI unit itself.

use anyhow::{bail, Result};

/// For each SI unit of the parameter table, its spellings and their factors to it.
const SPELLINGS: &[(&str, &[(&str, f64)])] = &[
    (
        "s",
        &[("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("µs", 1e-6), ("min", 60.0)],
    ),
    (
        "m",
        &[
            ("m", 1.0),
            ("cm", 1e-2),
            ("mm", 1e-3),
            ("um", 1e-6),
            ("µm", 1e-6),
            ("in", 0.0254),
        ],
    ),
    ("kg", &[("kg", 1.0), ("g", 1e-3), ("lb", 0.453_592_37)]),
    ("N", &[("N", 1.0), ("kN", 1e3), ("lbf", 4.448_221_615_260_5)]),
    (
        "N/m",
        &[
            ("N/m", 1.0),
            ("N/mm", 1e3),
            ("kN/m", 1e3),
            ("lbf/in", 4.448_221_615_260_5 / 0.0254),
        ],
    ),
    ("N.s/m", &[("N.s/m", 1.0), ("Ns/m", 1.0), ("N·s/m", 1.0)]),
    ("s/m", &[("s/m", 1.0)]),
];

/// A value read from the command line, in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    pub si: f64,
    /// Whether it was written with a unit (then the caller shows the SI value).
    pub had_unit: bool,
}

/// Reads `text` (blanks around it and between number and unit ignored) as a value of a
/// parameter whose SI unit is `unit` ("" or "1": a number only).
pub fn parse_quantity(text: &str, unit: &str) -> Result<Quantity> {
    let text = text.trim();
    if let Ok(si) = text.parse::<f64>() {
        return Ok(Quantity { si, had_unit: false });
    }
    let spellings = spellings(unit);
    // Longest first, so that `11ms` is 11 ms and not a number `11m` in s.
    let mut by_length: Vec<&(&str, f64)> = spellings.iter().collect();
    by_length.sort_by_key(|(name, _)| std::cmp::Reverse(name.len()));
    for (name, factor) in by_length {
        if let Some(number) = text.strip_suffix(name) {
            if let Ok(v) = number.trim_end().parse::<f64>() {
                return Ok(Quantity {
                    si: v * factor,
                    had_unit: true,
                });
            }
        }
    }
    if spellings.is_empty() {
        bail!("`{text}` is not a number");
    }
    let names: Vec<&str> = spellings.iter().map(|(name, _)| *name).collect();
    bail!(
        "`{text}` is not a number, nor a number in one of the units of {unit}: {}",
        names.join(", ")
    )
}

/// The spellings of the SI unit `unit` (none for a dimensionless one).
fn spellings(unit: &str) -> &'static [(&'static str, f64)] {
    SPELLINGS.iter().find(|(si, _)| *si == unit).map_or(&[], |(_, s)| *s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use isolator_core::PARAMETERS;

    fn si(text: &str, unit: &str) -> f64 {
        parse_quantity(text, unit).unwrap().si
    }

    #[test]
    fn numbers_with_units_become_si() {
        assert_eq!(si("11ms", "s"), 0.011);
        assert_eq!(si(" 11 ms ", "s"), 0.011);
        assert_eq!(si("1e-3min", "s"), 0.06);
        assert_eq!(si("250us", "s"), 250e-6);
        assert_eq!(si("5kg", "kg"), 5.0);
        assert_eq!(si("50g", "kg"), 0.05);
        assert_eq!(si("2kN", "N"), 2000.0);
        assert_eq!(si("3N/mm", "N/m"), 3000.0);
        assert_eq!(si("10mm", "m"), 0.01);
        assert_eq!(si("1in", "m"), 0.0254);
        assert_eq!(si("4.2", "N"), 4.2);
        assert!(!parse_quantity("4.2", "N").unwrap().had_unit);
        assert!(parse_quantity("4.2N", "N").unwrap().had_unit);
    }

    #[test]
    fn a_unit_of_another_kind_or_none_is_refused_with_the_ones_allowed() {
        let e = parse_quantity("3kg", "N").unwrap_err().to_string();
        assert!(e.contains("`3kg`") && e.contains("N, kN, lbf"), "{e}");
        let e = parse_quantity("2s", "1").unwrap_err().to_string();
        assert_eq!(e, "`2s` is not a number");
        assert!(parse_quantity("ms", "s").is_err());
        assert!(parse_quantity("", "s").is_err());
    }

    #[test]
    fn every_parameter_unit_is_known_or_dimensionless() {
        for p in PARAMETERS.iter() {
            assert!(
                p.unit.is_empty() || p.unit == "1" || !spellings(p.unit).is_empty(),
                "{}: unit {} has no spellings",
                p.name,
                p.unit
            );
        }
        // Each unit's first spelling is the SI unit itself.
        for (unit, s) in SPELLINGS {
            assert_eq!(s[0], (*unit, 1.0));
        }
    }
}
