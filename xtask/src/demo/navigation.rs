//! The demo's navigation part: both filter modes over seeded Monte Carlo runs, the table
//! (RMSE per axis for each mode, the paper's published RMSE, the truth's bound and the
//! filter-model bound, whole run and after convergence), `metrics.json`, and figures like the
//! paper's 13–14 from the first run of each mode.

use std::path::{Path, PathBuf};

use auvnav_model::angle::wrap_pi;
use auvnav_model::mission::{
    monte_carlo_with, ModeReport, MonteCarloOptions, MonteCarloReport, SeriesSample,
};
use auvnav_model::nav::{FilterMode, NavConfig};
use auvnav_model::scenario::Scenario;
use auvnav_model::state::{NAMES, PSI, U, V, X, Y, Z};
use indicatif::{ProgressBar, ProgressStyle};

use super::plots::{self, Panel, Series, Style, COLORS};
use super::DemoError;

/// The runs beside both modes' Monte Carlo (`--smooth`, `--tof-ignored`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Extras {
    /// The RTS smoother over the default mode's runs, with the smoothing PCRLB.
    pub smooth: bool,
    /// The default mode told no emission times.
    pub tof_ignored: bool,
}

/// Runs both modes `runs` times from `seed` and writes the report and figures into `out`.
pub fn run(
    scenario: &Scenario,
    runs: usize,
    seed: u64,
    converged_after: f64,
    extras: Extras,
    out: &Path,
) -> Result<(MonteCarloReport, Vec<PathBuf>), DemoError> {
    let report = monte_carlo_both(scenario, runs, seed, converged_after, true, extras);
    let mut written = Vec::new();
    let json = out.join("metrics.json");
    write_json(&json, &report)?;
    written.push(json);
    for mode in report.modes.iter().filter(|m| !m.tof_ignored) {
        let name = mode_file_name(mode.mode);
        let fig13 = out.join(format!("fig13_estimates_{name}.png"));
        plot_estimates(&fig13, mode)?;
        let fig14 = out.join(format!("fig14_errors_{name}.png"));
        plot_errors(&fig14, mode)?;
        written.extend([fig13, fig14]);
    }
    Ok((report, written))
}

/// Both modes (`NavConfig::both_modes`) over `runs` seeds from `seed`, with the truth's
/// bound, behind a progress bar.
pub fn monte_carlo_both(
    scenario: &Scenario,
    runs: usize,
    seed: u64,
    converged_after: f64,
    record_first: bool,
    extras: Extras,
) -> MonteCarloReport {
    let configs = NavConfig::both_modes(scenario);
    let entries =
        configs.len() + usize::from(extras.tof_ignored && scenario.sensors.range.time_of_flight);
    let pb = ProgressBar::new((runs * entries) as u64);
    pb.set_style(
        ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} runs ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(scenario.name.clone());
    let options = MonteCarloOptions {
        record_first,
        converged_after,
        smooth: extras.smooth,
        tof_ignored: extras.tof_ignored,
        ..MonteCarloOptions::default()
    };
    let report = monte_carlo_with(scenario, &configs, runs, seed, &options, |done, _| {
        pb.set_position(done as u64)
    });
    pb.finish();
    report
}

fn mode_file_name(mode: FilterMode) -> &'static str {
    match mode {
        FilterMode::Tight => "default",
        FilterMode::Paper => "paper",
    }
}

/// Every figure of the table, per mode, without the plotted time series (they are in the
/// figures; the JSON stays small).
pub fn write_json(path: &Path, report: &MonteCarloReport) -> Result<(), DemoError> {
    let mut slim = report.clone();
    for m in &mut slim.modes {
        m.series.clear();
    }
    let text = serde_json::to_string_pretty(&slim).map_err(crate::Error::json("metrics.json"))?;
    Ok(std::fs::write(path, text).map_err(crate::Error::io(path))?)
}

fn pick(series: &[SeriesSample], f: impl Fn(&SeriesSample) -> f64) -> Vec<(f64, f64)> {
    series.iter().map(|s| (s.t, f(s))).collect()
}

fn title(mode: FilterMode) -> &'static str {
    match mode {
        FilterMode::Tight => "default (tightly coupled) mode",
        FilterMode::Paper => "paper mode",
    }
}

/// Figure 13: estimates against truth.
fn plot_estimates(path: &Path, mode: &ModeReport) -> Result<(), DemoError> {
    let s = &mode.series;
    let mut panels = Vec::new();
    for (k, unit, scale) in [
        (X, "m", 1.0),
        (Y, "m", 1.0),
        (Z, "m", 1.0),
        (PSI, "deg", 180.0 / std::f64::consts::PI),
        (U, "m/s", 1.0),
        (V, "m/s", 1.0),
    ] {
        panels.push(Panel {
            title: NAMES[k].to_string(),
            x_label: "t, s".into(),
            y_label: unit.into(),
            series: vec![
                Series::new(
                    "truth",
                    COLORS[0],
                    Style::Line,
                    pick(s, |p| p.truth[k] * scale),
                ),
                Series::new(
                    "estimate",
                    COLORS[1],
                    Style::Line,
                    pick(s, |p| p.estimate[k] * scale),
                ),
            ],
        });
    }
    plots::figure(
        path,
        &format!("Figure 13 (auvnav): EKF estimates, {}", title(mode.mode)),
        &panels,
        2,
    )
}

/// Figure 14: estimation errors with ±3σ bands.
fn plot_errors(path: &Path, mode: &ModeReport) -> Result<(), DemoError> {
    let s = &mode.series;
    let mut panels = Vec::new();
    for (k, unit) in [
        (X, "m"),
        (Y, "m"),
        (Z, "m"),
        (PSI, "rad"),
        (U, "m/s"),
        (V, "m/s"),
    ] {
        let err = |p: &SeriesSample| {
            let e = p.estimate[k] - p.truth[k];
            if k == PSI {
                wrap_pi(e)
            } else {
                e
            }
        };
        panels.push(Panel {
            title: format!("error {}", NAMES[k]),
            x_label: "t, s".into(),
            y_label: unit.into(),
            series: vec![
                Series::new("error", COLORS[1], Style::Line, pick(s, err)),
                Series::new("+3σ", COLORS[5], Style::Band, pick(s, |p| 3.0 * p.sigma[k])),
                Series::new(
                    "−3σ",
                    COLORS[5],
                    Style::Band,
                    pick(s, |p| -3.0 * p.sigma[k]),
                ),
            ],
        });
    }
    plots::figure(
        path,
        &format!(
            "Figure 14 (auvnav): estimation errors and ±3σ, {}",
            title(mode.mode)
        ),
        &panels,
        2,
    )
}
