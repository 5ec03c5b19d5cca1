//! Every sensor silent for 30 s, thruster codes included (a cable, a bus or a bridge link
//! down): the navigator dead-reckons on the last codes and must come back to the truth once
//! the sensors return. The paper mission's blackout 40–70 s covers the end of its transit:
//! the vehicle reaches its station at ≈ 62 s and stops, while the last codes the filter had
//! still say full ahead, so the estimate is ≈ 3 m ahead of the truth when the sensors return.
//!
//! Measured (paper.toml, default mode, seed 13 as the bridge's end-to-end test runs it), the
//! horizontal error after 90 s: 2.9–3.0 m before the two changes these tests pin, 0.015 m
//! with them.
//! - A range still gated after its buoy was reset from the position it broadcast accuses the
//!   vehicle (`Navigator`'s `vehicle_suspect`): before, the other buoy's fused range (which
//!   agrees with the vehicle only along its own line of sight) reset the run of gated ranges
//!   every ping, so `reinit_after` was never reached and the buoy was reset every 2 s for
//!   the rest of the run.
//! - Codes older than `input_timeout` are no longer the known input: the process noise
//!   becomes that of an unknown command *held* over the outage
//!   (`process_noise::held_command_scale`). With the timeout the horizontal error at the
//!   blackout's end is 0.74 m (at most 2.0 m, at 65 s) and σ 14.2 m: the error is inside σ
//!   at every step; the held codes alone: 3.05 m against σ 0.018 m. With the timeout the
//!   first ranges after the blackout fuse at once (0.018 m at 70.6 s); with the codes held
//!   it is the re-initialisation that recovers (0.041 m at 72.1 s). Modelled first as an
//!   unknown command redrawn every control period (the thrust noise's colour), σ was 0.53 m
//!   against a 3.05 m error: a command held for seconds is not white.

use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;
use auvnav_model::stepper::Stepper;
use auvnav_model::{Measurement, MeasurementKind};

const BLACKOUT: (f64, f64) = (40.0, 70.0);

/// Per 0.1 s step (t, horizontal error m, horizontal σ m) of the estimate against the truth,
/// the navigator given only the measurements `keep` accepts.
fn run(
    scenario: &Scenario,
    config: &NavConfig,
    seed: u64,
    until: f64,
    keep: impl Fn(&Measurement) -> bool,
) -> Vec<(f64, f64, f64)> {
    let x0 = scenario.initial_state();
    let mut stepper = Stepper::new(scenario, seed, config, &x0);
    let mut out = Vec::new();
    for k in 1..=(until * 10.0).round() as u32 {
        let t = f64::from(k) * 0.1;
        stepper.step_to(t, &keep, |_, _| {});
        let (e, truth) = (stepper.estimate(), &stepper.truth().vehicle);
        assert!(
            e.state.iter().all(|v| v.is_finite()),
            "non-finite estimate at {t}"
        );
        let error = (e.state[0] - truth[0]).hypot(e.state[1] - truth[1]);
        let sigma = (e.covariance[(0, 0)] + e.covariance[(1, 1)]).sqrt();
        out.push((t, error, sigma));
    }
    out
}

/// Every measurement in the blackout withheld.
fn outside_blackout(m: &Measurement) -> bool {
    !(m.t >= BLACKOUT.0 && m.t < BLACKOUT.1)
}

/// Only the thruster codes in [`CODES_OUT`] withheld (every other sensor keeps coming).
fn outside_codes_outage(m: &Measurement) -> bool {
    !(matches!(m.kind, MeasurementKind::ThrusterCodes(_))
        && m.t >= CODES_OUT.0
        && m.t < CODES_OUT.1)
}

/// The largest error at or after `from` s.
fn worst(steps: &[(f64, f64, f64)], from: f64) -> f64 {
    steps
        .iter()
        .filter(|(t, ..)| *t >= from)
        .map(|(_, e, _)| *e)
        .fold(0.0, f64::max)
}

