//! The event loop: frames in → decoder → clock → navigator; estimate → messages out on a
//! schedule; sensor supervision (timeouts, buoy loss) and rejection reports.
//!
//! Single-threaded by design: the navigator, the clock and the counters have one owner, and the
//! link threads only move bytes. Nothing here panics on input; every refusal is counted,
//! logged and (rate-limited) sent as STATUSTEXT.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use auvnav_mavlink_dialect::auvnav::*;
use auvnav_model::channel::{Channel, PerChannel};
use auvnav_model::nav::{Estimate, NavConfig, Navigator, Rejection};
use auvnav_model::state::{PHI, PSI, THETA};
use auvnav_model::validate::ConfigError;
use auvnav_model::{Measurement, MeasurementKind, State12};
use mavlink_core::{MavHeader, SigningData};
use nalgebra::Vector3;

use crate::clock::{ClockError, ClockMap};
use crate::config::{Config, Mode};
use crate::decode::{Decoder, Outcome, Rejections};
use crate::encode::{self, Context, CoreCounters, Ratios, SensorHealth};
use crate::framing::{encode_v2, LinkCounters, MAX_FRAME};
use crate::geo::Origin;
use crate::link::{secs_since, Event, Link};
use crate::schedule::{self, Schedule};

/// The normalised innovation squared of an update and its degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Innovation {
    /// NIS.
    pub nis: f64,
    /// Degrees of freedom.
    pub dof: u8,
}

/// Why an estimator did not fuse a measurement.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PushError {
    /// The filter refused it, with its reason (counted by reason in its `Health`).
    #[error(transparent)]
    Rejected(#[from] Rejection),
    /// The filter panicked (a bug); the bridge carries on.
    #[error("navigator panicked (see log)")]
    Panicked,
}

/// What the bridge needs from a navigation filter: the [`Navigator`] in production, a recorder
/// in tests.
pub trait Estimator {
    /// Fuses one measurement or says why not (the state is unchanged then); on success, the
    /// innovation of the update when one ran.
    fn push(&mut self, m: &Measurement) -> Result<Option<Innovation>, PushError>;
    /// The current estimate.
    fn estimate(&self) -> &Estimate;
    /// Takes a new tuning (a ground station's parameter change), or names the refused key.
    /// An estimator without runtime tuning refuses every change.
    fn reconfigure(&mut self, _cfg: &NavConfig) -> Result<(), ConfigError> {
        Err(ConfigError {
            key: "*".into(),
            value: "(any change)".into(),
            reason: "cannot be changed while running".into(),
        })
    }
}

impl Estimator for Navigator {
    fn push(&mut self, m: &Measurement) -> Result<Option<Innovation>, PushError> {
        // A bug in the filter must not take the bridge down: report it as a rejection.
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| Navigator::push(self, m))) {
            Ok(r) => r
                .map(|f| f.nis.map(|nis| Innovation { nis, dof: f.dof }))
                .map_err(PushError::Rejected),
            Err(_) => Err(PushError::Panicked),
        }
    }
    fn estimate(&self) -> &Estimate {
        Navigator::estimate(self)
    }
    fn reconfigure(&mut self, cfg: &NavConfig) -> Result<(), ConfigError> {
        Navigator::reconfigure(self, cfg)
    }
}

/// Log verbosity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, clap::ValueEnum)]
pub enum LogLevel {
    /// Errors only.
    Error,
    /// And warnings (rejections, timeouts).
    Warn,
    /// And link events and periodic stats.
    Info,
    /// And every measurement.
    Debug,
}

/// Which source of its channel a measurement comes from: the buoy for slant ranges and buoy
/// fixes (each buoy is heard, and lost, on its own), 0 for the vehicle's own sensors.
fn source_index(k: &MeasurementKind) -> usize {
    match k {
        MeasurementKind::SlantRange { buoy, .. } | MeasurementKind::BuoyFix { buoy, .. } => *buoy,
        _ => 0,
    }
}

/// How a supervised source is named in logs and STATUSTEXT.
fn source_name(c: Channel, i: usize) -> String {
    match c {
        Channel::SlantRange => format!("buoy {} ranges", i + 1),
        Channel::BuoyFix => format!("buoy {} gps", i + 1),
        c => c.name().to_string(),
    }
}

/// The SYS_STATUS sensor bit a channel reports under.
fn sys_status_bit(c: Channel) -> MavSysStatusSensor {
    match c {
        Channel::Attitude => MavSysStatusSensor::MAV_SYS_STATUS_AHRS,
        Channel::AngularRate => MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_GYRO,
        Channel::ImuVelocity => MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_ACCEL,
        Channel::Dvl => MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_VISION_POSITION,
        Channel::Depth => MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE,
        Channel::SlantRange | Channel::BuoyFix => MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS,
        Channel::ThrusterCodes => MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS,
    }
}

/// The sources supervised for timeouts, indexed by channel and then by
/// [`source_index`] (at most `MAX_BUOYS` per channel: the decoder maps beacons to
/// configured buoys only). A source enters when it is first heard.
#[derive(Debug, Default)]
struct Supervision(PerChannel<Vec<Option<Supervised>>>);

impl Supervision {
    /// The source of `k`, if it has been heard.
    fn get_mut(&mut self, k: &MeasurementKind) -> Option<&mut Supervised> {
        self.0[k.channel()].get_mut(source_index(k))?.as_mut()
    }

    /// The source of `k`, entered as heard at `at` if it is new.
    fn heard(&mut self, k: &MeasurementKind, at: Instant) -> &mut Supervised {
        let list = &mut self.0[k.channel()];
        let i = source_index(k);
        if list.len() <= i {
            list.resize(i + 1, None);
        }
        list[i].get_or_insert(Supervised {
            last: at,
            timed_out: false,
        })
    }

    /// Every heard source as (channel, source index, state), in channel order.
    fn iter(&self) -> impl Iterator<Item = (Channel, usize, &Supervised)> {
        self.0.iter().flat_map(|(c, list)| {
            list.iter()
                .enumerate()
                .filter_map(move |(i, s)| s.as_ref().map(|s| (c, i, s)))
        })
    }

    /// Every heard source, mutable.
    fn iter_mut(&mut self) -> impl Iterator<Item = (Channel, usize, &mut Supervised)> {
        Channel::ALL
            .into_iter()
            .zip(self.0 .0.iter_mut())
            .flat_map(|(c, list)| {
                list.iter_mut()
                    .enumerate()
                    .filter_map(move |(i, s)| s.as_mut().map(|s| (c, i, s)))
            })
    }
}

#[derive(Debug, Clone, Copy)]
struct Supervised {
    last: Instant,
    timed_out: bool,
}

/// A pending STATUSTEXT report, aggregated per reason.
#[derive(Debug, Default)]
struct Reports {
    pending: HashMap<String, (MavSeverity, u64)>,
    next_flush: Option<Instant>,
}

