//! `cargo xtask demo`: the main job. Runs the paper scenario (or `--scenario NAME|FILE`),
//! writes `trajectory.csv` and figures like the paper's 11–12 to `target/demo/` (or `--out
//! DIR`), then runs both filter modes over seeded Monte Carlo runs (`--runs N`) and writes
//! `metrics.json` and figures like 13–14. `--all-scenarios` runs the Monte Carlo of every
//! shipped scenario and prints the scenario table (accuracy after convergence against the
//! truth's bound, consistency, divergence).

mod error;
mod fmu_check;
mod navigation;
mod plots;
mod record;
mod table;

use std::io::Write;
use std::path::{Path, PathBuf};

use auvnav_model::scenario::Scenario;
use auvnav_model::sim::Simulation;
use indicatif::{ProgressBar, ProgressStyle};

pub use error::DemoError;
use plots::{Panel, Series, Style, COLORS};
use record::Row;

/// Output rows per simulated second (the IMU rate of Table 6).
const ROWS_PER_SECOND: f64 = 50.0;

/// Options of `cargo xtask demo`.
#[derive(clap::Args, Debug)]
pub struct DemoArgs {
    /// Scenario: a shipped scenario's name (`paper`, `field`, … in model/scenarios/) or a
    /// TOML file (default: the paper scenario).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Run the Monte Carlo of every shipped scenario (model/scenarios/*.toml) and print the
    /// scenario table; no trajectory, figures or FMU.
    #[arg(long, conflicts_with = "scenario")]
    pub all_scenarios: bool,
    /// Start of the "after convergence" figures, s.
    #[arg(long, default_value_t = auvnav_model::mission::CONVERGED_AFTER)]
    pub converged_after: f64,
    /// Seed of the recorded run (Monte Carlo runs use seed, seed+1, ...).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Monte Carlo runs per filter mode.
    #[arg(long, default_value_t = 20)]
    pub runs: usize,
    /// Skip packaging the FMUs and the fmpy run.
    #[arg(long)]
    pub no_fmu: bool,
    /// Also run the fixed-interval RTS smoother over every default-mode run and print its
    /// rows: RMSE after convergence beside the smoothing PCRLB and the forward filter.
    #[arg(long)]
    pub smooth: bool,
    /// Also run the default mode told no emission times (every range fused as instantaneous
    /// at its reception): the error of ignoring the acoustic time of flight, as a
    /// `tof-ignored` row.
    #[arg(long)]
    pub tof_ignored: bool,
}

impl DemoArgs {
    /// The extra runs asked for.
    pub fn extras(&self) -> navigation::Extras {
        navigation::Extras {
            smooth: self.smooth,
            tof_ignored: self.tof_ignored,
        }
    }
}

