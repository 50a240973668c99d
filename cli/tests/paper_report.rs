//! `isolator paper`: every figure and table file is written, and the numbers the report and
//! the command print are the computed ones and agree with what the paper publishes.

use isolator_cli::explore::run_command_line;
use isolator_cli::paper::generate;
use isolator_cli::paper::published::{Table1Published, SDOF_F_OPT, SDOF_PEAK_AT_F4, SDOF_PEAK_UNDAMPED};

/// How far our exact Table 1 may lie from the published one: (F̂_opt, peak y1/U). The paper reads
/// its optima from curves sampled at 0.1 in F̂ and quotes two digits; the k̂ = 2.5 curve is nearly
/// flat from 3.1 to 3.3 (0.08 % of the peak), its exact optimum is at 3.26.
fn table1_tolerance(k2: f64) -> (f64, f64) {
    if k2 == 2.5 {
        (0.2, 0.0)
    } else if k2 == 250.0 {
        (0.0, 0.01)
    } else {
        (0.05, 0.005)
    }
}

/// The cells of the first markdown table after the line starting with `heading`, header and
/// `|---|` line left out.
fn table_after(report: &str, heading: &str) -> Vec<Vec<String>> {
    let mut lines = report
        .lines()
        .skip_while(|l| !l.starts_with(heading))
        .skip(1)
        .skip_while(|l| !l.starts_with('|'));
    assert!(lines.next().is_some(), "no table after `{heading}`");
    lines
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split(" | ").map(|c| c.trim().to_string()).collect())
        .collect()
}

/// The leading number of a cell (`0.6123 (peak 0.99)` gives 0.6123).
fn number(cell: &str) -> f64 {
    let word = cell.split_whitespace().next().unwrap_or("");
    word.parse()
        .unwrap_or_else(|_| panic!("cell `{cell}` does not start with a number"))
}

/// Checks one computed Table 1 row (F̂_opt and peak y1/U, as printed) against the paper.
fn check_against_paper(published: &Table1Published, f: f64, y: f64, what: &str) {
    let (ftol, ytol) = table1_tolerance(published.k2);
    if let Some(pf) = published.f_opt {
        assert!(
            (f - pf).abs() <= ftol,
            "{what}: k̂ = {}: F̂_opt {f}, paper {pf}",
            published.k2
        );
    }
    if let Some(py) = published.peak_over_u {
        assert!(
            (y - py).abs() <= ytol,
            "{what}: k̂ = {}: peak/U {y}, paper {py}",
            published.k2
        );
    }
}