/// The bridge core (everything but the link threads).
pub struct Core<E: Estimator> {
    cfg: Config,
    decoder: Decoder,
    clock: ClockMap,
    make: Box<dyn FnMut(f64) -> E>,
    est: Option<E>,
    start: Instant,
    sensors: Supervision,
    has_position: bool,
    origin_set_by_message: bool,
    /// Counters of the core.
    pub counters: CoreCounters,
    /// Input rejections by reason (decoder and clock; `counters.rejected_decode` is their sum).
    pub rejections: Rejections,
    /// Navigator restarts after a gap longer than `timing.max_predict_s`.
    pub restarts: u64,
    /// Since when every measurement has been too far ahead of the filter.
    too_far_since: Option<Instant>,
    reports: Reports,
    seq: u8,
    log_level: LogLevel,
    log_budget: (Instant, u32),
    /// Periodic messages and their rates.
    schedule: Schedule,
    due: Vec<u32>,
    /// Link counters as of the last tick (SYS_STATUS on request).
    links: LinkCounters,
    /// Bridge clock − navigator clock, s (0 with the wall clock; with the source clock, learnt
    /// from the arrival of each measurement).
    nav_to_boot: f64,
    /// Last innovation test ratios.
    ratios: Ratios,
    /// The autopilot has told us its origin (companion mode).
    origin_from_autopilot: bool,
    /// Last loud warning about a missing origin.
    origin_warned: Option<Instant>,
    signing: Option<Arc<SigningData>>,
    reset_counter: u8,
    make_failed: Option<Instant>,
}

/// A frame to send.
pub type Out = MavMessage;

/// The warning (stderr at start, STATUSTEXT every 30 s) while the origin is the built-in one.
const MISSING_ORIGIN: &str =
    "no [origin] configured: positions are about 44.58N 33.46E, a built-in default";

impl<E: Estimator> Core<E> {
    /// A core with this configuration. `make(t0)` builds the estimator at the first measurement.
    pub fn new(
        cfg: Config,
        make: Box<dyn FnMut(f64) -> E>,
        start: Instant,
        log_level: LogLevel,
        signing: Option<Arc<SigningData>>,
    ) -> Self {
        let origin = Origin::from_deg(cfg.origin.lat_deg, cfg.origin.lon_deg, cfg.origin.alt_m);
        let decoder = Decoder::from_config(&cfg, origin);
        let clock = ClockMap::new(&cfg.timing);
        if cfg.origin.is_missing() {
            eprintln!("auvnav-bridge: warning: {MISSING_ORIGIN}");
        }
        Core {
            decoder,
            clock,
            make,
            est: None,
            start,
            sensors: Supervision::default(),
            has_position: false,
            origin_set_by_message: false,
            counters: CoreCounters::default(),
            rejections: Rejections::default(),
            restarts: 0,
            too_far_since: None,
            reports: Reports::default(),
            seq: 0,
            log_level,
            log_budget: (start, 0),
            schedule: Schedule::new(&cfg, start),
            due: Vec::with_capacity(16),
            links: LinkCounters::default(),
            nav_to_boot: 0.0,
            ratios: Ratios::default(),
            origin_from_autopilot: false,
            origin_warned: None,
            signing,
            reset_counter: 0,
            make_failed: None,
            cfg,
        }
    }

    /// The current estimate, once the navigator exists.
    pub fn estimate(&self) -> Option<&Estimate> {
        self.est.as_ref().map(|e| e.estimate())
    }

    /// Takes the estimator out (tests and tools that inspect it after a run).
    pub fn take_estimator(&mut self) -> Option<E> {
        self.est.take()
    }

    /// The local origin in use.
    pub fn origin(&self) -> &Origin {
        &self.decoder.origin
    }

    fn log(&mut self, level: LogLevel, msg: &str) {
        if level > self.log_level {
            return;
        }
        // At most 20 lines a second: a flood of bad input must not become a flood of logs.
        let now = Instant::now();
        if now.duration_since(self.log_budget.0) > Duration::from_secs(1) {
            if self.log_budget.1 > 20 {
                eprintln!(
                    "auvnav-bridge: warn: {} log lines suppressed",
                    self.log_budget.1 - 20
                );
            }
            self.log_budget = (now, 0);
        }
        self.log_budget.1 += 1;
        if self.log_budget.1 <= 20 {
            let t = secs_since(self.start, now);
            let lv = format!("{level:?}").to_lowercase();
            eprintln!("auvnav-bridge: {t:10.3} {lv}: {msg}");
        }
    }

    fn report(&mut self, severity: MavSeverity, what: String) {
        let e = self.reports.pending.entry(what).or_insert((severity, 0));
        e.1 += 1;
    }

    /// Refuses a measurement before the navigator sees it. The caller counts the reason; this
    /// counts the refusal, logs `detail` and queues `what` for the rate-limited STATUSTEXT, so
    /// every refusal reaches the operator the same way.
    fn reject(&mut self, detail: &str, what: String) {
        self.counters.rejected_decode += 1;
        self.log(LogLevel::Warn, &format!("rejected: {detail}"));
        self.report(MavSeverity::MAV_SEVERITY_WARNING, what);
    }

    fn attitude_estimate(&self) -> Vector3<f64> {
        match self.estimate() {
            Some(e) => Vector3::new(e.state[PHI], e.state[THETA], e.state[PSI]),
            None => Vector3::zeros(),
        }
    }

    /// Handles one received frame; returns messages to send at once (origin replies,
    /// on-update ODOMETRY).
    pub fn on_frame(
        &mut self,
        input_link: bool,
        header: &MavHeader,
        msg: &MavMessage,
        arrival: Instant,
        out: &mut Vec<Out>,
    ) {
        self.serve(header, msg, arrival, out);
        let att = self.attitude_estimate();
        match self.decoder.decode(header, msg, &att) {
            Outcome::Ignored => {}
            Outcome::SetOrigin { lat, lon, alt } => self.set_origin(lat, lon, alt, msg, out),
            Outcome::Rejected(e) => {
                if input_link {
                    self.rejections.count(&e);
                    let m = e.to_string();
                    self.reject(&m, format!("rejected {m}"));
                }
            }
            Outcome::Data(d) if input_link => {
                let arrival_s = secs_since(self.start, arrival);
                let t = match self.clock.map(d.key, d.stamp, arrival_s) {
                    Ok(t) => t,
                    Err(ClockError::Duplicate { .. }) => {
                        self.counters.duplicates += 1;
                        return;
                    }
                    Err(e) => {
                        self.rejections.count_clock(&e);
                        let m = format!(
                            "{}: {e}",
                            d.kinds[0].map(|k| k.channel().name()).unwrap_or("?")
                        );
                        self.reject(&m, format!("rejected {m}"));
                        return;
                    }
                };
                for k in d.kinds.into_iter().flatten() {
                    let k = crate::decode::on_navigator_clock(k, d.stamp.secs, t);
                    self.push(t, k, arrival, out);
                }
            }
            Outcome::Data(_) => {}
        }
    }