/// Runs the demo.
pub fn run(args: &DemoArgs) -> Result<(), DemoError> {
    if !(args.converged_after.is_finite() && args.converged_after >= 0.0) {
        return Err(DemoError::ConvergedAfter(args.converged_after));
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| crate::repo_root().join("target/demo"));
    std::fs::create_dir_all(&out).map_err(crate::Error::io(&out))?;
    if args.all_scenarios {
        return table::all_scenarios(args, &out);
    }
    let scenario = match &args.scenario {
        Some(path) => load_scenario(path)?,
        None => Scenario::paper(),
    };

    println!(
        "scenario `{}`: {} s, seed {}",
        scenario.name, scenario.duration, args.seed
    );
    let rows = simulate(&scenario, args.seed)?;
    let csv = out.join("trajectory.csv");
    write_csv(&csv, &rows)?;
    summarize(&rows);
    let fig11 = out.join("fig11_xy.png");
    plot_xy(&fig11, &scenario, &rows)?;
    let fig12 = out.join("fig12_measurements.png");
    plot_measurements(&fig12, &rows)?;
    let mut written = vec![csv, fig11, fig12];

    let runs = args.runs.max(1);
    println!("\nnavigation: paper and default modes, {runs} seeded runs each");
    let (report, files) = navigation::run(
        &scenario,
        runs,
        args.seed,
        args.converged_after,
        args.extras(),
        &out,
    )?;
    println!("{report}");
    println!("\n{}", table::render(std::slice::from_ref(&report)));
    if args.smooth {
        println!("{}", table::render_smoother(std::slice::from_ref(&report)));
    }
    written.extend(files);

    if !args.no_fmu {
        println!("\nFMU: packaging, then the same mission (seed {}) once through AuvNavMission.fmu with fmpy", args.seed);
        let param = match args.scenario.as_deref().map(resolve_scenario) {
            Some(path) => std::fs::canonicalize(&path)
                .map_err(crate::Error::io(&path))?
                .display()
                .to_string(),
            None => "paper".to_string(),
        };
        let c = fmu_check::run(&scenario, &param, args.seed)?;
        let show = |r: &[f64; 3]| format!("x {:.4}  y {:.4}  z {:.4}", r[0], r[1], r[2]);
        println!("  position RMSE in process:     {}", show(&c.in_process));
        println!(
            "  position RMSE FMU under fmpy: {}  ({:.2} s wall)",
            show(&c.fmu),
            c.fmpy_wall_s
        );
        let diff = c.max_relative_difference();
        if diff < 1e-9 {
            println!("  equal (largest relative difference {diff:.1e}: summation order only)");
        } else {
            return Err(DemoError::FmuDiffers(diff));
        }
    }
    for p in &written {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// A shipped scenario's file for a bare name (`field` → model/scenarios/field.toml), else the
/// path as given.
fn resolve_scenario(arg: &Path) -> PathBuf {
    let name = arg.to_string_lossy();
    let shipped = crate::repo_root()
        .join("model/scenarios")
        .join(format!("{name}.toml"));
    if !arg.exists() && !name.contains('/') && !name.ends_with(".toml") && shipped.exists() {
        shipped
    } else {
        arg.to_path_buf()
    }
}

fn load_scenario(arg: &Path) -> Result<Scenario, DemoError> {
    let path = resolve_scenario(arg);
    Scenario::load(&path).map_err(|source| DemoError::Scenario { path, source })
}

fn progress(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} s ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// Runs truth + sensors once, one row per 1/50 s.
fn simulate(scenario: &Scenario, seed: u64) -> Result<Vec<Row>, DemoError> {
    let mut sim = Simulation::new(scenario, seed);
    let steps = (scenario.duration * ROWS_PER_SECOND).round() as u64;
    let pb = progress(scenario.duration.round() as u64, "simulating");
    let mut rows = Vec::with_capacity(steps as usize + 1);
    rows.push(Row::new(sim.truth()));
    let mut buf = Vec::new();
    for k in 1..=steps {
        let t = k as f64 / ROWS_PER_SECOND;
        sim.advance(t, &mut buf);
        let mut row = Row::new(sim.truth());
        for m in &buf {
            if !m.kind.is_finite() {
                return Err(DemoError::NonFiniteSample(m.kind.channel().to_string()));
            }
            row.put(m);
        }
        buf.clear();
        rows.push(row);
        if k % ROWS_PER_SECOND as u64 == 0 {
            pb.set_position((k as f64 / ROWS_PER_SECOND) as u64);
        }
    }
    pb.finish();
    Ok(rows)
}

fn write_csv(path: &Path, rows: &[Row]) -> Result<(), DemoError> {
    let err = crate::Error::io(path);
    let file = std::fs::File::create(path).map_err(&err)?;
    let mut w = std::io::BufWriter::new(file);
    let buoys = rows.first().map_or(0, |r| r.buoys.len());
    writeln!(w, "{}", record::header(buoys)).map_err(&err)?;
    for r in rows {
        writeln!(w, "{}", record::line(r)).map_err(&err)?;
    }
    Ok(w.flush().map_err(&err)?)
}

fn summarize(rows: &[Row]) {
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return;
    };
    let travelled: f64 = rows
        .windows(2)
        .map(|w| {
            let (a, b) = (&w[0].truth, &w[1].truth);
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
        })
        .sum();
    let count = |f: &dyn Fn(&Row) -> bool| rows.iter().filter(|r| f(r)).count();
    let ranges = count(&|r: &Row| r.ranges.iter().any(|v| v.is_finite()));
    let dvl = count(&|r: &Row| r.channels[9].is_finite());
    let imu = count(&|r: &Row| r.channels[0].is_finite());
    println!(
        "truth: from ({:.1}, {:.1}, {:.1}) to ({:.1}, {:.1}, {:.1}) m in {:.0} s, {:.1} m travelled, \
         final surge {:.2} m/s",
        first.truth[0],
        first.truth[1],
        first.truth[2],
        last.truth[0],
        last.truth[1],
        last.truth[2],
        last.t,
        travelled,
        last.truth[6]
    );
    println!("samples: IMU in {imu} rows, DVL in {dvl}, slant ranges in {ranges}");
}

fn column(rows: &[Row], f: impl Fn(&Row) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.t, f(r))).collect()
}

