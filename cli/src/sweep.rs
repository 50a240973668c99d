//! `isolator sweep`: one full simulation per point of a parameter grid, in parallel on all
//! cores, rows written in grid order; `--shard I/N` for cluster array jobs; `isolator merge`.

use crate::grid::{Grid, Shard};
use crate::metrics::{self, RunMetrics, Runner, METRICS};
use crate::plot::{line_plot, Series};
use crate::trajectory::push_number;
use anyhow::{anyhow, bail, Context, Result};
/// The progress bar type of [`run_points`] (`Progress::hidden()` for none).
pub use indicatif::ProgressBar as Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::cell::RefCell;
use std::fmt::Write as _;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// The first token of a sweep CSV's description line.
const MAGIC: &str = "# isolator sweep";

#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    /// Implementation to run; only `native` (the core in this program, f64) is supported by sweep.
    #[arg(long, default_value = "native", value_name = "BACKEND")]
    pub backend: String,
    /// Set a fixed parameter by its shared name, e.g. --set configuration=1 --set m2=0.32 (SI units;
    /// see `isolator params`). Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// A swept parameter (SI units): a range START:STOP:STEP (STOP included when on the grid) or a
    /// list v1,v2,... Repeatable: the grid is the cartesian product, the first --sweep varying slowest.
    #[arg(long = "sweep", value_name = "NAME=START:STOP:STEP|NAME=v1,v2,...", required = true)]
    pub sweeps: Vec<String>,
    /// Output CSV: a `# isolator sweep` description line, a header `index,<swept names>,peak_x1,...`
    /// and one row per grid point in grid order (metrics in SI units; see below).
    #[arg(long, value_name = "PATH")]
    pub csv: PathBuf,
    /// Also plot the displacement peaks [m] against the last swept parameter, one line per value of
    /// the other axes: SVG, or PNG when PATH ends in .png.
    #[arg(long, value_name = "PATH.svg|PATH.png")]
    pub plot: Option<PathBuf>,
    /// Metric(s) to plot [default: peak_x1, peak_x2 and peak_rel for one axis, peak_x1 otherwise].
    #[arg(long = "plot-y", value_name = "METRIC")]
    pub plot_y: Vec<String>,
    /// Run only the I-th (1-based) of N contiguous slices of the grid, e.g. --shard
    /// $SLURM_ARRAY_TASK_ID/8 with --array=1-8; join the files with `isolator merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// End time of every run, s [default: the end of the pulse, T_p, of each point].
    #[arg(long, value_name = "SECONDS")]
    pub stop_time: Option<f64>,
    /// Worker threads [default: all cores].
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// Shard CSVs written by `isolator sweep --shard I/N` of one grid, in any order.
    #[arg(required = true, value_name = "SHARD.csv")]
    pub inputs: Vec<PathBuf>,
    /// Merged CSV: identical to what the unsharded sweep writes.
    #[arg(long, value_name = "PATH")]
    pub csv: PathBuf,
}

/// The help text after the options: the metric columns with units.
pub fn metrics_help() -> String {
    let mut s =
        String::from("Metric columns (SI units; the paper's nondimensional peaks are peak / pulse_amplitude):\n");
    for m in METRICS.iter() {
        let unit = if m.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", m.unit)
        };
        s.push_str(&format!("  {:<18}{unit} {}\n", m.name, m.description));
    }
    s
}

/// Checks `--backend` for the commands that run the native core only.
pub fn check_backend(name: &str, command: &str) -> Result<()> {
    if name != "native" {
        bail!("{command} supports --backend native only (got `{name}`): the sweep metrics need the core's exact peaks and internal step");
    }
    Ok(())
}

/// A progress bar on stderr, hidden when stderr is not a terminal.
pub fn progress(len: usize, what: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_prefix(what.to_string());
    pb
}

thread_local! {
    /// Each worker's simulator: consecutive points that differ in F alone (the last axis of
    /// a sweep over F) share its matrices. The results are those of a fresh simulator.
    static RUNNER: RefCell<Runner> = RefCell::new(Runner::new());
}

