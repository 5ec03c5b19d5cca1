//! The scenario table: per scenario and filter mode, after convergence, the position RMSE,
//! the truth's bound (PCRLB), their ratio, the NEES/NIS verdicts (fraction of steps inside
//! the per-step bounds) and the divergent runs. `cargo xtask demo --all-scenarios` prints it
//! for every shipped scenario; a single-scenario demo prints its rows.

use std::fmt::Write as _;
use std::path::Path;

use auvnav_model::metrics::consistency::MIN_FRACTION_INSIDE;
use auvnav_model::mission::{ModeReport, MonteCarloReport};
use auvnav_model::scenario::Scenario;

use super::{DemoArgs, DemoError};

/// The NIS channel with the smallest fraction of steps inside (after convergence).
fn worst_nis(m: &ModeReport) -> Option<(String, f64)> {
    m.nis
        .iter()
        .map(|c| (c.channel.to_string(), c.converged.fraction_inside))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

fn pct(v: f64) -> String {
    format!("{:.0} %", 100.0 * v)
}

/// The table of `reports` (one block of rows per scenario), with its legend.
pub fn render(reports: &[MonteCarloReport]) -> String {
    let mut s = String::new();
    let t_c = reports.first().map_or(20.0, |r| r.converged_after);
    let _ = writeln!(
        s,
        "after convergence (t ≥ {t_c} s); RMSE and PCRLB in m; NEES/NIS: % of steps inside their per-step 95 % bounds (verdict ≥ {:.0} %)",
        100.0 * MIN_FRACTION_INSIDE
    );
    let _ = writeln!(
        s,
        "{:<16} {:<11} {:>5} | {:>7} {:>7} {:>7} | {:>7} {:>7} {:>7} | {:>5} {:>5} {:>5} | {:>5} {:>5} | {:>5} {:<13} | {:>9}",
        "scenario", "mode", "runs", "RMSE x", "y", "z", "PCRLB x", "y", "z", "ratio", "y", "z",
        "NEES3", "NEES12", "NIS", "worst channel", "divergent"
    );
    for r in reports {
        for m in &r.modes {
            let e = m.rmse_position_converged;
            let _ = write!(
                s,
                "{:<16} {:<11} {:>5} | {:>7.4} {:>7.4} {:>7.4} |",
                r.scenario,
                m.label(),
                r.runs,
                e[0],
                e[1],
                e[2]
            );
            match (m.pcrlb_position_converged, m.pcrlb_ratio_converged()) {
                (Some(b), Some(q)) => {
                    let _ = write!(
                        s,
                        " {:>7.4} {:>7.4} {:>7.4} | {:>5.2} {:>5.2} {:>5.2} |",
                        b[0], b[1], b[2], q[0], q[1], q[2]
                    );
                }
                _ => {
                    let _ = write!(
                        s,
                        " {:>7} {:>7} {:>7} | {:>5} {:>5} {:>5} |",
                        "—", "—", "—", "—", "—", "—"
                    );
                }
            }
            let (nis_ch, nis_f) = worst_nis(m).unwrap_or_else(|| ("—".into(), f64::NAN));
            let _ = writeln!(
                s,
                " {:>5} {:>5} | {:>5} {:<13} | {:>9}",
                pct(m.nees_position.fraction_inside),
                pct(m.nees_full.fraction_inside),
                pct(nis_f),
                nis_ch,
                format!("{}/{}", m.divergent_runs, r.runs)
            );
        }
    }
    if reports.iter().any(|r| r.noiseless_vehicle) {
        let names: Vec<&str> = reports
            .iter()
            .filter(|r| r.noiseless_vehicle)
            .map(|r| r.scenario.as_str())
            .collect();
        let _ = writeln!(
            s,
            "noiseless vehicle in {}: there the PCRLB is the exact-model limit (an estimator that trusts the vehicle model exactly).",
            names.join(", ")
        );
    }
    s
}

/// The smoother's rows of `reports` (`--smooth`): per scenario, after convergence, the RTS
/// smoother's position RMSE beside the smoothing PCRLB, their ratio, the forward filter's
/// RMSE on the same samples and the forward PCRLB, and whether the smoother's targets are met
/// (RMSE ≤ 1.2 × its bound and below the forward filter's on every axis).
pub fn render_smoother(reports: &[MonteCarloReport]) -> String {
    let mut s = String::new();
    let t_c = reports.first().map_or(20.0, |r| r.converged_after);
    let _ = writeln!(
        s,
        "RTS smoother over the default mode, after convergence (t ≥ {t_c} s), m; targets: smoothed ≤ 1.2 × smoothing PCRLB, and below forward, on every axis"
    );
    let _ = writeln!(
        s,
        "{:<16} {:>5} | {:>7} {:>7} {:>7} | {:>7} {:>7} {:>7} | {:>5} {:>5} {:>5} | {:>7} {:>7} {:>7} | {:>7} {:>7} {:>7} | {:>7} {:>7}",
        "scenario", "runs", "smooth x", "y", "z", "SPCRLB x", "y", "z", "ratio", "y", "z",
        "fwd x", "y", "z", "PCRLB x", "y", "z", "≤1.2×", "<fwd"
    );
    let f4 = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4}"));
    let f2 = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.2}"));
    for r in reports {
        for m in r.modes.iter().filter(|m| !m.tof_ignored) {
            let Some(sm) = &m.smoother else { continue };
            let e = sm.rmse_position_converged;
            let fw = sm.forward_rmse_position_converged;
            let b = |k: usize| sm.smoothing_pcrlb_position_converged.map(|b| b[k]);
            let q = |k: usize| sm.ratio().map(|q| q[k]);
            let p = |k: usize| sm.pcrlb_position_converged.map(|b| b[k]);
            let (bound_ok, below) = sm.targets_met();
            let yes = |v: bool| if v { "met" } else { "NOT" };
            let _ = writeln!(
                s,
                "{:<16} {:>5} | {:>7.4} {:>7.4} {:>7.4} | {:>7} {:>7} {:>7} | {:>5} {:>5} {:>5} | {:>7.4} {:>7.4} {:>7.4} | {:>7} {:>7} {:>7} | {:>7} {:>7}",
                r.scenario,
                sm.runs,
                e[0],
                e[1],
                e[2],
                f4(b(0)),
                f4(b(1)),
                f4(b(2)),
                f2(q(0)),
                f2(q(1)),
                f2(q(2)),
                fw[0],
                fw[1],
                fw[2],
                f4(p(0)),
                f4(p(1)),
                f4(p(2)),
                yes(bound_ok),
                yes(below)
            );
        }
    }
    s
}

