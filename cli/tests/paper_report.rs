//! `isolator paper`: every figure and table file is written and the report puts every
//! published number beside ours.

use isolator_cli::explore::run_command_line;
use isolator_cli::paper::{generate, STICK_PUBLISHED, TABLE1_PUBLISHED};

#[test]
fn paper_writes_every_figure_and_a_report_with_every_published_number() {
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
    for (k, _, j2, j1) in &r.jumps {
        assert!(j2[0] < j1[0] && j2[1] < j1[1], "k̂ = {k}: 2-DOF {j2:?} SDOF {j1:?}");
        // Continuous (shrinks with the step) against discontinuous (does not).
        assert!(j2[1] < 0.5 * j2[0] && j1[1] > 0.9 * j1[0], "k̂ = {k}: {j2:?} {j1:?}");
    }

    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    // Section 3.
    for cell in [
        "| 1.7 | 1.70514 |",
        "| 0.99 | 0.99359 |",
        "| 4 | 4.0",
        "| about 5 | 5.0000 |",
    ] {
        assert!(report.contains(cell), "report lacks `{cell}`");
    }
    // Table 1: every published number in its row, beside ours.
    for ((k, f, y, _), (_, pf, py)) in r.table1.iter().zip(TABLE1_PUBLISHED.iter()) {
        let row = report
            .lines()
            .find(|l| l.starts_with(&format!("| {k} | ")) && l.contains(&format!("| {f:.4} |")))
            .unwrap_or_else(|| panic!("no Table 1 row for k̂ = {k}"));
        if let Some(pf) = pf {
            assert!(row.contains(&format!("| {k} | {pf} |")), "{row}");
        }
        if let Some(py) = py {
            assert!(row.contains(&format!("| {py} | {y:.5} |")), "{row}");
        }
    }
    // Full-stick thresholds.
    for ((k, mu, f, _, _), (_, _, p)) in r.stick.iter().zip(STICK_PUBLISHED.iter()) {
        let published = if *p == 9.0 {
            "about 9".to_string()
        } else {
            p.to_string()
        };
        let cell = format!("| {k} | {mu} | {published} | {f:.4} |");
        assert!(report.contains(&cell), "report lacks `{cell}`");
    }
    for section in [
        "## Section 3",
        "## Table 1",
        "## Full stick",
        "## Section 4.2",
        "## The paper's smoothing",
    ] {
        assert!(report.contains(section), "report lacks {section}");
    }
    assert!(report.contains("grid resolution") && report.contains("smoothing"));

    // The command itself prints the Table 1 comparison.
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
    assert!(
        out.contains("Table 1") && out.contains("0.6") && out.contains("1.56"),
        "{out}"
    );
    assert!(dir2.join("report.md").exists());
}
