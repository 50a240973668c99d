//! `isolator sweep`: one full simulation per point of a parameter grid, in parallel on all
//! cores, rows written in grid order; `--shard I/N` for cluster array jobs; `isolator merge`.
//! Each CSV is a header and rows only; its provenance is the sidecar of [`crate::sidecar`].

use crate::grid::{Grid, Shard};
use crate::metrics::{self, RunMetrics, Runner, METRICS};
use crate::plot::{line_plot, Series};
use crate::sidecar::{self, Provenance};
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

/// What the sweep CSVs of isolator 0.1.0 began with (provenance inside the CSV), to say so
/// when merge is given one.
const OLD_MAGIC: &str = "# isolator sweep";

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
    /// Output CSV: a header `index,<swept names>,peak_x1,...` and one row per grid point in grid
    /// order (metrics in SI units; see below), nothing else, so pandas, fmpy and spreadsheets read
    /// it as it is. The grid, parameters, shard and isolator version go to PATH.json beside it,
    /// which `isolator merge` reads.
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
    /// Shard CSVs written by `isolator sweep --shard I/N` of one grid, in any order, each with
    /// the SHARD.csv.json provenance file sweep wrote beside it.
    #[arg(required = true, value_name = "SHARD.csv")]
    pub inputs: Vec<PathBuf>,
    /// Merged CSV and its PATH.json: identical to what the unsharded sweep writes.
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

