//! Line plots of trajectories (time histories) and of sweep results: SVG, or PNG (the SVG
//! rendered by resvg with the DejaVu fonts) when the path ends in `.png`.

use anyhow::{anyhow, Result};
use plotters::coord::ranged1d::Ranged;
use plotters::prelude::*;
use std::path::Path;

/// One line of a plot.
pub struct Series<'a> {
    pub label: String,
    pub x: &'a [f64],
    pub y: &'a [f64],
}

/// The palette of every plot, in the order curves take it.
pub const COLORS: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

/// Size of every plot, pixels.
pub const PLOT_SIZE: (u32, u32) = (900, 540);

/// Writes SVG text to `path`: as it is, or rendered to PNG when the path ends in `.png`.
pub fn write_figure(path: &Path, svg: &str) -> Result<()> {
    let png = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        return std::fs::write(path, svg).map_err(|e| anyhow!("cannot write {}: {e}", path.display()));
    }
    let bytes = svg_to_png(svg).map_err(|e| anyhow!("plot {}: {e}", path.display()))?;
    std::fs::write(path, bytes).map_err(|e| anyhow!("cannot write {}: {e}", path.display()))
}

/// Renders SVG text to PNG bytes (fonts: DejaVu, else the system's sans-serif).
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>> {
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options::default();
    {
        let db = opt.fontdb_mut();
        db.load_fonts_dir("/usr/share/fonts/truetype/dejavu");
        if db.is_empty() {
            db.load_system_fonts();
        }
        db.set_sans_serif_family("DejaVu Sans");
    }
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| anyhow!("cannot parse the SVG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| anyhow!("cannot allocate the image"))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| anyhow!("cannot encode the PNG: {e}"))
}

/// Draws `series` into an SVG (or PNG, by the extension) file with axis labels (units
/// included by the caller).
pub fn line_plot(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Result<()> {
    let svg = line_plot_svg(title, x_label, y_label, series).map_err(|e| anyhow!("plot {}: {e}", path.display()))?;
    write_figure(path, &svg)
}

/// The SVG text of a line plot.
pub fn line_plot_svg(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Result<String> {
    let finite = |v: &&f64| v.is_finite();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for s in series {
        for v in s.x.iter().filter(finite) {
            x0 = x0.min(*v);
            x1 = x1.max(*v);
        }
        for v in s.y.iter().filter(finite) {
            y0 = y0.min(*v);
            y1 = y1.max(*v);
        }
    }
    if x0 > x1 || y0 > y1 {
        return Err(anyhow!("nothing to plot"));
    }
    if x1 == x0 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-12);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, PLOT_SIZE).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| anyhow!("{e}");
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(|e| err(&e))?;
        for (i, s) in series.iter().enumerate() {
            let pts = s.x.iter().copied().zip(s.y.iter().copied()).collect();
            draw_curve(&mut chart, pts, COLORS[i % COLORS.len()], false, Some(&s.label))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// Draws one curve into `chart`, solid (2 px) or dashed (1 px) in `color`, with a legend entry
/// when `label` is given.
pub fn draw_curve<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64>, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
    dashed: bool,
    label: Option<&str>,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow!("{e}");
    let style = color.stroke_width(if dashed { 1 } else { 2 });
    let anno = if dashed {
        chart
            .draw_series(DashedLineSeries::new(pts, 6, 4, style))
            .map_err(|e| err(&e))?
    } else {
        chart.draw_series(LineSeries::new(pts, style)).map_err(|e| err(&e))?
    };
    if let Some(label) = label {
        anno.label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    Ok(())
}

/// Draws the legend of `chart` in its lower left corner, on a translucent white box.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64>, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| anyhow!("{e}"))
}