    /// The ground-station services (see [`crate::gcs`]) and, in companion mode, the
    /// autopilot's GPS_GLOBAL_ORIGIN.
    #[allow(deprecated)] // PING, REQUEST_DATA_STREAM: superseded, still sent by ground stations.
    fn serve(&mut self, header: &MavHeader, msg: &MavMessage, now: Instant, out: &mut Vec<Out>) {
        let me = crate::gcs::Me {
            sysid: self.cfg.identity.sysid,
            compid: self.cfg.our_compid(),
            companion: self.cfg.mode == Mode::Companion,
        };
        let from = crate::gcs::Peer {
            sysid: header.system_id.min(255) as u8,
            compid: header.component_id,
        };
        if let MavMessage::GPS_GLOBAL_ORIGIN(o) = msg {
            // The autopilot's own origin (our system, its autopilot component).
            if me.companion && from.sysid == me.sysid && from.compid == 1 {
                self.autopilot_origin(o.latitude, o.longitude, o.altitude, out);
            }
            return;
        }
        // Only what a ground station sends reaches the services (sensor traffic is most of it).
        if !matches!(
            msg,
            MavMessage::COMMAND_LONG(_)
                | MavMessage::COMMAND_INT(_)
                | MavMessage::PARAM_REQUEST_LIST(_)
                | MavMessage::PARAM_REQUEST_READ(_)
                | MavMessage::PARAM_SET(_)
                | MavMessage::MISSION_REQUEST_LIST(_)
                | MavMessage::MISSION_COUNT(_)
                | MavMessage::MISSION_CLEAR_ALL(_)
                | MavMessage::TIMESYNC(_)
                | MavMessage::PING(_)
                | MavMessage::FILE_TRANSFER_PROTOCOL(_)
                | MavMessage::REQUEST_DATA_STREAM(_)
        ) {
            return;
        }
        let mut schedule = std::mem::take(&mut self.schedule);
        let boot_ns = (secs_since(self.start, now) * 1e9).min(i64::MAX as f64) as i64;
        let set = {
            let produce = |id: u32| self.produce(id, now);
            let mut env = crate::gcs::Env {
                cfg: &self.cfg,
                schedule: &mut schedule,
                now,
                boot_ns,
                produce: &produce,
            };
            crate::gcs::answer(msg, me, from, &mut env, out)
        };
        self.schedule = schedule;
        if let Some(set) = set {
            self.set_param(set, now, out);
        }
    }

    /// Applies a PARAM_SET: the configuration check, then the navigator's; echoes the value,
    /// or PARAM_ERROR and the unchanged value.
    fn set_param(&mut self, set: crate::gcs::ParamSet, now: Instant, out: &mut Vec<Out>) {
        use crate::params::{self, ParamError};
        let p = &params::PARAMS[set.index];
        let result = params::set(&self.cfg, set.index, set.value).and_then(|next| {
            if p.filter {
                if let Some(est) = self.est.as_mut() {
                    est.reconfigure(&next.nav_config())
                        .map_err(|e| ParamError::Navigator {
                            name: p.name,
                            source: e.in_section("filter"),
                        })?;
                }
            }
            Ok(next)
        });
        match result {
            Ok(next) => {
                self.schedule.set_rates(&self.cfg.rates, &next.rates, now);
                self.cfg = next;
                self.log(
                    LogLevel::Info,
                    &format!("parameter {} = {}", p.name, p.get(&self.cfg)),
                );
            }
            Err(e) => {
                self.log(LogLevel::Warn, &format!("PARAM_SET refused: {e}"));
                out.push(crate::gcs::param_error(
                    p.name,
                    set.index as i16,
                    e.code(),
                    set.from,
                ));
            }
        }
        out.push(MavMessage::PARAM_VALUE(params::value(&self.cfg, set.index)));
    }

    /// Seconds on the bridge clock of navigator time `t`, within [0, now].
    fn boot_of(&self, t: f64, now_s: f64) -> f64 {
        (t + self.nav_to_boot).clamp(0.0, now_s.max(0.0))
    }

