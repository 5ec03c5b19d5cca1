//! `AuvNavFilter`: the navigator alone, for a vehicle simulated elsewhere. Sensor channels
//! and buoy positions are inputs, each with its sample time; a channel is fused once, when its
//! `.t` moves forward, so a held value is never fused twice.

use auvnav_model::nav::Navigator;
use auvnav_model::stepper::TIME_TOL;
use auvnav_model::{MeasurementKind, State12};
use serde::{Deserialize, Serialize};

use crate::channels::{self, Due, FIRST_RANGE, NCH};
use crate::common::{add_state, configured_scenario, NisSum, SharedVars};
use crate::error::ModelError;
use crate::instance::{InitContext, Model};
use crate::table::{BoolVar, RealVec, Role, StrVar, Table, Values};

/// The filter's variables, as the table builder returned them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
struct Vars {
    scenario: StrVar,
    mode: StrVar,
    use_ranges: BoolVar,
    x0: RealVec<12>,
    shared: SharedVars,
}

fn build() -> (Table, Vars) {
    let mut t = Table::default();
    let p = Role::Fixed;
    let scenario = t.string(
        "scenario.name",
        p,
        Some("paper"),
        "scenario whose [filter] tuning and sensor models the filter uses: paper, field, a file in resources/ or a path",
    );
    let mode = t.string(
        "filter.mode",
        p,
        Some("scenario"),
        "scenario (as the scenario says), paper or tight",
    );
    let use_ranges = t.boolean(
        "nav.use_ranges",
        Role::Tunable,
        Some(true),
        "fuse slant ranges (false: acoustic outage, dead reckoning)",
    );
    let x0 = add_state(
        &mut t,
        "x0",
        p,
        Some(0.0),
        "initial guess (x0-hat of eq. 37) of",
    );
    let shared = SharedVars::add(&mut t, Role::Input);
    let vars = Vars {
        scenario,
        mode,
        use_ranges,
        x0,
        shared,
    };
    (t, vars)
}

/// The filter model. Its navigator counts time from the start time (sample stamps are FMU
/// times; `t0` is subtracted once per sample), and is never predicted past its last sample:
/// the outputs are a copy predicted to the communication point, so a sample stamped before
/// the communication point but delivered at the next step is still in order.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Filter {
    nav: Navigator,
    /// `nav` predicted to the last communication point (meaningful when `use_ahead`).
    ahead: Navigator,
    use_ahead: bool,
    vars: Vars,
    nis: NisSum,
    t0: f64,
    /// FMU time stamp of the last fused (or rejected) value of each channel.
    last: [f64; NCH],
}

impl Filter {
    /// Time since the start of FMU time `stamp`. A stamp the mission FMU wrote as
    /// start + k/rate comes back as exactly k/rate (for any rate whose period is a whole
    /// number of nanoseconds), as the in-process navigator sees it: a difference within a few
    /// ulps of the 1 ns grid is put on it (the subtraction's rounding removed). Any other stamp
    /// (a range received by time of flight, at t_e + r/c) is kept as it is, so with start 0 it
    /// is the in-process value to the bit.
    fn elapsed(&self, stamp: f64) -> f64 {
        elapsed_since(self.t0, stamp)
    }
}

/// [`Filter::elapsed`] with the start `t0` given (the push loop's closure borrows the
/// navigator, not the whole model).
fn elapsed_since(t0: f64, stamp: f64) -> f64 {
    let x = stamp - t0;
    let grid = channels::round(x * 1e9) / 1e9;
    let ulps = 8.0 * f64::EPSILON * (stamp.abs() + t0.abs());
    if (x - grid).abs() <= ulps {
        grid
    } else {
        x
    }
}