/// Runs grid points [start, end) in parallel; results in grid order (each bit for bit what
/// [`metrics::run`] gives for the point).
pub fn run_points(
    grid: &Grid,
    start: usize,
    end: usize,
    stop_time: Option<f64>,
    pb: &ProgressBar,
) -> Result<Vec<RunMetrics>> {
    let n = end - start;
    let threads = rayon::current_num_threads().max(1);
    // Chunks keep the progress bar's lock out of the per-run cost.
    let chunk = (n / (threads * 32)).clamp(1, 256);
    let chunks: Vec<(usize, usize)> = (start..end).step_by(chunk).map(|a| (a, (a + chunk).min(end))).collect();
    let parts = chunks
        .par_iter()
        .map(|&(a, b)| {
            let mut out = Vec::with_capacity(b - a);
            RUNNER.with_borrow_mut(|runner| {
                for k in a..b {
                    let p = grid.params(k)?;
                    let m = runner
                        .run(&p, stop_time)
                        .with_context(|| format!("grid point {k} ({})", grid.describe_point(k)))?;
                    out.push(m);
                }
                anyhow::Ok(())
            })?;
            pb.inc((b - a) as u64);
            Ok(out)
        })
        .collect::<Result<Vec<Vec<RunMetrics>>>>()?;
    Ok(parts.into_iter().flatten().collect())
}

/// The grid's description, the same for every shard of it.
pub fn signature(grid: &Grid, sweeps: &[String], stop_time: Option<f64>) -> String {
    let mut s = String::new();
    for w in &grid.sets {
        s.push_str(&format!(" --set {}", w.trim()));
    }
    for w in sweeps {
        s.push_str(&format!(" --sweep {}", w.trim()));
    }
    if let Some(t) = stop_time {
        s.push_str(&format!(" --stop-time {t}"));
    }
    s.trim().to_string()
}

/// The CSV text of rows [start, end) of a grid.
pub fn csv_text(grid: &Grid, signature: &str, shard: Shard, start: usize, results: &[RunMetrics]) -> String {
    let mut s = String::with_capacity(64 + results.len() * 200);
    s.push_str(&description_line(signature, grid.len(), shard));
    s.push_str(&header(grid));
    for (j, r) in results.iter().enumerate() {
        let k = start + j;
        let _ = write!(s, "{k}");
        for v in grid.point(k).into_iter().chain(r.to_array()) {
            s.push(',');
            push_number(&mut s, v);
        }
        s.push('\n');
    }
    s
}

fn description_line(signature: &str, points: usize, shard: Shard) -> String {
    format!(
        "{MAGIC} points={points} shard={}/{} grid: {signature}\n",
        shard.index, shard.count
    )
}