    /// What the encoder needs at `now`.
    fn context(&self, now: Instant) -> Context<'_> {
        let now_s = secs_since(self.start, now);
        let est = self.estimate();
        let stale = self.cfg.filter.stale_range;
        let buoys_heard = est.map_or(0, |e| {
            e.health
                .since_range
                .iter()
                .take(self.cfg.buoys.len())
                .filter(|s| s.is_some_and(|s| s <= stale))
                .count() as u8
        });
        let unix_us = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_micros().min(u64::MAX as u128) as u64);
        Context {
            origin: &self.decoder.origin,
            boot_ms: encode::boot_ms(encode::boot_us(now_s)),
            est_boot_us: est.map_or(0, |e| encode::boot_us(self.boot_of(e.t, now_s))),
            unix_us,
            sensors: self.sensor_health(),
            has_position: self.has_position,
            healthy: self.healthy(),
            range_sigma: (self.cfg.filter.sigma_range.powi(2)
                + self.cfg.filter.range_bias_sigma.powi(2))
            .sqrt(),
            buoys_heard,
            ratios: self.ratios,
        }
    }

    /// Message `id` as the bridge would send it at `now` (None: not one of ours, or nothing
    /// to say yet — no estimate, no position fix).
    #[allow(deprecated)] // SET_GPS_GLOBAL_ORIGIN: superseded, what ArduSub takes.
    fn produce(&self, id: u32, now: Instant) -> Option<MavMessage> {
        use mavlink_core::MessageData;
        let ctx = self.context(now);
        let est = self.estimate();
        let companion = self.cfg.mode == Mode::Companion;
        match id {
            HEARTBEAT_DATA::ID => Some(encode::heartbeat(companion, &ctx)),
            GLOBAL_POSITION_INT_DATA::ID => est.and_then(|e| encode::global_position_int(e, &ctx)),
            LOCAL_POSITION_NED_DATA::ID => est.and_then(|e| encode::local_position_ned(e, &ctx)),
            ATTITUDE_DATA::ID => est.and_then(|e| encode::attitude(e, &ctx)),
            ODOMETRY_DATA::ID => {
                est.and_then(|e| encode::odometry(e, &ctx, companion, self.reset_counter))
            }
            GPS_INPUT_DATA::ID => est.and_then(|e| encode::gps_input(e, &ctx)),
            SYS_STATUS_DATA::ID => Some(encode::sys_status(&ctx, &self.links)),
            EXTENDED_SYS_STATE_DATA::ID => Some(encode::extended_sys_state()),
            ESTIMATOR_STATUS_DATA::ID => est.map(|e| encode::estimator_status(e, &ctx)),
            EKF_STATUS_REPORT_DATA::ID => est.map(|e| encode::ekf_status_report(e, &ctx)),
            GPS_GLOBAL_ORIGIN_DATA::ID => Some(encode::gps_global_origin(
                &self.decoder.origin,
                ctx.boot_ms as u64 * 1000,
            )),
            HOME_POSITION_DATA::ID => Some(encode::home_position(&ctx)),
            SYSTEM_TIME_DATA::ID => Some(encode::system_time(&ctx)),
            // Until the autopilot has told us its origin, and only one we were given.
            SET_GPS_GLOBAL_ORIGIN_DATA::ID => (companion
                && !self.origin_from_autopilot
                && (!self.cfg.origin.is_missing() || self.origin_set_by_message))
                .then(|| {
                    encode::set_gps_global_origin(
                        &self.decoder.origin,
                        self.cfg.identity.sysid,
                        ctx.boot_ms as u64 * 1000,
                    )
                }),
            AUVNAV_BRIDGE_STATS_DATA::ID => Some(encode::stats(
                ctx.boot_ms,
                &self.links,
                &self.counters,
                self.restarts,
            )),
            _ => None,
        }
    }

    /// The autopilot's GPS_GLOBAL_ORIGIN: its local frame is the one its navigation uses, so
    /// the bridge adopts it before its first position fix; a different origin after that is
    /// reported and not taken (the estimate is about the old one).
    fn autopilot_origin(&mut self, lat: i32, lon: i32, alt: i32, out: &mut Vec<Out>) {
        if !(-900_000_000..=900_000_000).contains(&lat)
            || !(-1_800_000_000..=1_800_000_000).contains(&lon)
        {
            return;
        }
        let theirs = Origin::from_deg(lat as f64 * 1e-7, lon as f64 * 1e-7, alt as f64 * 1e-3);
        let first = !self.origin_from_autopilot;
        self.origin_from_autopilot = true;
        if theirs == self.decoder.origin {
            if first {
                self.log(LogLevel::Info, "autopilot origin matches ours");
            }
        } else if !self.has_position {
            self.adopt_origin(theirs, "origin taken from the autopilot", out);
        } else {
            self.log(
                LogLevel::Warn,
                "autopilot origin differs from ours after the first fix; kept ours",
            );
            self.report(
                MavSeverity::MAV_SEVERITY_WARNING,
                "autopilot origin differs; kept ours".into(),
            );
        }
    }

    #[allow(deprecated)]
    fn set_origin(&mut self, lat: i32, lon: i32, alt: i32, msg: &MavMessage, out: &mut Vec<Out>) {
        if let MavMessage::SET_GPS_GLOBAL_ORIGIN(o) = msg {
            if o.target_system != 0 && o.target_system != self.cfg.identity.sysid {
                return;
            }
        }
        let new = Origin::from_deg(lat as f64 * 1e-7, lon as f64 * 1e-7, alt as f64 * 1e-3);
        if !self.cfg.origin.accept_set_origin || self.origin_set_by_message {
            if new != self.decoder.origin {
                self.log(
                    LogLevel::Warn,
                    "SET_GPS_GLOBAL_ORIGIN ignored: origin already set",
                );
                self.report(
                    MavSeverity::MAV_SEVERITY_WARNING,
                    "origin already set; ignored".into(),
                );
            }
        } else if !(-900_000_000..=900_000_000).contains(&lat)
            || !(-1_800_000_000..=1_800_000_000).contains(&lon)
        {
            self.report(
                MavSeverity::MAV_SEVERITY_WARNING,
                format!("bad origin {lat} {lon}"),
            );
        } else {
            self.adopt_origin(new, "origin set", out);
        }
        out.push(encode::gps_global_origin(&self.decoder.origin, 0));
    }

    /// Makes `origin` the decoder's origin (set by a message, so it is not replaced again),
    /// and says so on stderr and to the ground station.
    fn adopt_origin(&mut self, origin: Origin, what: &str, out: &mut Vec<Out>) {
        self.decoder.origin = origin;
        self.origin_set_by_message = true;
        let (lat, lon) = (origin.lat.to_degrees(), origin.lon.to_degrees());
        self.log(
            LogLevel::Info,
            &format!("{what}: {lat:.7} {lon:.7} {:.3} m", origin.alt),
        );
        out.push(encode::statustext(
            MavSeverity::MAV_SEVERITY_INFO,
            &format!("auvnav: {what}"),
        ));
    }

    fn push(&mut self, t: f64, kind: MeasurementKind, arrival: Instant, out: &mut Vec<Out>) {
        if !self.cfg.use_ranges && matches!(kind, MeasurementKind::SlantRange { .. }) {
            // NAV_USE_RANGES = 0: heard (the buoy is not "lost") but not fused.
            if let Some(s) = self.sensors.get_mut(&kind) {
                s.last = arrival;
            }
            return;
        }
        let s = self.sensors.heard(&kind, arrival);
        s.last = arrival;
        if s.timed_out {
            s.timed_out = false;
            let n = source_name(kind.channel(), source_index(&kind));
            self.log(LogLevel::Warn, &format!("{n} back"));
            out.push(encode::statustext(
                MavSeverity::MAV_SEVERITY_NOTICE,
                &format!("auvnav: {n} back"),
            ));
        }
        if self.est.is_none() {
            // A navigator that failed to start is retried at most once a second.
            if self
                .make_failed
                .is_some_and(|t| arrival.saturating_duration_since(t) < Duration::from_secs(1))
            {
                self.counters.rejected_nav += 1;
                return;
            }
            let make = &mut self.make;
            match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| make(t))) {
                Ok(e) => self.est = Some(e),
                Err(_) => {
                    self.counters.rejected_nav += 1;
                    self.make_failed = Some(arrival);
                    self.log(LogLevel::Error, "navigator could not start (panicked)");
                    return;
                }
            }
        }
        let Some(mut now_t) = self.est.as_ref().map(|e| e.estimate().t) else {
            return;
        };
        // No single push predicts further than `max_predict_s`. A gap that stays longer for a
        // second of wall time (every stream agrees: the sensors really were silent) restarts
        // the navigator at the new time; one bad stamp cannot last that long.
        if t - now_t > self.cfg.timing.max_predict_s {
            let since = *self.too_far_since.get_or_insert(arrival);
            if arrival.saturating_duration_since(since) < Duration::from_secs(1) {
                self.rejections.predict_too_far += 1;
                let m = format!("{} {:.3} s ahead of the filter", kind.channel(), t - now_t);
                self.reject(&m, format!("rejected {}: too far ahead", kind.channel()));
                return;
            }
            let make = &mut self.make;
            match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| make(t))) {
                Ok(e) => self.est = Some(e),
                Err(_) => {
                    self.counters.rejected_nav += 1;
                    return;
                }
            }
            self.restarts += 1;
            self.too_far_since = None;
            self.has_position = false;
            let text = format!("auvnav: navigator restarted after a {:.0} s gap", t - now_t);
            self.log(LogLevel::Error, &text);
            out.push(encode::statustext(
                MavSeverity::MAV_SEVERITY_CRITICAL,
                &text,
            ));
            now_t = t;
        } else {
            self.too_far_since = None;
        }
        let mut t = t;
        if t < now_t {
            if now_t - t <= self.cfg.timing.late_tolerance_s {
                t = now_t;
            } else {
                self.rejections.late += 1;
                let m = format!("{} late by {:.3} s", kind.channel(), now_t - t);
                self.reject(&m, format!("rejected {}: late", kind.channel()));
                return;
            }
        }
        self.counters.measurements += 1;
        let m = Measurement { t, kind };
        let result = match self.est.as_mut() {
            Some(est) => est.push(&m),
            None => return,
        };
        match result {
            Ok(innovation) => {
                self.counters.fused += 1;
                if self.cfg.timing.clock == crate::config::ClockMode::Source {
                    self.nav_to_boot = secs_since(self.start, arrival) - t;
                }
                if let Some(i) = innovation {
                    self.note_innovation(&kind, i);
                }
                if matches!(kind, MeasurementKind::SlantRange { .. }) {
                    self.has_position = true;
                }
                if self.log_level >= LogLevel::Debug {
                    self.log(
                        LogLevel::Debug,
                        &format!("fused {} at {t:.3}", kind.channel()),
                    );
                }
                if self.cfg.rates.on_update {
                    use mavlink_core::MessageData;
                    out.extend(self.produce(ODOMETRY_DATA::ID, arrival));
                }
            }
            Err(why) => {
                self.counters.rejected_nav += 1;
                self.log(
                    LogLevel::Warn,
                    &format!("navigator rejected {}: {why}", kind.channel()),
                );
                self.report(
                    MavSeverity::MAV_SEVERITY_WARNING,
                    format!("nav rejected {}", kind.channel()),
                );
            }
        }
    }

    /// Keeps the test ratio (NIS over the gate threshold) of an update for ESTIMATOR_STATUS.
    fn note_innovation(&mut self, kind: &MeasurementKind, i: Innovation) {
        if i.dof == 0 || !i.nis.is_finite() {
            return;
        }
        let gate =
            auvnav_model::nav::chi2::gate_threshold(i.dof as usize, self.cfg.filter.gate_sigma);
        let ratio = i.nis / gate;
        let r = &mut self.ratios;
        match kind {
            MeasurementKind::Dvl { .. } | MeasurementKind::ImuVelocity(_) => r.velocity = ratio,
            MeasurementKind::SlantRange { .. } | MeasurementKind::BuoyFix { .. } => {
                r.horizontal = ratio
            }
            MeasurementKind::Depth(_) => r.vertical = ratio,
            MeasurementKind::Attitude(_) => r.heading = ratio,
            MeasurementKind::AngularRate(_) | MeasurementKind::ThrusterCodes(_) => {}
        }
    }

    /// No sensor timed out, and the navigator does not call itself degraded (a known buoy
    /// unheard too long, a run of rejected ranges).
    fn healthy(&self) -> bool {
        !self.sensors.iter().any(|(_, _, s)| s.timed_out)
            && self.estimate().is_none_or(|e| e.health.ok)
    }

    fn sensor_health(&self) -> SensorHealth {
        let mut h = SensorHealth::default();
        let mut bad = MavSysStatusSensor::empty();
        for (c, _, s) in self.sensors.iter() {
            h.present |= sys_status_bit(c);
            if s.timed_out {
                bad |= sys_status_bit(c);
            }
        }
        h.healthy = h.present - bad;
        h
    }

    /// Periodic work at `now`: timeouts, scheduled outputs, STATUSTEXT reports.
    pub fn tick(&mut self, now: Instant, link_counters: &LinkCounters, out: &mut Vec<Out>) {
        let timeout = Duration::from_secs_f64(self.cfg.timing.sensor_timeout_s);
        let mut newly: Vec<(Channel, usize)> = Vec::new();
        for (c, i, s) in self.sensors.iter_mut() {
            if !s.timed_out && now.saturating_duration_since(s.last) > timeout {
                s.timed_out = true;
                newly.push((c, i));
            }
        }
        for (c, i) in newly {
            let text = match c {
                Channel::SlantRange => format!("auvnav: buoy {} lost", i + 1),
                _ => format!("auvnav: {} timeout", source_name(c, i)),
            };
            self.log(LogLevel::Warn, &text);
            out.push(encode::statustext(MavSeverity::MAV_SEVERITY_WARNING, &text));
        }
        self.links = *link_counters;
        // ODOMETRY.reset_counter follows the navigator's controlled re-initialisations.
        self.reset_counter = self
            .estimate()
            .map_or(0, |e| e.health.reinitialisations as u8);
        if self.cfg.origin.is_missing()
            && !self.origin_set_by_message
            && self
                .origin_warned
                .is_none_or(|t| now.saturating_duration_since(t) >= Duration::from_secs(30))
        {
            self.origin_warned = Some(now);
            out.push(encode::statustext(
                MavSeverity::MAV_SEVERITY_WARNING,
                "auvnav: no [origin] set; using 44.58N 33.46E",
            ));
        }
        let mut due = std::mem::take(&mut self.due);
        self.schedule.take_due(now, &mut due);
        for id in due.drain(..) {
            out.extend(self.produce(id, now));
        }
        self.due = due;
        // Aggregated rejection reports, at most once a second.
        let flush = self.reports.next_flush.is_none_or(|t| now >= t);
        if flush && !self.reports.pending.is_empty() {
            let mut items: Vec<_> = self.reports.pending.drain().collect();
            items.sort_by(|a, b| a.0.cmp(&b.0));
            for (what, (sev, n)) in items.into_iter().take(4) {
                let text = if n > 1 {
                    format!("auvnav: {what} x{n}")
                } else {
                    format!("auvnav: {what}")
                };
                out.push(encode::statustext(sev, &text));
            }
            self.reports.pending.clear();
            self.reports.next_flush = Some(now + Duration::from_secs(1));
        }
    }

    /// Summary line of every counter (logged at exit and with `--log-level info` every 10 s).
    pub fn stats_line(&self, l: &LinkCounters) -> String {
        let c = &self.counters;
        let mut line = format!(
            "stats: frames_ok={} bad_crc={} unknown_id={} parse_error={} unsigned_dropped={} bad_signature={} replayed={} kernel_drops={} truncated={} garbage_bytes={} measurements={} fused={} rejected_decode={} rejected_nav={} duplicates={} restarts={} tx_frames={} tx_errors={}",
            l.frames_ok, l.bad_crc, l.unknown_id, l.parse_error, l.unsigned_dropped, l.bad_signature,
            l.replayed, l.kernel_drops, l.truncated, l.garbage_bytes, c.measurements, c.fused,
            c.rejected_decode, c.rejected_nav, c.duplicates, self.restarts, c.tx_frames, c.tx_errors
        );
        // Rejections by reason, the non-zero ones.
        for (name, n) in self.rejections.by_reason() {
            if n > 0 {
                line.push_str(&format!(" rejected.{name}={n}"));
            }
        }
        line
    }

    /// Serialises `msg` with our ids and the next sequence number.
    pub fn frame(&mut self, msg: &MavMessage, buf: &mut [u8; MAX_FRAME]) -> usize {
        let h = MavHeader {
            system_id: self.cfg.identity.sysid as u32,
            component_id: self.cfg.our_compid(),
            sequence: self.seq,
        };
        self.seq = self.seq.wrapping_add(1);
        encode_v2(h, msg, self.signing.as_deref(), buf)
    }

    /// Configuration in use.
    pub fn config(&self) -> &Config {
        &self.cfg
    }
}