impl Model for Filter {
    type Error = ModelError;
    const NAME: &'static str = "AuvNavFilter";
    const GUID: &'static str = "{6f1d1d2a-3a57-4b8e-9a52-4d1a7e000002}";
    const DESCRIPTION: &'static str =
        "Navigation filter of Kramar et al. (2023) alone: sensor channels in, estimate out";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 300.0, 0.02);

    fn table() -> Table {
        build().0
    }

    fn initialize(v: &mut Values, t0: f64, ctx: &InitContext) -> Result<Self, ModelError> {
        let vars = build().1;
        let sc = configured_scenario(
            v,
            vars.scenario,
            vars.shared.set,
            vars.mode,
            ctx.resources.as_deref(),
        )?;
        let x0: State12 = v.get(vars.x0);
        // The navigator the scenario describes (its vehicle as the process model, the filter
        // tuned from its sensors), as `cargo xtask demo` and `model::mission::Mission` run it.
        let nav = Navigator::for_scenario(&sc, &x0, 0.0);
        let mut f = Filter {
            ahead: nav.clone(),
            nav,
            use_ahead: false,
            vars,
            nis: NisSum::default(),
            t0,
            last: [f64::NEG_INFINITY; NCH],
        };
        // Samples stamped before the start (the inputs' start value -1 included) are history.
        for ch in 0..NCH {
            let t = v.get(vars.shared.ch.t(ch));
            if t < t0 {
                f.last[ch] = t;
            }
        }
        vars.shared.write_estimate(v, f.nav.estimate(), &f.nis)?;
        Ok(f)
    }

    fn step(&mut self, v: &mut Values, end: f64) -> Result<(), ModelError> {
        // Stamps come from the importer's clock: a stamp within the wrapper's tolerance of the
        // step end, or of the navigator's time, is that instant (one side, always).
        let tol = TIME_TOL.max(1e-9 * (self.t0.abs() + end.abs()));
        let use_ranges = v.get(self.vars.use_ranges);
        // the navigator's time before this step's samples
        let now = self.nav.time();
        // each channel due: its navigator time and the channel, in channel order; the
        // channel's values are read when it is pushed (a 16-byte record gathered and sorted
        // instead of the 72-byte measurement)
        let mut due = [Due::default(); NCH];
        let mut n = 0;
        for (ch, stamp) in self.vars.shared.ch.stamps().into_iter().enumerate() {
            // the stamp first: a held channel (fused already; about half of them in a 0.02 s
            // step at Table 6 rates) is not read further
            let stamp = v.get(stamp);
            if stamp <= self.last[ch] {
                continue; // held: fused already
            }
            self.last[ch] = stamp;
            let mut t = self.elapsed(stamp);
            if t < -tol {
                continue; // before the start: history
            }
            if t > end + tol {
                return Err(ModelError::SampleAfterStep {
                    channel: self.vars.shared.ch.read(v, ch).kind.channel(),
                    stamp,
                    end: self.t0 + end,
                });
            }
            // A stamp a hair before the navigator's time (another channel's sample at the same
            // instant, rounded the other way) is that instant, not out of order.
            if t < now && now - t <= tol {
                t = now;
            }
            if use_ranges || ch < FIRST_RANGE {
                due[n] = Due::new(t, ch);
                n += 1;
            }
        }
        // gathered in channel order above
        channels::sort_gathered(&mut due[..n]);
        // one batch: the estimate is brought up to date after the last sample only
        // (`Navigator::push_all`, the same bits as a push each)
        let (vars, t0, nis) = (&self.vars, self.t0, &mut self.nis);
        let samples = due[..n].iter().map(|d| {
            let mut m = vars.shared.ch.read(v, d.ch);
            m.t = d.t;
            if let MeasurementKind::SlantRange {
                emitted: Some(e), ..
            } = &mut m.kind
            {
                *e = elapsed_since(t0, *e);
            }
            m
        });
        self.nav.push_all(samples, |_, r| nis.add(r));
        self.use_ahead = self.nav.time() < end - tol;
        let e = if self.use_ahead {
            self.ahead.clone_from(&self.nav);
            self.ahead.predict_to(end).map_err(ModelError::Predict)?;
            self.ahead.estimate()
        } else {
            self.nav.estimate()
        };
        self.vars.shared.write_estimate(v, e, &self.nis)?;
        Ok(())
    }
}
