//! What the Monte Carlo consistency tests share.

use auvnav_model::metrics::table::error;
use auvnav_model::mission::{Mission, MissionOptions, CONVERGED_AFTER};
use auvnav_model::nav::{Estimate, NavConfig};
use auvnav_model::scenario::Scenario;
use auvnav_model::state::State12;

/// Runs seed `seed` of `s` under `cfg` at the mission's output step and calls
/// `visit(t, error, estimate)` at every step after convergence (t ≥ `CONVERGED_AFTER`), the
/// error being the estimate's minus the truth's navigation state (angles wrapped).
#[allow(dead_code)] // not every test binary that includes `support` uses it
pub fn for_each_converged_step(
    s: &Scenario,
    seed: u64,
    cfg: &NavConfig,
    mut visit: impl FnMut(f64, &State12, &Estimate),
) {
    for_each_converged_mission_step(s, seed, cfg, |t, m| {
        let est = m.estimate();
        let e = error(&m.truth().vehicle, &est.state);
        visit(t, &e, est);
    });
}

/// [`for_each_converged_step`] handing `visit(t, mission)` the mission itself, for a
/// harness that reads what the estimate does not carry (the augmented filter, the sensors'
/// true biases).
#[allow(dead_code)] // not every test binary that includes `support` uses it
pub fn for_each_converged_mission_step(
    s: &Scenario,
    seed: u64,
    cfg: &NavConfig,
    mut visit: impl FnMut(f64, &mut Mission),
) {
    let opt = MissionOptions::estimates_only();
    let mut m = Mission::new(s, seed, cfg, opt);
    let step = opt.step;
    let mut k = (m.time() / step).round() as u64;
    while !m.finished() {
        k += 1;
        m.step_to(k as f64 * step);
        if m.time() < CONVERGED_AFTER {
            continue;
        }
        visit(m.time(), &mut m);
    }
}

/// A harness knob from the environment: `default` when it is unset or does not parse.
#[allow(dead_code)] // not every test binary that includes `support` has knobs
pub fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The diagnostic harnesses' knobs on the current-at-vehicle state (none set: as tuned):
/// `CUR_SIGMA` its Gauss–Markov σ (m/s), `CUR_TAU` its τ (s).
#[allow(dead_code)]
pub fn current_knobs(cfg: &mut NavConfig) {
    if let Some(v) = std::env::var("CUR_SIGMA").ok().and_then(|v| v.parse().ok()) {
        cfg.current_sigma = v;
    }
    if let Some(v) = std::env::var("CUR_TAU").ok().and_then(|v| v.parse().ok()) {
        cfg.current_tau = v;
    }
}

/// The harnesses' scenario: `SCENARIO=paper|paper-disturbed|survey|field-fleet|field` (default,
/// and any other value: field), with the knob `MISMATCH=fixed|per-seed` setting its
/// `[disturbance.mismatch] draw` (unset: as the file ships it).
#[allow(dead_code)]
pub fn scenario_from_env() -> Scenario {
    let mut s = match env_or("SCENARIO", String::from("field")).as_str() {
        "paper" => Scenario::paper(),
        "paper-disturbed" => Scenario::paper_disturbed(),
        "survey" => Scenario::survey(),
        "field-fleet" => Scenario::field_fleet(),
        _ => Scenario::field(),
    };
    mismatch_knob(&mut s);
    s
}

/// The knob `MISMATCH=fixed|per-seed` on `s`'s `[disturbance.mismatch] draw` (unset or any
/// other value: unchanged).
#[allow(dead_code)]
pub fn mismatch_knob(s: &mut Scenario) {
    use auvnav_model::disturbance::MismatchDraw;
    match env_or("MISMATCH", String::new()).as_str() {
        "fixed" => s.disturbance.mismatch.draw = MismatchDraw::Fixed,
        "per-seed" => s.disturbance.mismatch.draw = MismatchDraw::PerSeed,
        _ => {}
    }
}