#[test]
fn paper_writes_every_figure_and_a_report_of_the_computed_numbers() {
    let dir = std::env::temp_dir().join(format!("isolator-paper-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let r = generate(&dir, 0.1, true).unwrap();

    let mut stems = vec!["fig2a", "fig2b", "fig3", "table1"];
    stems.extend(["fig5a", "fig5b", "fig5c", "fig5d", "fig8a", "fig8b", "fig8c", "fig8d"]);
    stems.extend([
        "fig6a", "fig6b", "fig6c", "fig6d", "fig6e", "fig6f", "fig7a", "fig7b", "fig7c",
    ]);
    for s in &stems {
        let svg = std::fs::read_to_string(dir.join(format!("{s}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("polyline"), "{s}.svg has no lines");
        let png = std::fs::read(dir.join(format!("{s}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{s}.png");
    }
    for (csv, head) in [
        ("fig2.csv", "time,x_base,x1_F0"),
        ("fig3.csv", "F,peak_x1,"),
        ("fig5.csv", "k2,F,peak_x1,"),
        ("fig6.csv", "case,time,t_over_Tp,"),
        ("fig7.csv", "case,time,t_over_Tp,"),
        ("fig8.csv", "k2,m2,F,peak_x1,"),
        ("table1.csv", "k2,m2,F_opt,"),
    ] {
        let text = std::fs::read_to_string(dir.join(csv)).unwrap();
        assert!(
            text.starts_with(head),
            "{csv}: header `{}`",
            text.lines().next().unwrap()
        );
        assert!(text.lines().count() > 4, "{csv} has no data");
    }

    // The exact model's numbers against what is known exactly.
    assert!((r.sdof_peak_f0 - 1.705143119240731).abs() < 1e-9, "{}", r.sdof_peak_f0);
    assert!((r.sdof_peak_f4 - 0.9935910432).abs() < 1e-8, "{}", r.sdof_peak_f4);
    assert!((r.sdof_stick - 5.0).abs() < 1e-5, "{}", r.sdof_stick);
    // Section 4.2: the two-DOF design's primary acceleration jumps less than the SDOF's, for every k̂.
    assert_eq!(r.jumps.len(), 4);
    for j in &r.jumps {
        let (two, one) = (j.two_dof, j.sdof);
        assert!(
            two.at_dt < one.at_dt && two.at_quarter_dt < one.at_quarter_dt,
            "k̂ = {}: {j:?}",
            j.k2
        );
        // Continuous (shrinks with the step) against discontinuous (does not).
        assert!(
            two.at_quarter_dt < 0.5 * two.at_dt && one.at_quarter_dt > 0.9 * one.at_dt,
            "k̂ = {}: {j:?}",
            j.k2
        );
    }

    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();

    // Section 3: the computed column, near the published one.
    let section3 = table_after(&report, "## Section 3");
    assert_eq!(section3.len(), 4, "{section3:?}");
    let ours: Vec<f64> = section3.iter().map(|row| number(&row[2])).collect();
    assert!((ours[0] - r.sdof_peak_f0).abs() < 1e-5 && (ours[0] - SDOF_PEAK_UNDAMPED).abs() < 0.01);
    assert!((ours[1] - r.sdof_peak_f4).abs() < 1e-5 && (ours[1] - SDOF_PEAK_AT_F4).abs() < 0.005);
    assert!(
        (ours[2] - r.sdof_opt.f_opt).abs() < 1e-4 && (ours[2] - SDOF_F_OPT).abs() < 0.1,
        "{ours:?}"
    );
    assert!((ours[3] - r.sdof_stick).abs() < 1e-4, "{ours:?}");

    // Table 1: our F̂_opt and peak cells are the computed ones, and within the paper's reading
    // resolution of its numbers.
    let table1 = table_after(&report, "## Table 1");
    assert_eq!(table1.len(), r.table1.len());
    for (row, computed) in table1.iter().zip(&r.table1) {
        assert_eq!(number(&row[0]), computed.k2(), "{row:?}");
        let (f, y) = (number(&row[2]), number(&row[4]));
        assert!((f - computed.f_opt).abs() <= 5e-5, "{row:?}: {}", computed.f_opt);
        assert!(
            (y - computed.peak_over_u()).abs() <= 5e-6,
            "{row:?}: {}",
            computed.peak_over_u()
        );
        check_against_paper(&computed.published, f, y, "report");
    }

    // Full stick: our exact threshold in each row.
    let stick = table_after(&report, "## Full stick");
    assert_eq!(stick.len(), r.stick.len());
    for (row, computed) in stick.iter().zip(&r.stick) {
        assert!((number(&row[3]) - computed.full_stick).abs() <= 5e-5, "{row:?}");
        // Flat on a plot before (or where) it is stuck for the whole pulse.
        assert!(
            number(&row[4]) <= number(&row[5]) && number(&row[5]) <= number(&row[3]) + 1e-4,
            "{row:?}"
        );
    }

    // Section 4.2: the ratio cells say the 2-DOF jump is the smaller.
    for row in table_after(&report, "## Section 4.2") {
        assert!(number(&row[4]) < 1.0 && number(&row[7]) < 1.0, "{row:?}");
    }
    // The paper's smoothing changes the peak by about 1e-4·U, no more than 1e-3·U.
    let smoothing = table_after(&report, "## The paper's smoothing");
    assert_eq!(smoothing.len(), 4);
    for row in smoothing {
        assert!(number(&row[4]).abs() < 1e-3, "{row:?}");
    }

    // The command itself prints the computed Table 1 (independent of --df) beside the paper's.
    let dir2 = dir.join("cmd");
    let out = run_command_line([
        "isolator",
        "paper",
        "--out",
        dir2.to_str().unwrap(),
        "--df",
        "0.5",
        "--no-png",
    ])
    .unwrap();
    let printed: Vec<Vec<f64>> = out
        .lines()
        .skip_while(|l| !l.starts_with("Table 1"))
        .skip(2)
        .take(r.table1.len())
        .map(|l| {
            l.split_whitespace()
                .map(|w| if w == "-" { f64::NAN } else { w.parse().unwrap() })
                .collect()
        })
        .collect();
    assert_eq!(printed.len(), r.table1.len(), "{out}");
    for (line, computed) in printed.iter().zip(&r.table1) {
        // k̂, F̂opt ours, paper, y1/U ours, paper.
        assert_eq!(line[0], computed.k2(), "{out}");
        assert!((line[1] - computed.f_opt).abs() <= 5e-5, "{line:?}: {}", computed.f_opt);
        assert!((line[3] - computed.peak_over_u()).abs() <= 5e-6, "{line:?}");
        check_against_paper(&computed.published, line[1], line[3], "stdout");
    }
    assert!(dir2.join("report.md").exists());
}
