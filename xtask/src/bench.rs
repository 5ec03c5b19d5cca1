//! `cargo xtask bench`: the project's performance figures in one run and one table — the
//! filter cycle (both modes, and the default mode as the field scenario configures it), the
//! 300 s mission, the simulator, the FMU `fmi2DoStep` and the
//! bridge's decode + fuse throughput (criterion, short runs), and filterpy on the same
//! default-mode cycle of [`N`] states (`tests/python/bench_filterpy.py --states N` with `target/venv`'s Python), each with its target
//! and, for the filter cycle, the ratio to filterpy. Thread CPU time where the benchmark has
//! it (wall time otherwise, marked); the load average is read before and after each part.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Args;
use serde::Deserialize;

use crate::repo_root;

/// The default mode's state dimension: the cycle the table names and filterpy repeats.
use auvnav_model::nav::tight::N;

/// Options of `cargo xtask bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Criterion measurement time per benchmark, s.
    #[arg(long, default_value_t = 3.0)]
    pub measurement_time: f64,
    /// Criterion warm-up time per benchmark, s.
    #[arg(long, default_value_t = 1.0)]
    pub warm_up_time: f64,
    /// Simulated seconds of filterpy's run (50 cycles per second).
    #[arg(long, default_value_t = 10.0)]
    pub filterpy_seconds: f64,
}

/// Errors of the benchmark run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A command failed or could not start.
    #[error("{0}")]
    Command(String),
    /// filterpy's output was not the expected JSON line.
    #[error("filterpy: {0}")]
    Filterpy(String),
}

/// One part of the run: a name for the load readings and the criterion filter (a regex over
/// full benchmark ids) that selects its benchmarks.
struct Part {
    name: &'static str,
    filter: &'static str,
}

/// Every part runs through the same `cargo bench` command line (these packages and bench
/// targets, only the criterion filter differs), so cargo resolves the features once and
/// builds the benchmarks once: a separate `cargo bench -p <one package>` per part would
/// resolve different feature sets and rebuild the model for each, which on the shared 2-core
/// machine took longer than the measurements themselves.
const PACKAGES: [&str; 3] = ["auvnav-model", "auvnav-fmu", "auvnav-mavlink-bridge"];
const BENCHES: [&str; 4] = ["filter", "simulator", "dostep", "throughput"];

const PARTS: [Part; 4] = [
    Part {
        name: "filter",
        filter: "^((tight|paper)_cycle_50hz_vehicle_model_cpu_time|field_cycle_50hz_cpu_time|mission/paper_300s_(tight|paper)_cpu_time)$",
    },
    Part {
        name: "simulator",
        filter: "^simulator_cpu/(paper_300s_1s_chunks|sensors_only_300s)$",
    },
    Part {
        name: "dostep",
        filter: "^AuvNav(Mission|Filter) fmi2DoStep 0\\.02 s cpu_time$",
    },
    Part {
        name: "bridge",
        filter: "^bridge/decode_fuse$",
    },
];

/// `cargo bench` over [`PACKAGES`] and [`BENCHES`] with `extra` arguments.
fn bench_command(root: &Path, extra: &[&str]) -> Command {
    let mut cmd = cargo();
    cmd.current_dir(root).arg("bench");
    for p in PACKAGES {
        cmd.args(["-p", p]);
    }
    for b in BENCHES {
        cmd.args(["--bench", b]);
    }
    cmd.args(extra);
    cmd
}

/// How a figure is derived from a criterion median (ns per iteration).
#[derive(Clone, Copy)]
enum Kind {
    /// Time per iteration, shown in µs; the target is an upper bound in µs.
    Micros { target: Option<f64> },
    /// Simulated seconds per CPU second, `sim_s` simulated per iteration; the target is a
    /// lower bound.
    RealTime { sim_s: f64, target: Option<f64> },
    /// Messages per second, `messages` per iteration; lower bound.
    Rate { messages: f64, target: Option<f64> },
}

/// One row of the table.
struct Figure {
    /// The row's label (`{N}` stands for [`N`]).
    label: &'static str,
    id: &'static str,
    kind: Kind,
    /// Thread CPU time (else wall time).
    cpu: bool,
    /// Compared with filterpy's cycle.
    vs_filterpy: bool,
}