/// `--all-scenarios`: every model/scenarios/*.toml (paper first, then by name), the Monte
/// Carlo of both modes, `metrics_<name>.json` each, the table printed and written to
/// `scenario_table.txt`.
pub fn all_scenarios(args: &DemoArgs, out: &Path) -> Result<(), DemoError> {
    let dir = crate::repo_root().join("model/scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .map_err(crate::Error::io(&dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort_by_key(|p| {
        let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned());
        (stem.as_deref() != Some("paper"), stem)
    });
    let runs = args.runs.max(1);
    let mut reports = Vec::new();
    let mut written = Vec::new();
    for f in &files {
        let scenario = Scenario::load(f).map_err(|source| DemoError::Scenario {
            path: f.clone(),
            source,
        })?;
        let start = std::time::Instant::now();
        let report = super::navigation::monte_carlo_both(
            &scenario,
            runs,
            args.seed,
            args.converged_after,
            false,
            args.extras(),
        );
        println!(
            "{}: {runs} runs per mode in {:.1} s",
            scenario.name,
            start.elapsed().as_secs_f64()
        );
        let json = out.join(format!("metrics_{}.json", scenario.name));
        super::navigation::write_json(&json, &report)?;
        written.push(json);
        reports.push(report);
    }
    let mut table = render(&reports);
    if args.smooth {
        table.push('\n');
        table.push_str(&render_smoother(&reports));
    }
    println!("\n{table}");
    let path = out.join("scenario_table.txt");
    std::fs::write(&path, &table).map_err(crate::Error::io(&path))?;
    written.push(path);
    for p in &written {
        println!("wrote {}", p.display());
    }
    Ok(())
}