#[test]
fn a_blackout_of_every_sensor_is_recovered_from() {
    let s = Scenario::paper();
    let tuned = NavConfig::tuned_for(&s);
    let held = NavConfig {
        input_timeout: f64::MAX,
        ..tuned.clone()
    };
    let timeout = run(&s, &tuned, 13, 120.0, outside_blackout);
    let codes_held = run(&s, &held, 13, 120.0, outside_blackout);
    // the step before the sensors return (t = 69.9 s)
    let end = 698;
    println!(
        "before the blackout (20-40 s) worst {:.4} m; at its end error {:.3} / {:.3} m, sigma \
         {:.3} / {:.4} m; after 90 s worst {:.4} / {:.4} m (timeout / codes held)",
        worst(&timeout[199..400], 0.0),
        timeout[end].1,
        codes_held[end].1,
        timeout[end].2,
        codes_held[end].2,
        worst(&timeout, 90.0),
        worst(&codes_held, 90.0),
    );
    // the same filter up to the blackout
    assert_eq!(timeout[..400], codes_held[..400]);
    assert!(worst(&timeout[199..400], 0.0) < 0.05);
    // the held codes put the estimate metres ahead of a vehicle that stopped, far outside
    // the σ that trusts them ...
    assert!(codes_held[end].1 > 1.0 && codes_held[end].1 > 10.0 * codes_held[end].2);
    // ... while with the timeout σ covers the error at every step of the blackout (the
    // held command's process noise: it does not claim to know what the vehicle was sent) ...
    let blackout = &timeout[399..end + 1];
    assert!(
        blackout.iter().all(|(_, e, s)| e <= &(2.0 * s)),
        "error beyond 2σ in the blackout: {:?}",
        blackout.iter().find(|(_, e, s)| e > &(2.0 * s))
    );
    assert!(timeout[end].2 > 10.0 * codes_held[end].2);
    // ... so the first ranges fuse at once (within 1 s of the sensors' return), where the held
    // codes need the vehicle's re-initialisation; either way it is back within 5 cm
    assert!(worst(&timeout, 71.0) < 0.05, "{}", worst(&timeout, 71.0));
    assert!(worst(&timeout, 90.0) < 0.05, "{}", worst(&timeout, 90.0));
    assert!(
        worst(&codes_held, 90.0) < 0.05,
        "{}",
        worst(&codes_held, 90.0)
    );
}

/// The share of the steps in [`CODES_OUT`] whose horizontal error is within 2σ (98 % for a
/// consistent isotropic 2-D Gaussian).
fn inside_two_sigma(steps: &[(f64, f64, f64)]) -> f64 {
    let window: Vec<_> = steps
        .iter()
        .filter(|(t, ..)| *t >= CODES_OUT.0 && *t < CODES_OUT.1)
        .collect();
    window.iter().filter(|(_, e, s)| *e <= 2.0 * s).count() as f64 / window.len() as f64
}

/// Only the thruster codes lost, 30–200 s (every other sensor keeps coming).
const CODES_OUT: (f64, f64) = (30.0, 200.0);

/// Without codes the filter must not claim to know the command. Measured (seed 13, share of
/// the steps of 30–200 s with the horizontal error within 2σ): paper 1.000 with the codes,
/// 0.986 with the held command's process noise, 0.344 with the unknown command redrawn every
/// control period (its first model), 0.570 with the last codes trusted; field 0.988, 0.994,
/// 0.994, 0.972.
#[test]
fn a_thruster_codes_outage_keeps_sigma_honest() {
    for (name, s) in [("paper", Scenario::paper()), ("field", Scenario::field())] {
        let tuned = NavConfig::tuned_for(&s);
        let held = NavConfig {
            input_timeout: f64::MAX,
            ..tuned.clone()
        };
        let timeout = inside_two_sigma(&run(&s, &tuned, 13, 200.0, outside_codes_outage));
        let codes_held = inside_two_sigma(&run(&s, &held, 13, 200.0, outside_codes_outage));
        println!("{name}: inside 2σ {timeout:.3} (timeout) / {codes_held:.3} (codes held)");
        assert!(timeout >= 0.9, "{name}: {timeout}");
        if name == "paper" {
            // the last codes trusted: the vehicle stopped at its station, the filter did not
            assert!(codes_held < 0.9, "{codes_held}");
        }
    }
}
