//! `auvnav-bridge simulate`: the paper mission's sensors (model::sim) sent as the MAVLink
//! messages a real AUV's sensors send, in real time or `--speed X` faster, so the whole chain
//! can run and be watched without a vehicle.
//!
//! Message choice mirrors [`crate::decode`]: attitude → ATTITUDE (rates NaN: MAVLink's "not in
//! this message"), gyro → HIGHRES_IMU (gyro flags only), IMU integrated velocity → ODOMETRY
//! child BODY_FRD (pose unknown: the first covariance entry NaN, as MAVLink defines), DVL →
//! VISION_POSITION_DELTA over the interval since the previous DVL sample, depth →
//! SCALED_PRESSURE2, slant range → RANGING_BEACON with the buoy's position, buoy fix →
//! GPS_RAW_INT from the buoy's system id, thruster codes → ACTUATOR_OUTPUT_STATUS. Stamps are
//! the simulation time (one time base: run the bridge with `timing.clock = "source"`, which
//! `--bridge-config` writes).

use std::io::Write;
use std::time::{Duration, Instant};

use auvnav_mavlink_dialect::auvnav::*;
use auvnav_model::nav::NavConfig;
use auvnav_model::scenario::Scenario;
use auvnav_model::sim::Simulation;
use auvnav_model::stepper::Stepper;
use auvnav_model::{Measurement, MeasurementKind};
use mavlink_core::MavHeader;

use crate::config::{ClockMode, Config, RangingTime};
use crate::decode::Decoder;
use crate::geo::Origin;

/// Turns measurements into (sender, message) pairs; keeps the DVL interval state.
#[derive(Debug, Clone)]
pub struct Emulator {
    cfg: Config,
    origin: Origin,
    last_dvl: Option<f64>,
}

fn us(t: f64) -> u64 {
    (t.max(0.0) * 1e6).round() as u64
}

fn ms(t: f64) -> u32 {
    (t.max(0.0) * 1e3).round() as u32
}

impl Emulator {
    /// An emulator sending with the ids of `cfg` (the bridge's expectations).
    pub fn new(cfg: Config) -> Self {
        let origin = Origin::from_deg(cfg.origin.lat_deg, cfg.origin.lon_deg, cfg.origin.alt_m);
        Emulator {
            cfg,
            origin,
            last_dvl: None,
        }
    }

    fn hdr(s: &crate::config::Source, default_comp: u8) -> MavHeader {
        MavHeader {
            system_id: s.sysid.unwrap_or(1) as u32,
            component_id: s.compid.unwrap_or(default_comp),
            sequence: 0,
        }
    }