const FIGURES: [Figure; 10] = [
    Figure {
        label: "50 Hz default-mode cycle ({N} states)",
        id: "tight_cycle_50hz_vehicle_model_cpu_time",
        kind: Kind::Micros { target: Some(1.5) },
        cpu: true,
        vs_filterpy: true,
    },
    // the same cycle as the field scenario configures the filter (the process noise from the
    // commanded thrust, the vertical-current state and the mismatch factors on, all off in the row above): what
    // those cost, beside it; no target of its own
    Figure {
        label:
            "the same, as field.toml configures it (command noise, c_D and the mismatch factors on)",
        id: "field_cycle_50hz_cpu_time",
        kind: Kind::Micros { target: None },
        cpu: true,
        vs_filterpy: false,
    },
    Figure {
        label: "50 Hz paper-mode cycle (12 states)",
        id: "paper_cycle_50hz_vehicle_model_cpu_time",
        kind: Kind::Micros { target: Some(0.5) },
        cpu: true,
        vs_filterpy: false,
    },
    Figure {
        label: "300 s paper mission, default mode",
        id: "mission/paper_300s_tight_cpu_time",
        kind: Kind::RealTime {
            sim_s: 300.0,
            target: Some(15_000.0),
        },
        cpu: true,
        vs_filterpy: false,
    },
    Figure {
        label: "300 s paper mission, paper mode",
        id: "mission/paper_300s_paper_cpu_time",
        kind: Kind::RealTime {
            sim_s: 300.0,
            target: None,
        },
        cpu: true,
        vs_filterpy: false,
    },
    Figure {
        label: "simulator + controller (truth, sensors)",
        id: "simulator_cpu/paper_300s_1s_chunks",
        kind: Kind::RealTime {
            sim_s: 300.0,
            target: Some(50_000.0),
        },
        cpu: true,
        vs_filterpy: false,
    },
    Figure {
        label: "sensors alone",
        id: "simulator_cpu/sensors_only_300s",
        kind: Kind::RealTime {
            sim_s: 300.0,
            target: None,
        },
        cpu: true,
        vs_filterpy: false,
    },
    Figure {
        label: "FMU AuvNavMission fmi2DoStep 0.02 s",
        id: "AuvNavMission fmi2DoStep 0.02 s cpu_time",
        kind: Kind::Micros { target: Some(3.0) },
        cpu: true,
        vs_filterpy: false,
    },
    Figure {
        label: "FMU AuvNavFilter fmi2DoStep 0.02 s",
        id: "AuvNavFilter fmi2DoStep 0.02 s cpu_time",
        kind: Kind::Micros { target: Some(2.0) },
        cpu: true,
        vs_filterpy: false,
    },
    Figure {
        label: "bridge decode + fuse (one core)",
        id: "bridge/decode_fuse",
        kind: Kind::Rate {
            messages: 9_960.0,
            target: Some(100_000.0),
        },
        cpu: false,
        vs_filterpy: false,
    },
];

/// filterpy's cycle must be at least this many times slower than ours.
const FILTERPY_RATIO_TARGET: f64 = 450.0;

#[derive(Deserialize)]
struct BenchmarkJson {
    full_id: String,
}

#[derive(Deserialize)]
struct Estimate {
    point_estimate: f64,
}

#[derive(Deserialize)]
struct Estimates {
    median: Estimate,
}

#[derive(Deserialize)]
struct FilterpyJson {
    cycles: u64,
    wall_s_per_cycle: f64,
    cpu_s_per_cycle: f64,
}

/// The 1-, 5- and 15-minute load averages ("n/a" where /proc/loadavg cannot be read:
/// not Linux).
pub(crate) fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "n/a".into())
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

/// Criterion's medians (ns) by full benchmark id, from `<target>/criterion/**/new/`.
fn medians(dir: &Path) -> HashMap<String, f64> {
    let mut out = HashMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if !p.is_dir() {
                continue;
            }
            if p.file_name().is_some_and(|n| n == "new") {
                let id = std::fs::read_to_string(p.join("benchmark.json"))
                    .ok()
                    .and_then(|s| serde_json::from_str::<BenchmarkJson>(&s).ok());
                let est = std::fs::read_to_string(p.join("estimates.json"))
                    .ok()
                    .and_then(|s| serde_json::from_str::<Estimates>(&s).ok());
                if let (Some(id), Some(est)) = (id, est) {
                    out.insert(id.full_id, est.median.point_estimate);
                }
            } else {
                stack.push(p);
            }
        }
    }
    out
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn run(cmd: &mut Command) -> Result<(), BenchError> {
    crate::run(cmd).map_err(|e| BenchError::Command(e.to_string()))
}