fn header(grid: &Grid) -> String {
    let mut h = vec!["index"];
    h.extend(grid.axes.iter().map(|a| a.name.as_str()));
    h.extend(METRICS.iter().map(|m| m.name));
    format!("{}\n", h.join(","))
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    let mut f = std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    f.write_all(text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// `isolator sweep`: returns the summary it prints.
pub fn sweep(a: &SweepArgs) -> Result<String> {
    check_backend(&a.backend, "sweep")?;
    let grid = Grid::new(&a.sets, &a.sweeps)?;
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()?
        .unwrap_or(Shard::WHOLE);
    if let Some(t) = a.stop_time {
        if !(t.is_finite() && t > 0.0) {
            bail!("--stop-time must be a finite number of seconds > 0 (got {t})");
        }
    }
    for y in &a.plot_y {
        if metrics::metric_index(y).is_none() {
            bail!(
                "--plot-y `{y}`: unknown metric; known metrics: {}",
                metrics::metric_names()
            );
        }
    }
    let (start, end) = shard.range(grid.len());
    let t0 = std::time::Instant::now();
    let run = || {
        let pb = progress(end - start, "sweep");
        let r = run_points(&grid, start, end, a.stop_time, &pb);
        pb.finish_and_clear();
        r
    };
    let results = match a.threads {
        Some(0) => bail!("--threads must be >= 1"),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| anyhow!("cannot start {n} threads: {e}"))?
            .install(run)?,
        None => run()?,
    };
    let elapsed = t0.elapsed().as_secs_f64();
    let sig = signature(&grid, &a.sweeps, a.stop_time);
    write_file(&a.csv, &csv_text(&grid, &sig, shard, start, &results))?;
    if let Some(path) = &a.plot {
        plot_sweep(path, &grid, start, &results, &a.plot_y)?;
    }
    let n = results.len();
    let per = if n > 0 { elapsed / n as f64 * 1e6 } else { 0.0 };
    Ok(format!(
        "wrote {n} rows (grid points {start}..{end} of {}, shard {}/{}) to {}\nsimulations: {n} in {elapsed:.4} s ({per:.1} us each of wall time on {} threads)\n",
        grid.len(),
        shard.index,
        shard.count,
        a.csv.display(),
        a.threads.unwrap_or_else(rayon::current_num_threads)
    ))
}

/// Plots metrics against the last axis, one series per combination of the other axes.
pub fn plot_sweep(path: &Path, grid: &Grid, start: usize, results: &[RunMetrics], plot_y: &[String]) -> Result<()> {
    let last = grid.axes.last().ok_or_else(|| anyhow!("no axes"))?;
    let ys: Vec<String> = if !plot_y.is_empty() {
        plot_y.to_vec()
    } else if grid.axes.len() == 1 {
        vec!["peak_x1".into(), "peak_x2".into(), "peak_rel".into()]
    } else {
        vec!["peak_x1".into()]
    };
    // Group consecutive rows that share the slower axes' values.
    let nl = last.values.len();
    let mut groups: Vec<(String, Vec<f64>, Vec<Vec<f64>>)> = vec![];
    for (j, r) in results.iter().enumerate() {
        let k = start + j;
        let key = k / nl;
        let label = grid.axes[..grid.axes.len() - 1]
            .iter()
            .zip(grid.point(k))
            .map(|(a, v)| format!("{}={v}", a.name))
            .collect::<Vec<_>>()
            .join(" ");
        if groups.last().map(|g| g.0.clone()) != Some(format!("{key}|{label}")) {
            groups.push((format!("{key}|{label}"), vec![], vec![vec![]; ys.len()]));
        }
        let g = groups.last_mut().expect("pushed");
        g.1.push(grid.point(k)[grid.axes.len() - 1]);
        for (i, y) in ys.iter().enumerate() {
            g.2[i].push(r.get(y).unwrap_or(f64::NAN));
        }
    }
    let mut series = vec![];
    for (key, x, cols) in &groups {
        let label = key.split_once('|').map(|p| p.1).unwrap_or("");
        for (i, y) in ys.iter().enumerate() {
            let name = if label.is_empty() {
                y.clone()
            } else {
                format!("{y} {label}")
            };
            series.push(Series {
                label: name,
                x,
                y: &cols[i],
            });
        }
    }
    let unit = ys
        .iter()
        .filter_map(|y| metrics::metric_index(y).map(|i| METRICS[i].unit))
        .next()
        .unwrap_or("");
    let info = &isolator_core::PARAMETERS[last.index];
    line_plot(
        path,
        &format!("isolator sweep: {}", ys.join(", ")),
        &format!("{} [{}]", last.name, info.unit),
        &format!("{} [{unit}]", ys.join(", ")),
        &series,
    )
}

/// A parsed sweep CSV.
#[derive(Clone, Debug)]
pub struct SweepFile {
    pub path: PathBuf,
    pub signature: String,
    pub points: usize,
    pub shard: Shard,
    pub header: String,
    /// (grid index, the row's text).
    pub rows: Vec<(usize, String)>,
}

impl SweepFile {
    pub fn read(path: &Path) -> Result<SweepFile> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let mut lines = text.lines();
        let first = lines.next().unwrap_or("");
        let bad = || {
            anyhow!(
                "{}: not a sweep CSV (the first line must start `{MAGIC} points=`)",
                path.display()
            )
        };
        let rest = first.strip_prefix(MAGIC).ok_or_else(bad)?.trim();
        let (points, rest) = rest
            .strip_prefix("points=")
            .and_then(|r| r.split_once(' '))
            .ok_or_else(bad)?;
        let (shard, signature) = rest
            .strip_prefix("shard=")
            .and_then(|r| r.split_once(" grid: "))
            .ok_or_else(bad)?;
        let points: usize = points.parse().map_err(|_| bad())?;
        let shard = Shard::parse(shard).with_context(|| format!("{}", path.display()))?;
        let header = lines
            .next()
            .ok_or_else(|| anyhow!("{}: no header line", path.display()))?
            .to_string();
        let mut rows = vec![];
        for (n, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let k: usize = l
                .split(',')
                .next()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| anyhow!("{}:{}: the row does not start with a grid index", path.display(), n + 3))?;
            rows.push((k, l.to_string()));
        }
        Ok(SweepFile {
            path: path.to_path_buf(),
            signature: signature.to_string(),
            points,
            shard,
            header,
            rows,
        })
    }
}