    /// The MAVLink message a sensor would send for `m` (None: nothing carries it).
    pub fn message(&mut self, m: &Measurement) -> Option<(MavHeader, MavMessage)> {
        let s = &self.cfg.sources;
        let f = |v: f64| v as f32;
        Some(match m.kind {
            MeasurementKind::Attitude(a) => (
                Self::hdr(&s.attitude, crate::config::compid::AHRS),
                MavMessage::ATTITUDE(ATTITUDE_DATA {
                    time_boot_ms: ms(m.t),
                    roll: f(a.x),
                    pitch: f(a.y),
                    yaw: f(a.z),
                    rollspeed: f32::NAN,
                    pitchspeed: f32::NAN,
                    yawspeed: f32::NAN,
                }),
            ),
            MeasurementKind::AngularRate(r) => (
                Self::hdr(&s.imu, crate::config::compid::IMU),
                MavMessage::HIGHRES_IMU(HIGHRES_IMU_DATA {
                    time_usec: us(m.t),
                    xgyro: f(r.x),
                    ygyro: f(r.y),
                    zgyro: f(r.z),
                    fields_updated: HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_XGYRO
                        | HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_YGYRO
                        | HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_ZGYRO,
                    ..Default::default()
                }),
            ),
            MeasurementKind::ImuVelocity(v) => {
                let mut pc = [0.0f32; 21];
                pc[0] = f32::NAN;
                (
                    Self::hdr(&s.imu, crate::config::compid::IMU),
                    MavMessage::ODOMETRY(ODOMETRY_DATA {
                        time_usec: us(m.t),
                        frame_id: MavFrame::MAV_FRAME_LOCAL_FRD,
                        child_frame_id: MavFrame::MAV_FRAME_BODY_FRD,
                        q: [1.0, 0.0, 0.0, 0.0],
                        vx: f(v.x),
                        vy: f(v.y),
                        vz: f(v.z),
                        pose_covariance: pc,
                        velocity_covariance: pc,
                        estimator_type: MavEstimatorType::MAV_ESTIMATOR_TYPE_NAIVE,
                        ..Default::default()
                    }),
                )
            }
            MeasurementKind::Dvl { u, v, w } => {
                let dt = match self.last_dvl {
                    Some(p) if m.t > p => m.t - p,
                    _ => 0.1,
                };
                self.last_dvl = Some(m.t);
                let dt_us = us(dt).max(1);
                let dts = dt_us as f64 * 1e-6;
                (
                    Self::hdr(&s.dvl, crate::config::compid::DVL),
                    MavMessage::VISION_POSITION_DELTA(VISION_POSITION_DELTA_DATA {
                        time_usec: us(m.t),
                        time_delta_usec: dt_us,
                        angle_delta: [0.0; 3],
                        position_delta: [
                            f(u * dts),
                            f(v * dts),
                            w.map_or(f32::NAN, |w| f(w * dts)),
                        ],
                        confidence: 100.0,
                    }),
                )
            }
            MeasurementKind::Depth(z) => (
                Self::hdr(&s.depth, crate::config::compid::DEPTH),
                MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
                    time_boot_ms: ms(m.t),
                    press_abs: f(Decoder::hpa_from_depth(&self.cfg.water, z)),
                    press_diff: 0.0,
                    temperature: 1500,
                    temperature_press_diff: 0,
                }),
            ),
            MeasurementKind::SlantRange {
                buoy,
                range,
                buoy_position,
                emitted,
            } => {
                let b = self.cfg.buoys.get(buoy)?;
                let (lat, lon, _) = self.origin.e7_from_ned(&buoy_position);
                // A time-of-flight ping is stamped as the bridge is told to read it; an
                // instantaneous range at its epoch.
                let stamp = match (s.ranging_time, emitted) {
                    (RangingTime::Emission, Some(e)) => e,
                    _ => m.t,
                };
                (
                    Self::hdr(&s.ranging, crate::config::compid::MODEM),
                    MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
                        time_usec: us(stamp),
                        beacon_id: b.beacon_id,
                        range: (range.max(0.0) * 1000.0).round() as u32,
                        lat,
                        lon,
                        alt: f(self.origin.alt - buoy_position.z),
                        alt_type: RangingBeaconAltType::RANGING_BEACON_ALT_TYPE_WGS84,
                        hacc_est: u32::MAX,
                        vacc_est: u32::MAX,
                        range_accuracy: u32::MAX,
                        ..Default::default()
                    }),
                )
            }
            MeasurementKind::BuoyFix { buoy, position } => {
                let b = self.cfg.buoys.get(buoy)?;
                let (lat, lon, alt) = self.origin.e7_from_ned(&position);
                (
                    MavHeader {
                        system_id: b.sysid as u32,
                        component_id: b.compid.unwrap_or(crate::config::compid::GPS),
                        sequence: 0,
                    },
                    MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
                        time_usec: us(m.t),
                        lat,
                        lon,
                        alt,
                        eph: 100,
                        epv: 150,
                        vel: u16::MAX,
                        cog: u16::MAX,
                        fix_type: GpsFixType::GPS_FIX_TYPE_3D_FIX,
                        satellites_visible: 12,
                        ..Default::default()
                    }),
                )
            }
            MeasurementKind::ThrusterCodes(c) => {
                let mut a = [0.0f32; 32];
                for (ai, ci) in a.iter_mut().zip(c.iter()) {
                    *ai = f(ci / 128.0);
                }
                (
                    Self::hdr(&s.thrusters, crate::config::compid::AUTOPILOT),
                    MavMessage::ACTUATOR_OUTPUT_STATUS(ACTUATOR_OUTPUT_STATUS_DATA {
                        time_usec: us(m.t),
                        active: 0x3F,
                        actuator: a,
                    }),
                )
            }
        })
    }
}

