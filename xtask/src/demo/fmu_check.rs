//! The demo's FMU part: packages the FMUs, runs the mission once through
//! `AuvNavMission.fmu` with fmpy (in the project's venv), and compares its position RMSE with
//! the same mission run in process.

use std::path::Path;
use std::process::Command;

use auvnav_model::mission::{Mission, MissionOptions, EVAL_STEP};
use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;

use super::DemoError;

/// Position RMSE of the two runs.
pub struct FmuComparison {
    /// In-process `Mission`, x y z, m.
    pub in_process: [f64; 3],
    /// The FMU under fmpy, x y z, m.
    pub fmu: [f64; 3],
    /// fmpy's wall time for the whole mission, s.
    pub fmpy_wall_s: f64,
}

impl FmuComparison {
    /// Largest relative difference of the two RMSE triples. The trajectories themselves are
    /// bit-identical (tests/tests/fmu_importer.rs checks that); the RMSE sums differ only in
    /// summation order (numpy's pairwise sum against a running sum), so a relative 1e-9 is
    /// the honest bound.
    pub fn max_relative_difference(&self) -> f64 {
        self.in_process
            .iter()
            .zip(&self.fmu)
            .map(|(a, b)| (a - b).abs() / a.abs().max(1e-300))
            .fold(0.0, f64::max)
    }
}

/// `scenario_param` is what the FMU's `scenario` parameter gets: `paper` or a file path.
pub fn run(
    scenario: &Scenario,
    scenario_param: &str,
    seed: u64,
) -> Result<FmuComparison, DemoError> {
    let root = crate::repo_root();
    let fmus = crate::fmu::build().map_err(|e| DemoError::Fmu(e.to_string()))?;
    let mission_fmu = fmus
        .iter()
        .find(|p| p.file_name().is_some_and(|n| n == "AuvNavMission.fmu"))
        .ok_or(DemoError::NoMissionFmu)?;
    let python = crate::test::venv(&root)?;
    let json = fmpy_run(
        &python,
        &root,
        mission_fmu,
        scenario_param,
        seed,
        scenario.duration,
    )?;
    let fmu = rmse_of(&json)?;
    let fmpy_wall_s = json["wall_s"].as_f64().unwrap_or(f64::NAN);

    let options = MissionOptions {
        filter_model_bound: false,
        record: false,
        step: EVAL_STEP,
        ..MissionOptions::default()
    };
    let mut mission = Mission::new(scenario, seed, &NavConfig::tuned_for(scenario), options);
    mission.run_to_end();
    let t = mission.summary().table;
    Ok(FmuComparison {
        in_process: [t.rmse_eta[0], t.rmse_eta[1], t.rmse_eta[2]],
        fmu,
        fmpy_wall_s,
    })
}

fn fmpy_run(
    python: &Path,
    root: &Path,
    fmu: &Path,
    scenario: &str,
    seed: u64,
    stop: f64,
) -> Result<serde_json::Value, DemoError> {
    let script = root.join("xtask/scripts/fmu_mission.py");
    let out = Command::new(python)
        .arg(&script)
        .arg(fmu)
        .arg(scenario)
        .arg(seed.to_string())
        .arg(stop.to_string())
        .output()
        .map_err(|source| DemoError::Spawn {
            script: script.clone(),
            source,
        })?;
    if !out.status.success() {
        return Err(DemoError::Fmpy {
            fmu: fmu.to_path_buf(),
            stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let last = text.lines().last().unwrap_or("");
    Ok(serde_json::from_str(last)
        .map_err(crate::Error::json(format!("fmpy run printed `{last}`")))?)
}

fn rmse_of(json: &serde_json::Value) -> Result<[f64; 3], DemoError> {
    let v = json["rmse"]
        .as_array()
        .filter(|a| a.len() == 3)
        .ok_or_else(|| DemoError::NoRmse(json.to_string()))?;
    let mut r = [0.0; 3];
    for (k, x) in v.iter().enumerate() {
        r[k] = x
            .as_f64()
            .ok_or_else(|| DemoError::NoRmse(format!("`{x}` is not a number")))?;
    }
    Ok(r)
}