/// The initial state guess of the configuration.
pub fn initial_state(cfg: &Config) -> State12 {
    match &cfg.initial_state {
        Some(v) => State12::from_iterator(v.iter().copied()),
        None => State12::zeros(),
    }
}

/// Runs the bridge until `stop` is set or every stream input has ended.
pub fn run<E: Estimator>(
    mut core: Core<E>,
    links: Vec<Link>,
    events: Receiver<Event>,
    stop: Arc<AtomicBool>,
) -> LinkCounters {
    let mut out: Vec<Out> = Vec::with_capacity(32);
    let mut buf = [0u8; MAX_FRAME];
    let mut last_stats_log = Instant::now();
    let stream_inputs = links
        .iter()
        .filter(|l| l.input && matches!(l.spec, crate::config::LinkSpec::Stdin))
        .count();
    let other_inputs = links
        .iter()
        .filter(|l| l.input && !matches!(l.spec, crate::config::LinkSpec::Stdin))
        .count();
    let mut eofs = 0;
    let totals = |links: &[Link]| links.iter().map(|l| l.counters()).sum::<LinkCounters>();
    let mut counters = totals(&links);
    loop {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let ev = events.recv_timeout(Duration::from_millis(5));
        let now = Instant::now();
        match ev {
            Ok(Event::Frame {
                link,
                frame,
                arrival,
            }) => {
                let input = links.get(link).is_some_and(|l| l.input);
                core.on_frame(input, &frame.header, &frame.msg, arrival, &mut out);
            }
            Ok(Event::Status { link, text }) => {
                let name = links
                    .get(link)
                    .map(|l| l.spec.to_string())
                    .unwrap_or_default();
                core.log(LogLevel::Info, &format!("{name}: {text}"));
            }
            Ok(Event::Eof { link }) => {
                let name = links
                    .get(link)
                    .map(|l| l.spec.to_string())
                    .unwrap_or_default();
                core.log(LogLevel::Info, &format!("{name}: end of input"));
                eofs += 1;
                if eofs >= stream_inputs && other_inputs == 0 {
                    // Flush the last estimate once before leaving.
                    core.schedule.due_now(
                        &[
                            schedule::Group::Position,
                            schedule::Group::Odometry,
                            schedule::Group::Stats,
                        ],
                        now,
                    );
                    core.tick(now, &counters, &mut out);
                    send_all(&mut core, &links, &mut out, &mut buf);
                    std::thread::sleep(Duration::from_millis(50));
                    break;
                }
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        counters = totals(&links);
        core.tick(now, &counters, &mut out);
        send_all(&mut core, &links, &mut out, &mut buf);
        if core.log_level >= LogLevel::Info && last_stats_log.elapsed() > Duration::from_secs(10) {
            last_stats_log = Instant::now();
            let line = core.stats_line(&counters);
            core.log(LogLevel::Info, &line);
        }
    }
    counters = totals(&links);
    eprintln!("auvnav-bridge: {}", core.stats_line(&counters));
    counters
}

fn send_all<E: Estimator>(
    core: &mut Core<E>,
    links: &[Link],
    out: &mut Vec<Out>,
    buf: &mut [u8; MAX_FRAME],
) {
    for m in out.drain(..) {
        let n = core.frame(&m, buf);
        for l in links.iter().filter(|l| l.output) {
            if l.send(&buf[..n]) {
                core.counters.tx_frames += 1;
            } else {
                core.counters.tx_errors += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::compid;
    use auvnav_model::nav::Health;
    use auvnav_model::Cov12;
    use auvnav_model::State12;

    /// Records what reaches it; refuses depths deeper than 1000 m (to exercise the nav path).
    struct Recorder {
        got: Vec<Measurement>,
        est: Estimate,
    }

    impl Estimator for Recorder {
        fn push(&mut self, m: &Measurement) -> Result<Option<Innovation>, PushError> {
            if m.t < self.est.t {
                return Err(Rejection::OutOfOrder {
                    t: m.t,
                    now: self.est.t,
                }
                .into());
            }
            if let MeasurementKind::Depth(z) = m.kind {
                if z > 1000.0 {
                    return Err(Rejection::Refused {
                        channel: auvnav_model::Channel::Depth,
                    }
                    .into());
                }
                self.est.state[2] = z;
            }
            self.est.t = m.t;
            self.got.push(*m);
            Ok(None)
        }
        fn estimate(&self) -> &Estimate {
            &self.est
        }
    }

    fn core(cfg: Config) -> (Core<Recorder>, Instant) {
        let start = Instant::now();
        let c = Core::new(
            cfg,
            Box::new(|t0| Recorder {
                got: Vec::new(),
                est: Estimate {
                    t: t0,
                    state: State12::zeros(),
                    covariance: Cov12::identity().into(),
                    health: Health {
                        ok: true,
                        ..Health::default()
                    },
                    biases: Default::default(),
                },
            }),
            start,
            LogLevel::Error,
            None,
        );
        (c, start)
    }

    fn depth(ms: u32, z_hpa: f32) -> MavMessage {
        MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
            time_boot_ms: ms,
            press_abs: z_hpa,
            ..Default::default()
        })
    }

    /// What the core sends on a tick at `now` (no link errors counted).
    fn ticked<E: Estimator>(c: &mut Core<E>, now: Instant) -> Vec<Out> {
        let mut out = Vec::new();
        c.tick(now, &LinkCounters::default(), &mut out);
        out
    }

    /// The texts of the STATUSTEXT messages among `out`.
    fn statustexts(out: &[MavMessage]) -> Vec<String> {
        out.iter()
            .filter_map(|m| match m {
                MavMessage::STATUSTEXT(s) => Some(s.text.to_str().unwrap_or("").to_string()),
                _ => None,
            })
            .collect()
    }

    /// An attitude (level, heading north) stamped `ms` after boot, without rates (NaN: the
    /// bridge fuses the angles alone), the probe the timing tests use.
    fn attitude(ms: u32) -> MavMessage {
        MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: ms,
            rollspeed: f32::NAN,
            pitchspeed: f32::NAN,
            yawspeed: f32::NAN,
            ..Default::default()
        })
    }

    impl<E: Estimator> Core<E> {
        /// `msg` from component `comp` of system 1 on an input link, arriving at `at`.
        fn feed(&mut self, comp: u8, msg: &MavMessage, at: Instant, out: &mut Vec<Out>) {
            self.on_frame(true, &hdr(comp), msg, at, out);
        }
    }

    fn hdr(comp: u8) -> MavHeader {
        MavHeader {
            system_id: 1,
            component_id: comp,
            sequence: 0,
        }
    }

    #[test]
    fn duplicates_are_never_fused_twice_and_late_ones_are_clamped_or_refused() {
        let mut cfg = Config::default();
        cfg.timing.clock = crate::config::ClockMode::Source;
        cfg.timing.late_tolerance_s = 0.05;
        let (mut c, start) = core(cfg);
        let mut out = Vec::new();
        let p = 1013.25 + 50.0;
        c.feed(compid::DEPTH, &depth(1000, p), start, &mut out);
        // The same message again (two routes): dropped as a duplicate.
        c.feed(compid::DEPTH, &depth(1000, p), start, &mut out);
        // An attitude 30 ms older than the filter time: fused at the filter time.
        let att = attitude(970);
        c.feed(compid::AHRS, &att, start, &mut out);
        // One 200 ms older: refused as late.
        let att_old = attitude(800);
        c.feed(compid::AHRS, &att_old, start, &mut out);
        let got = &c.est.as_ref().unwrap().got;
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].t, 1.0);
        assert_eq!(got[1].t, 1.0);
        assert_eq!(c.counters.duplicates, 1);
        assert_eq!(c.counters.rejected_decode, 1);
        assert_eq!(c.counters.fused, 2);
    }

    #[test]
    fn sensor_messages_on_output_only_links_are_not_fused() {
        let (mut c, start) = core(Config::default());
        let mut out = Vec::new();
        c.on_frame(
            false,
            &hdr(compid::DEPTH),
            &depth(1000, 1020.0),
            start,
            &mut out,
        );
        assert!(c.est.is_none());
        assert_eq!(c.counters.measurements, 0);
    }

    #[test]
    fn navigator_rejections_are_counted_and_reported() {
        let (mut c, start) = core(Config::default());
        let mut out = Vec::new();
        c.feed(compid::DEPTH, &depth(1000, 1020.0), start, &mut out);
        // 1100 m deep: the recorder refuses it.
        c.feed(
            compid::DEPTH,
            &depth(1100, 1013.25 + 111_000.0),
            start,
            &mut out,
        );
        assert_eq!((c.counters.fused, c.counters.rejected_nav), (1, 1));
        let out = ticked(&mut c, start + Duration::from_millis(10));
        let texts = statustexts(&out);
        assert!(
            texts.iter().any(|t| t.contains("nav rejected depth")),
            "{texts:?}"
        );
    }

    #[test]
    fn timeouts_send_statustext_and_degrade_heartbeat_then_recover() {
        let mut cfg = Config::default();
        cfg.timing.sensor_timeout_s = 0.5;
        cfg.rates.heartbeat = 10.0;
        let (mut c, start) = core(cfg);
        let mut out = Vec::new();
        let lat = 445_800_000;
        let lon = 334_600_000;
        let r = MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
            time_usec: 1_000_000,
            beacon_id: 1,
            range: 10_000,
            lat,
            lon,
            ..Default::default()
        });
        c.feed(compid::MODEM, &r, start, &mut out);
        let out = ticked(&mut c, start + Duration::from_millis(100));
        let hb = |out: &[MavMessage]| {
            out.iter().find_map(|m| match m {
                MavMessage::HEARTBEAT(h) => Some(h.system_status),
                _ => None,
            })
        };
        assert_eq!(hb(&out), Some(MavState::MAV_STATE_ACTIVE));
        let out = ticked(&mut c, start + Duration::from_millis(1100));
        assert!(statustexts(&out).iter().any(|t| t.contains("buoy 1 lost")));
        assert_eq!(hb(&out), Some(MavState::MAV_STATE_CRITICAL));
        let r2 = MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
            time_usec: 2_000_000,
            beacon_id: 1,
            range: 10_000,
            lat,
            lon,
            ..Default::default()
        });
        let mut out = Vec::new();
        c.feed(
            compid::MODEM,
            &r2,
            start + Duration::from_millis(1200),
            &mut out,
        );
        assert!(statustexts(&out).iter().any(|t| t.contains("back")));
        let out = ticked(&mut c, start + Duration::from_millis(1300));
        assert_eq!(hb(&out), Some(MavState::MAV_STATE_ACTIVE));
    }

    fn imu(usec: u64) -> MavMessage {
        MavMessage::HIGHRES_IMU(HIGHRES_IMU_DATA {
            time_usec: usec,
            xgyro: 0.01,
            fields_updated: HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_XGYRO
                | HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_YGYRO
                | HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_ZGYRO,
            ..Default::default()
        })
    }

    fn navigator_core(clock: crate::config::ClockMode) -> (Core<Navigator>, Instant) {
        let mut cfg = Config::default();
        cfg.timing.clock = clock;
        let nav = cfg.nav_config();
        let start = Instant::now();
        let c = Core::new(
            cfg,
            Box::new(move |t0| Navigator::new(&nav, &State12::zeros(), t0)),
            start,
            LogLevel::Error,
            None,
        );
        (c, start)
    }

    #[test]
    fn a_frame_two_days_ahead_leaves_the_estimate_where_it_was() {
        for clock in [
            crate::config::ClockMode::Source,
            crate::config::ClockMode::Wall,
        ] {
            let (mut c, start) = navigator_core(clock);
            let mut out = Vec::new();
            let at = |ms: u32| start + Duration::from_millis(ms as u64 - 1000);
            let p = 1013.25 + 50.0;
            for k in 0..20u32 {
                let ms = 1000 + 100 * k;
                c.feed(compid::DEPTH, &depth(ms, p), at(ms), &mut out);
            }
            let before = c.estimate().unwrap().clone();
            // CRC-valid, configured source, two days ahead.
            let bad = 2900 + 172_800_000;
            c.feed(compid::DEPTH, &depth(bad, p), at(3000), &mut out);
            let after = c.estimate().unwrap();
            assert_eq!(after.t, before.t, "{clock:?}");
            assert_eq!(after.state, before.state, "{clock:?}");
            assert_eq!(c.rejections.stamp_ahead, 1, "{clock:?}");
            // The stream carries on at once.
            let fused = c.counters.fused;
            for k in 0..10u32 {
                let ms = 3000 + 100 * k;
                c.feed(compid::DEPTH, &depth(ms, p), at(ms), &mut out);
            }
            assert_eq!(c.counters.fused, fused + 10, "{clock:?}");
            let e = c.estimate().unwrap();
            assert!(
                e.t < 5.0 && (e.state[2] - before.state[2]).abs() < 1.0,
                "{clock:?}: {}",
                e.t
            );
        }
    }

    #[test]
    fn wall_clock_bad_stamps_do_not_block_any_stream() {
        let (mut c, start) = navigator_core(crate::config::ClockMode::Wall);
        let mut out = Vec::new();
        let p = 1013.25 + 50.0;
        // The sender's clock is 500 s ahead of the bridge's; depth and IMU at 10 Hz.
        let send = |c: &mut Core<Navigator>, k: u64, out: &mut Vec<Out>, d_ms: u32, i_us: u64| {
            let arrival = start + Duration::from_millis(100 * k + 2);
            c.feed(compid::DEPTH, &depth(d_ms, p), arrival, out);
            c.feed(compid::IMU, &imu(i_us), arrival, out);
        };
        for k in 0..30u64 {
            send(
                &mut c,
                k,
                &mut out,
                500_000 + 100 * k as u32,
                (500_000 + 100 * k) * 1000,
            );
        }
        let fused = c.counters.fused;
        // One depth stamped 2 s ahead, one IMU stamped 2 days ahead.
        send(
            &mut c,
            30,
            &mut out,
            500_000 + 3000 + 2000,
            (500_000 + 3000 + 172_800_000) * 1000,
        );
        assert_eq!(c.rejections.stamp_ahead, 2);
        assert_eq!(c.counters.fused, fused);
        // Both streams and the gyro go on without a single loss.
        for k in 31..60u64 {
            send(
                &mut c,
                k,
                &mut out,
                500_000 + 100 * k as u32,
                (500_000 + 100 * k) * 1000,
            );
        }
        assert_eq!(c.counters.fused, fused + 2 * 29);
        assert_eq!(c.rejections.late + c.rejections.stamp_past, 0);
    }

    #[test]
    fn a_long_real_gap_restarts_the_navigator_instead_of_one_huge_prediction() {
        let mut cfg = Config::default();
        cfg.timing.clock = crate::config::ClockMode::Wall;
        cfg.timing.max_predict_s = 5.0;
        let (mut c, start) = core(cfg);
        let mut out = Vec::new();
        let p = 1013.25 + 50.0;
        c.feed(compid::DEPTH, &depth(1000, p), start, &mut out);
        // 20 s of silence, then the stream resumes (10 Hz): refused for a second, then a
        // restart at the new time.
        for k in 0..12u32 {
            let at = start + Duration::from_millis(20_000 + 100 * k as u64);
            c.feed(compid::DEPTH, &depth(21_000 + 100 * k, p), at, &mut out);
        }
        assert_eq!(c.restarts, 1);
        assert_eq!(c.rejections.predict_too_far, 10);
        let t = c.estimate().unwrap().t;
        assert!(t > 20.0, "{t}");
        assert!(statustexts(&out).iter().any(|t| t.contains("restarted")));
    }

    #[test]
    fn rejections_are_counted_by_reason_and_our_own_ids_are_not_input() {
        let mut cfg = Config::default();
        cfg.timing.clock = crate::config::ClockMode::Source;
        // A depth source with the component left out: our own frames would match it.
        cfg.sources.depth.compid = None;
        let (mut c, start) = core(cfg);
        let mut out = Vec::new();
        let p = 1013.25 + 50.0;
        c.feed(compid::DEPTH, &depth(1000, p), start, &mut out);
        // Our own ids (1/1).
        c.feed(1, &depth(1100, p), start, &mut out);
        // Above the surface.
        c.feed(compid::DEPTH, &depth(1200, 900.0), start, &mut out);
        // In the past, and late.
        c.feed(compid::DEPTH, &depth(900, p), start, &mut out);
        let late_att = attitude(500);
        c.feed(compid::AHRS, &late_att, start, &mut out);
        // A buoy fix without a fix.
        let nofix = MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
            time_usec: 2_000_000,
            fix_type: GpsFixType::GPS_FIX_TYPE_2D_FIX,
            lat: 445_800_000,
            lon: 334_600_000,
            ..Default::default()
        });
        let b = MavHeader {
            system_id: 101,
            component_id: compid::GPS,
            sequence: 0,
        };
        c.on_frame(true, &b, &nofix, start, &mut out);
        let r = c.rejections;
        assert_eq!(
            (r.own_ids, r.above_surface, r.stamp_past, r.late, r.no_fix),
            (1, 1, 1, 1, 1),
            "{r:?}"
        );
        assert_eq!(c.counters.rejected_decode, 5);
        assert_eq!(c.counters.fused, 1);
    }

    /// A time-of-flight RANGING_BEACON through the core reaches the navigator as the
    /// measurement a one-way-travel-time modem means: `time_usec` the reception t and the
    /// emission t − r/c, or `time_usec` the emission e and the reception e + r/c (c =
    /// `water.sound_speed`). The fused estimate equals, to the bit, an in-process navigator's
    /// fed those measurements, and differs from one fed the same ranges without emission.
    #[test]
    fn time_of_flight_ranges_fuse_as_the_in_process_navigator_does() {
        use crate::config::RangingTime;
        for ranging in [RangingTime::Reception, RangingTime::Emission] {
            let mut cfg = Config::default();
            cfg.timing.clock = crate::config::ClockMode::Source;
            cfg.sources.ranging_time = ranging;
            cfg.water.sound_speed = 1480.0;
            let c = cfg.water.sound_speed;
            let nav = cfg.nav_config();
            let origin = Origin::from_deg(cfg.origin.lat_deg, cfg.origin.lon_deg, cfg.origin.alt_m);
            let decoder = Decoder::from_config(&cfg, origin);
            let start = Instant::now();
            let make = nav.clone();
            let mut core = Core::new(
                cfg,
                Box::new(move |t0| Navigator::new(&make, &State12::zeros(), t0)),
                start,
                LogLevel::Error,
                None,
            );
            let mut out = Vec::new();
            // What the navigator must be fed, built from the message fields alone.
            let (mut want, mut without) = (Vec::new(), Vec::new());
            let p_hpa = 1013.25f32 + 50.0;
            let z = decoder.depth_from_hpa(p_hpa as f64);
            let beacons = [(445_801_000, 334_600_000), (445_800_000, 334_602_000)];
            for k in 0..40u32 {
                let ms = 1000 + 100 * k;
                let d = depth(ms, p_hpa);
                core.feed(compid::DEPTH, &d, start, &mut out);
                let m = Measurement {
                    t: ms as f64 * 1e-3,
                    kind: MeasurementKind::Depth(z),
                };
                want.push(m);
                without.push(m);
                if k % 5 != 2 {
                    continue;
                }
                let buoy = (k as usize / 5) % 2;
                let (lat, lon) = beacons[buoy];
                let b = origin.ned_from_e7(lat, lon, origin.alt);
                let range_mm = ((b - Vector3::new(0.0, 0.0, z)).norm() * 1e3).round() as u32;
                let time_usec = ms as u64 * 1000 + 500;
                let range = range_mm as f64 * 1e-3;
                let stamp = time_usec as f64 * 1e-6;
                let (t, emitted) = match ranging {
                    RangingTime::Reception => (stamp, stamp - range / c),
                    _ => (stamp + range / c, stamp),
                };
                let ping = MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
                    time_usec,
                    beacon_id: buoy as u16 + 1,
                    range: range_mm,
                    lat,
                    lon,
                    alt: f32::NAN,
                    ..Default::default()
                });
                core.feed(compid::MODEM, &ping, start, &mut out);
                for (list, emitted) in [(&mut want, Some(emitted)), (&mut without, None)] {
                    list.push(Measurement {
                        t,
                        kind: MeasurementKind::SlantRange {
                            buoy,
                            range,
                            buoy_position: b,
                            emitted,
                        },
                    });
                }
            }
            assert_eq!(core.counters.fused as usize, want.len(), "{ranging:?}");
            assert_eq!(core.counters.rejected_decode, 0, "{ranging:?}");
            let run = |ms: &[Measurement]| {
                let mut n = Navigator::new(&nav, &State12::zeros(), ms[0].t);
                for m in ms {
                    n.push(m).expect("fused in process");
                }
                n.estimate().clone()
            };
            let got = core.estimate().expect("the navigator runs").clone();
            let bits = |e: &Estimate| {
                e.state
                    .iter()
                    .chain(e.covariance.iter())
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(got.t, run(&want).t, "{ranging:?}");
            assert_eq!(bits(&got), bits(&run(&want)), "{ranging:?}");
            assert_ne!(
                bits(&got),
                bits(&run(&without)),
                "{ranging:?}: emission ignored"
            );
        }
    }
}