/// The bridge configuration that matches a simulation: same ids and buoys, the source clock,
/// the scenario's filter tuning and its initial state as x̂0, and its ranges read as they
/// were made (see [`ranging_for`]).
pub fn bridge_config(base: &Config, scenario: &Scenario, sim: &Simulation) -> Config {
    let mut c = ranging_for(base, scenario);
    c.timing.clock = ClockMode::Source;
    // The filter tuned from the scenario's sensor models, as the demo and the Monte Carlo tests run it.
    c.filter = auvnav_model::nav::NavConfig::tuned_for(scenario);
    c.initial_state = Some(sim.truth().vehicle.iter().copied().collect());
    let n = sim.truth().buoys.len();
    c.buoys = (0..n)
        .map(|i| crate::config::BuoyConfig {
            beacon_id: i as u16 + 1,
            sysid: 101 + i as u8,
            compid: None,
        })
        .collect();
    c
}

/// `base` with the scenario's range timing: its nominal sound speed, and for a scenario
/// without `time_of_flight` the instantaneous reading (its ranges are geometry at their
/// epoch, there is no emission to recover). A time-of-flight scenario keeps the base's
/// `ranging_time` (reception unless told otherwise), which is also how `simulate` stamps
/// (`instantaneous` there reads time-of-flight pings as if they had none: the cost of
/// ignoring the flight).
pub fn ranging_for(base: &Config, scenario: &Scenario) -> Config {
    let mut c = base.clone();
    let range = &scenario.sensors.range;
    c.water.sound_speed = range.sound_speed;
    if !range.time_of_flight {
        c.sources.ranging_time = RangingTime::Instantaneous;
    }
    c
}

/// Options of the `simulate` subcommand.
#[derive(Debug, Clone)]
pub struct SimOptions {
    /// Time acceleration (1 = real time; 0 = as fast as possible).
    pub speed: f64,
    /// Seed of the run.
    pub seed: u64,
    /// Simulated seconds to run (None: the scenario's duration).
    pub duration: Option<f64>,
    /// Write the true state here as CSV (t, x … r) every 0.1 s.
    pub truth_csv: Option<std::path::PathBuf>,
    /// Write the matching bridge configuration here.
    pub bridge_config: Option<std::path::PathBuf>,
    /// Also run the navigator in-process on the same measurements and write its estimate
    /// (t, x … r) here every 0.1 s: the reference the bridge's accuracy is compared with.
    pub nav_csv: Option<std::path::PathBuf>,
    /// Send nothing during [start, start + length) s of simulated time (a sensor source that
    /// goes silent); the mission and the in-process reference go on.
    pub blackout: Option<(f64, f64)>,
}