/// Runs every part, then filterpy, and prints the table.
pub fn run_all(args: &BenchArgs) -> Result<(), BenchError> {
    let root = repo_root();
    let criterion_dir = target_dir(&root).join("criterion");
    // build everything first (once), so that compiling does not overlap the measurements
    run(&mut bench_command(&root, &["--no-run"]))?;
    let (warm_up, measure) = (
        args.warm_up_time.to_string(),
        args.measurement_time.to_string(),
    );
    let mut loads = Vec::new();
    for p in &PARTS {
        let before = load_average();
        run(&mut bench_command(
            &root,
            &[
                "--",
                "--warm-up-time",
                &warm_up,
                "--measurement-time",
                &measure,
                p.filter,
            ],
        ))?;
        loads.push((p.name, before, load_average()));
    }
    let before = load_average();
    let py = filterpy(&root, args.filterpy_seconds)?;
    loads.push(("filterpy", before, load_average()));
    let found = medians(&criterion_dir);
    let table = render(&found, &py, &criterion_dir);
    println!("\n{table}");
    println!("load average (1, 5, 15 min) before → after each part:");
    for (name, b, a) in loads {
        println!("  {name:<10} {b} → {a}");
    }
    Ok(())
}

/// filterpy on the same cycle, single-threaded BLAS, CPU time of its process.
fn filterpy(root: &Path, seconds: f64) -> Result<FilterpyJson, BenchError> {
    let python = target_dir(root).join("venv/bin/python");
    if !python.exists() {
        return Err(BenchError::Filterpy(format!(
            "{} not found: `cargo xtask test` creates target/venv from tests/python/requirements.txt",
            python.display()
        )));
    }
    let out = Command::new(&python)
        .current_dir(root)
        .env("OPENBLAS_NUM_THREADS", "1")
        .env("OMP_NUM_THREADS", "1")
        .env("MKL_NUM_THREADS", "1")
        .args([
            "tests/python/bench_filterpy.py",
            "--states",
            &N.to_string(),
            "--json",
            "--seconds",
        ])
        .arg(seconds.to_string())
        .output()
        .map_err(|e| BenchError::Filterpy(format!("could not start {}: {e}", python.display())))?;
    if !out.status.success() {
        return Err(BenchError::Filterpy(format!(
            "exited with {}: {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().unwrap_or_default();
    serde_json::from_str(line).map_err(|e| BenchError::Filterpy(format!("`{line}`: {e}")))
}

/// The table: figure, measured value, target, met, ratio to filterpy.
fn render(found: &HashMap<String, f64>, py: &FilterpyJson, dir: &Path) -> String {
    let mut s = String::new();
    let py_us = py.cpu_s_per_cycle * 1e6;
    let _ = writeln!(
        s,
        "| figure | clock | measured | target | met | filterpy ÷ ours (target ≥ {FILTERPY_RATIO_TARGET:.0}×) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for f in &FIGURES {
        let Some(&ns) = found.get(f.id) else {
            // a benchmark criterion could not analyse leaves no estimate: say so, go on
            let _ = writeln!(
                s,
                "| {} | — | not measured (no `{}` under {}) | — | — | — |",
                f.label,
                f.id,
                dir.display()
            );
            continue;
        };
        let (measured, target, met) = match f.kind {
            Kind::Micros { target } => {
                let us = ns / 1e3;
                (
                    format!("{us:.3} µs"),
                    target.map(|t| format!("≤ {t} µs")),
                    target.map(|t| us <= t),
                )
            }
            Kind::RealTime { sim_s, target } => {
                let x = sim_s / (ns * 1e-9);
                (
                    format!("{:.2} ms ({x:.0}× real time)", ns / 1e6),
                    target.map(|t| format!("≥ {t:.0}×")),
                    target.map(|t| x >= t),
                )
            }
            Kind::Rate { messages, target } => {
                let r = messages / (ns * 1e-9);
                (
                    format!("{r:.0} msgs/s"),
                    target.map(|t| format!("≥ {t:.0} msgs/s")),
                    target.map(|t| r >= t),
                )
            }
        };
        let ratio = if f.vs_filterpy {
            let r = py_us / (ns / 1e3);
            format!(
                "{r:.0}× ({})",
                if r >= FILTERPY_RATIO_TARGET {
                    "met"
                } else {
                    "not met"
                }
            )
        } else {
            "—".into()
        };
        let _ = writeln!(
            s,
            "| {} | {} | {measured} | {} | {} | {ratio} |",
            f.label.replace("{N}", &N.to_string()),
            if f.cpu { "thread CPU" } else { "wall" },
            target.unwrap_or_else(|| "—".into()),
            match met {
                Some(true) => "yes",
                Some(false) => "no",
                None => "—",
            },
        );
    }
    let _ = writeln!(
        s,
        "| filterpy 2.0, the same {N}-state default-mode cycle ({} cycles) | process CPU | {:.3} ms ({:.3} ms wall) | — | — | 1× |",
        py.cycles,
        py.cpu_s_per_cycle * 1e3,
        py.wall_s_per_cycle * 1e3
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The filterpy script accepts the default mode's state dimension, which the run passes
    /// as `--states N` (at N = 33 it did not, and `cargo xtask bench` exited before its table):
    /// read from the script's `--states` choices.
    #[test]
    fn bench_filterpy_accepts_the_filters_state_dimension() {
        let path = repo_root().join("tests/python/bench_filterpy.py");
        let script = std::fs::read_to_string(&path).expect("tests/python/bench_filterpy.py");
        let line = script
            .lines()
            .find(|l| l.contains("\"--states\""))
            .expect("a --states argument");
        let choices = line
            .split("choices=[")
            .nth(1)
            .and_then(|c| c.split(']').next())
            .expect("its choices");
        assert!(
            choices.split(',').any(|c| c.trim() == N.to_string()),
            "--states choices [{choices}] lack N = {N}"
        );
    }

    #[test]
    fn the_table_has_every_figure_with_its_target_and_the_ratio() {
        let found: HashMap<String, f64> = FIGURES
            .iter()
            .map(|f| (f.id.to_string(), 2_000.0))
            .collect();
        let py = FilterpyJson {
            cycles: 500,
            wall_s_per_cycle: 1e-3,
            cpu_s_per_cycle: 9e-4,
        };
        let t = render(&found, &py, Path::new("x"));
        assert_eq!(t.lines().count(), 2 + FIGURES.len() + 1);
        // 2 µs against a 1 µs target; filterpy 900 µs / 2 µs = 450×
        let row = format!("| 50 Hz default-mode cycle ({N} states) | thread CPU | 2.000 µs | ≤ 1.5 µs | no | 450× (met) |");
        assert!(t.contains(&row), "{t}");
        assert!(
            t.contains(&format!("the same {N}-state default-mode cycle")),
            "{t}"
        );
        assert!(t.contains("≥ 15000×"));
        // the field-configured cycle: measured beside it, no target, no ratio
        assert!(
            t.contains("| the same, as field.toml configures it (command noise, c_D and the mismatch factors on) | thread CPU | 2.000 µs | — | — | — |"),
            "{t}"
        );
        let mut missing = found.clone();
        missing.remove("bridge/decode_fuse");
        let t = render(&missing, &py, Path::new("x"));
        assert!(
            t.contains("| bridge decode + fuse (one core) | — | not measured"),
            "{t}"
        );
    }

    #[test]
    fn each_figure_is_selected_by_exactly_one_part() {
        let parts: Vec<regex::Regex> = PARTS
            .iter()
            .map(|p| regex::Regex::new(p.filter).unwrap())
            .collect();
        for f in &FIGURES {
            let n = parts.iter().filter(|r| r.is_match(f.id)).count();
            assert_eq!(n, 1, "{}", f.id);
        }
        // the wall-time variants and other benchmarks stay out of the run
        for id in [
            "tight_cycle_50hz_vehicle_model_with_dvl",
            "mission/paper_300s_tight",
            "simulator/paper_300s_1s_chunks",
            "simulator_cpu/paper_300s_fmu_0.01s_steps",
            "AuvNavMission fmi2DoStep 0.02 s",
            "AuvNavFilter fmi2DoStep 0.02 s (fed a recorded mission)",
            "bridge/decode",
        ] {
            assert!(!parts.iter().any(|r| r.is_match(id)), "{id}");
        }
    }

    #[test]
    fn medians_are_read_by_full_id() {
        let dir = std::env::temp_dir().join(format!("auvnav-bench-test-{}", std::process::id()));
        let new = dir.join("group/some_bench/new");
        std::fs::create_dir_all(&new).unwrap();
        std::fs::write(
            new.join("benchmark.json"),
            r#"{"full_id": "group/some bench"}"#,
        )
        .unwrap();
        std::fs::write(
            new.join("estimates.json"),
            r#"{"median": {"point_estimate": 1234.5}}"#,
        )
        .unwrap();
        let m = medians(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(m.get("group/some bench"), Some(&1234.5));
    }
}