/// `isolator merge`: checks that the shards are of one grid, none missing or repeated, and
/// writes the rows in grid order.
pub fn merge(a: &MergeArgs) -> Result<String> {
    let mut files = a
        .inputs
        .iter()
        .map(|p| SweepFile::read(p))
        .collect::<Result<Vec<_>>>()?;
    let first = files[0].clone();
    for f in &files[1..] {
        if f.signature != first.signature || f.points != first.points {
            bail!(
                "{} and {} are not shards of the same grid:\n  `{}` ({} points)\n  `{}` ({} points)",
                first.path.display(),
                f.path.display(),
                first.signature,
                first.points,
                f.signature,
                f.points
            );
        }
        if f.header != first.header {
            bail!(
                "{} and {} have different headers",
                first.path.display(),
                f.path.display()
            );
        }
        if f.shard.count != first.shard.count {
            bail!(
                "{} is shard {}/{} but {} is shard {}/{}: mixed shard counts",
                first.path.display(),
                first.shard.index,
                first.shard.count,
                f.path.display(),
                f.shard.index,
                f.shard.count
            );
        }
    }
    files.sort_by_key(|f| f.shard.index);
    for w in files.windows(2) {
        if w[0].shard.index == w[1].shard.index {
            bail!(
                "shard {}/{} is given twice ({} and {})",
                w[0].shard.index,
                w[0].shard.count,
                w[0].path.display(),
                w[1].path.display()
            );
        }
    }
    let n = first.shard.count;
    let missing: Vec<String> = (1..=n)
        .filter(|i| !files.iter().any(|f| f.shard.index == *i))
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "missing shard(s) {} of the grid `{}`",
            missing.join(", "),
            first.signature
        );
    }
    let mut text = description_line(&first.signature, first.points, Shard::WHOLE);
    text.push_str(&first.header);
    text.push('\n');
    let mut expect = 0usize;
    for f in &files {
        let (s, e) = f.shard.range(f.points);
        if f.rows.len() != e - s {
            bail!(
                "{}: shard {}/{} should hold grid points {s}..{e} ({} rows) but has {} rows (incomplete run?)",
                f.path.display(),
                f.shard.index,
                n,
                e - s,
                f.rows.len()
            );
        }
        for (k, row) in &f.rows {
            if *k != expect {
                bail!(
                    "{}: row for grid point {k} where {expect} was expected",
                    f.path.display()
                );
            }
            text.push_str(row);
            text.push('\n');
            expect += 1;
        }
    }
    write_file(&a.csv, &text)?;
    Ok(format!(
        "merged {} shards, {} rows, into {}\n",
        files.len(),
        expect,
        a.csv.display()
    ))
}