/// Why `simulate` stopped.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// The matching bridge configuration could not be written as TOML.
    #[error("bridge config: {0}")]
    BridgeConfig(#[from] toml::ser::Error),
    /// An output file (`--truth`, `--nav-csv`, `--bridge-config`) could not be written.
    #[error("{}: {source}", path.display())]
    File {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Runs the mission, handing every framed message to `send`. Stops early when `stop` is set.
pub fn run(
    scenario: &Scenario,
    opts: &SimOptions,
    cfg: &Config,
    stop: &std::sync::atomic::AtomicBool,
    send: &mut dyn FnMut(&[u8]),
) -> Result<u64, SimulateError> {
    let file_error = |path: &std::path::Path| {
        let path = path.to_path_buf();
        move |source| SimulateError::File { path, source }
    };
    // The scenario's geodetic origin is the one the messages are encoded about.
    let mut cfg = ranging_for(cfg, scenario);
    cfg.origin.lat_deg = scenario.origin.lat_deg;
    cfg.origin.lon_deg = scenario.origin.lon_deg;
    cfg.origin.given = true;
    let cfg = &cfg;
    // The mission stepper every mission runs through; its navigator (the scenario's vehicle
    // and filter, from the true x0 the bridge configuration hands the bridge) is the
    // in-process reference of `--nav-csv`.
    let x0 = scenario.initial_state();
    let mut stepper = Stepper::new(scenario, opts.seed, &NavConfig::tuned_for(scenario), &x0);
    if let Some(p) = &opts.bridge_config {
        let bc = bridge_config(cfg, scenario, stepper.simulation());
        let text = toml::to_string(&bc)?;
        std::fs::write(p, text).map_err(file_error(p))?;
    }
    type Csv<'a> = Option<(std::io::BufWriter<std::fs::File>, &'a std::path::Path)>;
    fn csv(p: Option<&std::path::Path>) -> Result<Csv<'_>, SimulateError> {
        let Some(p) = p else { return Ok(None) };
        let err = |source| SimulateError::File {
            path: p.to_path_buf(),
            source,
        };
        let mut f = std::io::BufWriter::new(std::fs::File::create(p).map_err(err)?);
        writeln!(f, "t,x,y,z,phi,theta,psi,u,v,w,p,q,r").map_err(err)?;
        Ok(Some((f, p)))
    }
    let mut truth = csv(opts.truth_csv.as_deref())?;
    let mut nav = csv(opts.nav_csv.as_deref())?;
    let mut emu = Emulator::new(cfg.clone());
    let end = opts
        .duration
        .unwrap_or(scenario.duration)
        .min(scenario.duration);
    let step = 0.1;
    let wall0 = Instant::now();
    let mut seqs: std::collections::HashMap<(u32, u8), u8> = std::collections::HashMap::new();
    let mut frame = [0u8; crate::framing::MAX_FRAME];
    let mut sent = 0u64;
    let mut k = 0u64;
    loop {
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            break;
        }
        let until = ((k + 1) as f64 * step).min(end);
        // The reference sees what the bridge is sent: nothing in a blackout.
        let blackout =
            |m: &Measurement| opts.blackout.is_some_and(|(a, l)| m.t >= a && m.t < a + l);
        // Rejections are the navigator's business; the reference just goes on.
        stepper.step_to(until, |m| !blackout(m), |_, _| {});
        for m in stepper.measurements() {
            // Each message leaves at its own sample time (scaled), as a real sensor's would:
            // no bursts, so a wall-clock receiver sees only transport jitter.
            if opts.speed > 0.0 {
                let due = wall0 + Duration::from_secs_f64(m.t.max(0.0) / opts.speed);
                let now = Instant::now();
                if due > now {
                    std::thread::sleep(due - now);
                }
            }
            if blackout(m) {
                continue;
            }
            if let Some((mut h, msg)) = emu.message(m) {
                let s = seqs.entry((h.system_id, h.component_id)).or_insert(0);
                h.sequence = *s;
                *s = s.wrapping_add(1);
                let n = crate::framing::encode_v2(h, &msg, None, &mut frame);
                // One datagram per frame on UDP; on streams, frames are concatenated.
                send(&frame[..n]);
                sent += 1;
            }
        }
        if let Some((f, p)) = nav.as_mut() {
            // predicted to the step end
            let e = stepper.estimate();
            let mut line = format!("{:.6}", e.t);
            for v in e.state.iter() {
                line.push_str(&format!(",{v:.9}"));
            }
            writeln!(f, "{line}").map_err(file_error(p))?;
        }
        if let Some((f, p)) = truth.as_mut() {
            let tr = stepper.truth();
            let mut line = format!("{:.6}", tr.t);
            for v in tr.vehicle.iter() {
                line.push_str(&format!(",{v:.9}"));
            }
            writeln!(f, "{line}").map_err(file_error(p))?;
        }
        k += 1;
        if until >= end || stepper.finished() {
            break;
        }
        if opts.speed > 0.0 {
            let due = wall0 + Duration::from_secs_f64(until / opts.speed);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
    }
    for (mut f, p) in truth.into_iter().chain(nav) {
        f.flush().map_err(file_error(p))?;
    }
    Ok(sent)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decode::Outcome;
    use nalgebra::Vector3;

    /// An output file that cannot be created stops the run with a typed error naming it;
    /// the CSVs it writes hold one row per 0.1 s.
    #[test]
    fn run_names_the_file_it_cannot_write_and_writes_the_csvs() {
        let stop = std::sync::atomic::AtomicBool::new(false);
        let dir = std::env::temp_dir().join(format!("auvnav-simulate-{}", std::process::id()));
        let opts = SimOptions {
            speed: 0.0,
            seed: 1,
            duration: Some(1.0),
            truth_csv: Some(dir.join("missing-dir/truth.csv")),
            bridge_config: None,
            nav_csv: None,
            blackout: None,
        };
        let sc = Scenario::paper();
        let e = run(&sc, &opts, &Config::default(), &stop, &mut |_| {}).unwrap_err();
        assert!(
            matches!(&e, SimulateError::File { path, .. } if path.ends_with("missing-dir/truth.csv")),
            "{e:?}"
        );
        std::fs::create_dir_all(&dir).unwrap();
        let opts = SimOptions {
            truth_csv: Some(dir.join("truth.csv")),
            nav_csv: Some(dir.join("nav.csv")),
            ..opts
        };
        let mut frames = 0;
        let sent = run(&sc, &opts, &Config::default(), &stop, &mut |_| frames += 1).unwrap();
        assert_eq!(sent, frames);
        for f in ["truth.csv", "nav.csv"] {
            let text = std::fs::read_to_string(dir.join(f)).unwrap();
            assert_eq!(text.lines().count(), 1 + 10, "{f}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Every simulated measurement survives emulation + framing + decoding with its value.
    #[test]
    fn emulated_messages_decode_back_to_the_measurements() {
        let cfg = Config::default();
        let mut emu = Emulator::new(cfg.clone());
        let origin = Origin::from_deg(44.58, 33.46, 0.0);
        let mut dec = Decoder::new(cfg.sources.clone(), cfg.buoys.clone(), origin, cfg.water);
        let ms = [
            Measurement {
                t: 1.0,
                kind: MeasurementKind::Attitude(Vector3::new(0.01, -0.02, 1.5)),
            },
            Measurement {
                t: 1.0,
                kind: MeasurementKind::AngularRate(Vector3::new(0.001, 0.002, -0.003)),
            },
            Measurement {
                t: 1.0,
                kind: MeasurementKind::ImuVelocity(Vector3::new(1.0, 0.1, -0.05)),
            },
            Measurement {
                t: 1.0,
                kind: MeasurementKind::Dvl {
                    u: 1.01,
                    v: 0.09,
                    w: Some(-0.04),
                },
            },
            Measurement {
                t: 1.2,
                kind: MeasurementKind::Dvl {
                    u: 1.02,
                    v: 0.08,
                    w: None,
                },
            },
            Measurement {
                t: 1.0,
                kind: MeasurementKind::Depth(5.25),
            },
            Measurement {
                t: 1.0,
                kind: MeasurementKind::SlantRange {
                    buoy: 1,
                    range: 123.456,
                    buoy_position: Vector3::new(50.0, -20.0, 0.0),
                    emitted: None,
                },
            },
            Measurement {
                t: 1.0,
                kind: MeasurementKind::BuoyFix {
                    buoy: 0,
                    position: Vector3::new(-10.0, 30.0, 0.0),
                },
            },
            Measurement {
                t: 1.0,
                kind: MeasurementKind::ThrusterCodes([10.0, -20.0, 30.0, 0.0, 64.0, -128.0]),
            },
        ];
        for m in ms {
            let (h, msg) = emu.message(&m).unwrap();
            let mut buf = [0u8; crate::framing::MAX_FRAME];
            let n = crate::framing::encode_v2(h, &msg, None, &mut buf);
            let mut p = crate::framing::FrameParser::new();
            let mut frames = Vec::new();
            p.push_datagram(&buf[..n], None, &mut |f| frames.push(f));
            assert_eq!(frames.len(), 1, "{m:?}");
            let Outcome::Data(d) = dec.decode(&frames[0].header, &frames[0].msg, &Vector3::zeros())
            else {
                panic!("{m:?} did not decode")
            };
            assert!((d.stamp.secs - m.t).abs() < 1e-6);
            let got = d.kinds[0].unwrap();
            assert_eq!(got.channel(), m.kind.channel());
            let close =
                |a: f64, b: f64, tol: f64| assert!((a - b).abs() <= tol, "{m:?}: {a} vs {b}");
            match (got, m.kind) {
                (MeasurementKind::Attitude(a), MeasurementKind::Attitude(b))
                | (MeasurementKind::AngularRate(a), MeasurementKind::AngularRate(b))
                | (MeasurementKind::ImuVelocity(a), MeasurementKind::ImuVelocity(b)) => {
                    close((a - b).norm(), 0.0, 1e-6)
                }
                (
                    MeasurementKind::Dvl { u, v, w },
                    MeasurementKind::Dvl {
                        u: u2,
                        v: v2,
                        w: w2,
                    },
                ) => {
                    close(u, u2, 1e-6);
                    close(v, v2, 1e-6);
                    assert_eq!(w.is_some(), w2.is_some());
                    if let (Some(a), Some(b)) = (w, w2) {
                        close(a, b, 1e-6)
                    }
                }
                (MeasurementKind::Depth(a), MeasurementKind::Depth(b)) => close(a, b, 1e-3),
                (
                    MeasurementKind::SlantRange {
                        buoy,
                        range,
                        buoy_position,
                        ..
                    },
                    MeasurementKind::SlantRange {
                        buoy: b2,
                        range: r2,
                        buoy_position: p2,
                        emitted: None,
                    },
                ) => {
                    assert_eq!(buoy, b2);
                    close(range, r2, 5e-4);
                    close((buoy_position - p2).norm(), 0.0, 0.01);
                }
                (
                    MeasurementKind::BuoyFix { buoy, position },
                    MeasurementKind::BuoyFix {
                        buoy: b2,
                        position: p2,
                    },
                ) => {
                    assert_eq!(buoy, b2);
                    close((position - p2).norm(), 0.0, 0.01);
                }
                (MeasurementKind::ThrusterCodes(a), MeasurementKind::ThrusterCodes(b)) => {
                    for i in 0..6 {
                        close(a[i], b[i], 1e-4)
                    }
                }
                other => panic!("{other:?}"),
            }
        }
    }
}

#[cfg(test)]
mod mission_tests {
    use super::*;
    use crate::bridge::{Core, Estimator, LogLevel};
    use crate::framing::{encode_v2, FrameParser, MAX_FRAME};
    use auvnav_model::nav::Estimate;

    struct Recorder {
        got: Vec<Measurement>,
        est: Estimate,
    }

    impl Estimator for Recorder {
        fn push(
            &mut self,
            m: &Measurement,
        ) -> Result<Option<crate::bridge::Innovation>, crate::bridge::PushError> {
            self.est.t = m.t;
            self.got.push(*m);
            Ok(None)
        }
        fn estimate(&self) -> &Estimate {
            &self.est
        }
    }

    /// 60 s of the paper mission through emulation, framing, parsing, decoding, the source
    /// clock and the core: the navigator receives every simulated measurement, in order, with
    /// its time and value up to MAVLink's quantisation.
    #[test]
    fn the_paper_mission_reaches_the_navigator_intact() {
        let got = through_the_bridge(&Scenario::paper(), RangingTime::Reception);
        // No time of flight in the paper's ranges: read as instantaneous, whatever the base.
        assert!(got.iter().all(|(a, _)| emitted(a).is_none()));
    }

    /// A time-of-flight mission (paper-disturbed: one-way travel time, 1 cm range noise)
    /// through the same chain, `time_usec` stamping the reception and then the emission: the
    /// navigator gets the reception as `t` and the emission as `emitted` either way, the
    /// emission within the range error over c (≈ 7 µs here) of the simulator's.
    #[test]
    fn time_of_flight_pings_reach_the_navigator_with_both_times() {
        let scenario = Scenario::paper_disturbed();
        assert!(scenario.sensors.range.time_of_flight);
        for ranging in [RangingTime::Reception, RangingTime::Emission] {
            let got = through_the_bridge(&scenario, ranging);
            let mut ranges = 0;
            for (a, b) in &got {
                let (Some(ea), Some(eb)) = (emitted(a), emitted(b)) else {
                    assert!(emitted(b).is_none(), "{ranging:?}: {b:?} came out as {a:?}");
                    continue;
                };
                ranges += 1;
                assert!(
                    (ea - eb).abs() <= 1e-4,
                    "{ranging:?}: {b:?} came out as {a:?}"
                );
                assert!(ea < a.t, "{ranging:?}: {a:?}");
            }
            assert!(ranges > 50, "{ranging:?}: {ranges} ranges");
        }
    }

    fn emitted(m: &Measurement) -> Option<f64> {
        match m.kind {
            MeasurementKind::SlantRange { emitted, .. } => emitted,
            _ => None,
        }
    }

    /// 60 s of `scenario` through emulation, framing, parsing, decoding, the source clock and
    /// the core, with the bridge configuration `simulate --bridge-config` writes (RANGING_BEACON
    /// read as `ranging`, for a time-of-flight scenario): (received, sent) pairs, after
    /// checking every measurement arrived in order with its time and values up to MAVLink's
    /// quantisation.
    fn through_the_bridge(
        scenario: &Scenario,
        ranging: RangingTime,
    ) -> Vec<(Measurement, Measurement)> {
        let mut sim = Simulation::new(scenario, 42);
        let mut base = Config::default();
        base.sources.ranging_time = ranging;
        let cfg = bridge_config(&base, scenario, &sim);
        let mut emu = Emulator::new(cfg.clone());
        let start = std::time::Instant::now();
        let mut core = Core::new(
            cfg,
            Box::new(|t0| Recorder {
                got: Vec::new(),
                est: Estimate {
                    t: t0,
                    state: auvnav_model::State12::zeros(),
                    covariance: auvnav_model::Cov12::identity().into(),
                    health: Default::default(),
                    biases: Default::default(),
                },
            }),
            start,
            LogLevel::Error,
            None,
        );
        let mut sent = Vec::new();
        let mut frame = [0u8; MAX_FRAME];
        let mut parser = FrameParser::new();
        let mut out = Vec::new();
        let mut k = 0;
        while k < 600 {
            k += 1;
            let mut ms = Vec::new();
            sim.advance(k as f64 * 0.1, &mut ms);
            for m in ms {
                if let Some((h, msg)) = emu.message(&m) {
                    sent.push(m);
                    let n = encode_v2(h, &msg, None, &mut frame);
                    parser.push(&frame[..n], None, &mut |f| {
                        core.on_frame(true, &f.header, &f.msg, start, &mut out)
                    });
                }
            }
        }
        assert!(sent.len() > 10_000, "{}", sent.len());
        assert_eq!(core.counters.rejected_decode + core.counters.duplicates, 0);
        assert_eq!(core.counters.fused as usize, sent.len());
        let rec = core.take_estimator().expect("navigator started");
        assert_eq!(rec.got.len(), sent.len());
        for (a, b) in rec.got.iter().zip(&sent) {
            assert_eq!(a.kind.channel(), b.kind.channel());
            assert!((a.t - b.t).abs() <= 5e-4, "{} vs {}", a.t, b.t);
            let tol = match b.kind {
                MeasurementKind::SlantRange { .. } | MeasurementKind::BuoyFix { .. } => 0.02,
                MeasurementKind::Depth(_) => 2e-3,
                _ => 1e-4,
            };
            let (va, vb) = (values(&a.kind), values(&b.kind));
            for (x, y) in va.iter().zip(&vb) {
                assert!(
                    (x - y).abs() <= tol * (1.0 + y.abs()),
                    "{b:?} came out as {a:?}"
                );
            }
        }
        rec.got.into_iter().zip(sent).collect()
    }

    fn values(k: &MeasurementKind) -> Vec<f64> {
        match *k {
            MeasurementKind::ImuVelocity(v)
            | MeasurementKind::Attitude(v)
            | MeasurementKind::AngularRate(v) => v.iter().copied().collect(),
            MeasurementKind::Dvl { u, v, w } => vec![u, v, w.unwrap_or(0.0)],
            MeasurementKind::Depth(z) => vec![z],
            MeasurementKind::SlantRange {
                range,
                buoy_position,
                ..
            } => {
                vec![range, buoy_position.x, buoy_position.y, buoy_position.z]
            }
            MeasurementKind::BuoyFix { position, .. } => position.iter().copied().collect(),
            MeasurementKind::ThrusterCodes(c) => c.to_vec(),
        }
    }
}