/// Figure 11: XY (east, north) tracks of the buoys and the vehicle.
fn plot_xy(path: &Path, scenario: &Scenario, rows: &[Row]) -> Result<(), DemoError> {
    let mut series = vec![Series::new(
        "AUV (truth)",
        COLORS[0],
        Style::Line,
        rows.iter().map(|r| (r.truth[1], r.truth[0])).collect(),
    )];
    for i in 0..rows.first().map_or(0, |r| r.buoys.len()) {
        series.push(Series::new(
            &format!("buoy {}", i + 1),
            COLORS[1 + i % 5],
            Style::Line,
            rows.iter()
                .map(|r| (r.buoys[i][1], r.buoys[i][0]))
                .collect(),
        ));
    }
    let panel = Panel {
        title: format!("{}: XY positions of buoys and AUV", scenario.name),
        x_label: "east y, m".into(),
        y_label: "north x, m".into(),
        series,
    };
    plots::figure_with(path, "Figure 11 (auvnav)", &[panel], 1, true)
}

/// A chart of measured channels (`(label, index into Row::channels)`) as dots against the
/// truth component `truth_index` as a line, all scaled by `scale`.
fn versus_truth(
    rows: &[Row],
    title: &str,
    unit: &str,
    measured: &[(&str, usize)],
    truth_index: usize,
    scale: f64,
) -> Panel {
    let mut series: Vec<Series> = measured
        .iter()
        .enumerate()
        .map(|(i, &(label, ch))| {
            Series::new(
                label,
                COLORS[2 + i % 3],
                Style::Dots,
                column(rows, |r| r.channels[ch] * scale),
            )
        })
        .collect();
    series.push(Series::new(
        "truth",
        COLORS[0],
        Style::Line,
        column(rows, |r| r.truth[truth_index] * scale),
    ));
    Panel {
        title: title.into(),
        x_label: "t, s".into(),
        y_label: unit.into(),
        series,
    }
}

/// Figure 12: measurement charts against truth.
fn plot_measurements(path: &Path, rows: &[Row]) -> Result<(), DemoError> {
    let buoys = rows.first().map_or(0, |r| r.buoys.len());
    let mut range_series = Vec::new();
    for i in 0..buoys {
        range_series.push(Series::new(
            &format!("range {}", i + 1),
            COLORS[i % 6],
            Style::Dots,
            column(rows, |r| r.ranges[i]),
        ));
    }
    let deg = 180.0 / std::f64::consts::PI;
    let panels = vec![
        Panel {
            title: "slant ranges".into(),
            x_label: "t, s".into(),
            y_label: "m".into(),
            series: range_series,
        },
        versus_truth(rows, "depth", "z, m", &[("pressure depth", 12)], 2, 1.0),
        versus_truth(
            rows,
            "surge velocity u",
            "m/s",
            &[("IMU", 0), ("DVL", 9)],
            6,
            1.0,
        ),
        versus_truth(
            rows,
            "sway velocity v",
            "m/s",
            &[("IMU", 1), ("DVL", 10)],
            7,
            1.0,
        ),
        versus_truth(rows, "yaw ψ", "deg", &[("attitude", 5)], 5, deg),
        versus_truth(rows, "yaw rate r", "deg/s", &[("gyro", 8)], 11, deg),
    ];
    plots::figure(path, "Figure 12 (auvnav): measurement charts", &panels, 2)
}