/// The CSV text of rows [start, end) of a grid: the header line, then the rows.
pub fn csv_text(grid: &Grid, start: usize, results: &[RunMetrics]) -> String {
    let mut s = String::with_capacity(64 + results.len() * 200);
    s.push_str(&header(grid).join(","));
    s.push('\n');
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

/// The column names: `index`, the swept parameters, the metrics.
fn header(grid: &Grid) -> Vec<String> {
    let axes = grid.axes.iter().map(|a| a.name.clone());
    let metrics = METRICS.iter().map(|m| m.name.to_string());
    std::iter::once("index".to_string())
        .chain(axes)
        .chain(metrics)
        .collect()
}

/// Writes a sweep CSV and then its sidecar. A stale sidecar is removed first, so a run that
/// fails half-way never leaves a partial CSV beside a sidecar that vouches for it.
fn write_with_sidecar(path: &Path, text: &str, provenance: &Provenance) -> Result<()> {
    let old = sidecar::path_for(path);
    match std::fs::remove_file(&old) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            bail!("cannot remove the old {}: {e}", old.display())
        }
        _ => {}
    }
    write_file(path, text)?;
    provenance.write(path)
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
    a.stop_time.map(metrics::check_stop_time).transpose()?;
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
    let provenance = Provenance::new(&grid, &a.sweeps, a.stop_time, shard, header(&grid));
    write_with_sidecar(&a.csv, &csv_text(&grid, start, &results), &provenance)?;
    if let Some(path) = &a.plot {
        plot_sweep(path, &grid, start, &results, &a.plot_y)?;
    }
    let n = results.len();
    let per = if n > 0 { elapsed / n as f64 * 1e6 } else { 0.0 };
    Ok(format!(
        "wrote {n} rows (grid points {start}..{end} of {}, shard {}/{}) to {} (provenance in {})\nsimulations: {n} in {elapsed:.4} s ({per:.1} us each of wall time on {} threads)\n",
        grid.len(),
        shard.index,
        shard.count,
        a.csv.display(),
        sidecar::path_for(&a.csv).display(),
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

/// A sweep CSV read back and checked against its sidecar.
#[derive(Clone, Debug)]
pub struct SweepFile {
    pub path: PathBuf,
    pub provenance: Provenance,
    /// The header line.
    pub header: String,
    /// The data lines in file order: exactly the grid points of the shard, in grid order.
    pub rows: Vec<String>,
}

impl SweepFile {
    /// Reads a sweep CSV and its sidecar, and checks that the one describes the other.
    pub fn read(path: &Path) -> Result<SweepFile> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::check_magic(&text, path)?;
        let provenance = Provenance::read(path)?;
        Self::with_provenance(&text, path, provenance)
    }

    /// [`SweepFile::read`] on the texts of the CSV and of its sidecar; `path` only names them
    /// in messages.
    pub fn parse(text: &str, sidecar: &str, path: &Path) -> Result<SweepFile> {
        Self::check_magic(text, path)?;
        Self::with_provenance(text, path, Provenance::parse(sidecar, path)?)
    }

    /// Refuses the CSVs of isolator 0.1.0, which kept their provenance inside.
    fn check_magic(text: &str, path: &Path) -> Result<()> {
        if text.starts_with(OLD_MAGIC) {
            bail!(
                "{}: written by an older isolator that kept its provenance in a `{OLD_MAGIC}` line inside the CSV; run that sweep again for a plain CSV and its .json provenance file",
                path.display()
            );
        }
        Ok(())
    }

    /// The CSV's text checked against its provenance.
    fn with_provenance(text: &str, path: &Path, provenance: Provenance) -> Result<SweepFile> {
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("").to_string();
        if header.split(',').ne(provenance.columns.iter().map(String::as_str)) {
            bail!(
                "{} does not describe {}: it lists the columns `{}` but the CSV's header is `{header}`",
                sidecar::path_for(path).display(),
                path.display(),
                provenance.columns.join(",")
            );
        }
        let rows = lines.filter(|l| !l.trim().is_empty()).map(String::from).collect();
        let file = SweepFile {
            path: path.to_path_buf(),
            provenance,
            header,
            rows,
        };
        file.check_rows()?;
        Ok(file)
    }

    /// The rows must be the grid points of the shard that the sidecar names, all and in order.
    fn check_rows(&self) -> Result<()> {
        let p = &self.provenance;
        let (start, end) = p.shard.range(p.points);
        let (csv, json) = (self.path.display(), sidecar::path_for(&self.path));
        if self.rows.len() != end - start {
            bail!(
                "{csv}: shard {}/{} should hold grid points {start}..{end} ({} rows, per {}) but has {} rows (incomplete run, or the .json of another file?)",
                p.shard.index,
                p.shard.count,
                end - start,
                json.display(),
                self.rows.len()
            );
        }
        for (j, row) in self.rows.iter().enumerate() {
            let first = row.split(',').next().unwrap_or("");
            if first.parse::<usize>().ok() != Some(start + j) {
                bail!(
                    "{} does not describe {csv}: it says shard {}/{} (grid points {start}..{end}), but line {} of the CSV is grid point `{first}`, not {}",
                    json.display(),
                    p.shard.index,
                    p.shard.count,
                    j + 2,
                    start + j
                );
            }
        }
        Ok(())
    }
}

/// `isolator merge`: checks that the shards are of one grid and one isolator version, none
/// missing or repeated, and writes the rows in grid order with the whole grid's sidecar.
pub fn merge(a: &MergeArgs) -> Result<String> {
    let files = a
        .inputs
        .iter()
        .map(|p| SweepFile::read(p))
        .collect::<Result<Vec<_>>>()?;
    let shards = files.len();
    let (text, provenance) = merge_files(files)?;
    write_with_sidecar(&a.csv, &text, &provenance)?;
    Ok(format!(
        "merged {shards} shards, {} rows, into {} (provenance in {})\n",
        provenance.points,
        a.csv.display(),
        sidecar::path_for(&a.csv).display()
    ))
}

/// The merged CSV's text and provenance from shard files read and checked each on its own:
/// they must be shards of one grid by one version, each shard once.
pub fn merge_files(mut files: Vec<SweepFile>) -> Result<(String, Provenance)> {
    if files.is_empty() {
        bail!("merge needs at least one shard CSV");
    }
    check_same_grid(&files)?;
    files.sort_by_key(|f| f.provenance.shard.index);
    check_shards_complete(&files)?;
    let first = &files[0];
    let mut text = first.header.clone();
    text.push('\n');
    for row in files.iter().flat_map(|f| &f.rows) {
        text.push_str(row);
        text.push('\n');
    }
    let provenance = Provenance {
        shard: Shard::WHOLE,
        ..first.provenance.clone()
    };
    Ok((text, provenance))
}

/// Every file against the first: one isolator version, one grid, one shard count.
fn check_same_grid(files: &[SweepFile]) -> Result<()> {
    let first = &files[0];
    let (p0, f0) = (&first.provenance, first.path.display().to_string());
    for f in &files[1..] {
        let (p, f1) = (&f.provenance, f.path.display().to_string());
        if p.isolator_version != p0.isolator_version {
            bail!(
                "{f0} was computed by isolator {} but {f1} by isolator {}: the shards of one sweep must come from one version (run them again with one build)",
                p0.isolator_version,
                p.isolator_version
            );
        }
        if let Some(why) = p0.grid_difference(p, &f0, &f1)? {
            bail!(
                "{f0} and {f1} are not shards of the same grid: {why}\n  `{}` ({} points)\n  `{}` ({} points)",
                p0.command(),
                p0.points,
                p.command(),
                p.points
            );
        }
        if p.shard.count != p0.shard.count {
            bail!(
                "{f0} is shard {}/{} but {f1} is shard {}/{}: mixed shard counts",
                p0.shard.index,
                p0.shard.count,
                p.shard.index,
                p.shard.count
            );
        }
    }
    Ok(())
}

/// Files sorted by shard index: each shard of 1..=N exactly once.
fn check_shards_complete(files: &[SweepFile]) -> Result<()> {
    for w in files.windows(2) {
        let (a, b) = (&w[0].provenance.shard, &w[1].provenance.shard);
        if a.index == b.index {
            bail!(
                "shard {}/{} is given twice ({} and {})",
                a.index,
                a.count,
                w[0].path.display(),
                w[1].path.display()
            );
        }
    }
    let n = files[0].provenance.shard.count;
    let missing: Vec<String> = (1..=n)
        .filter(|i| !files.iter().any(|f| f.provenance.shard.index == *i))
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "missing shard(s) {} of the grid `{}`",
            missing.join(", "),
            files[0].provenance.command()
        );
    }
    Ok(())
}
