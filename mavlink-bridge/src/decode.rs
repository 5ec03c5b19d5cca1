//! MAVLink sensor messages → [`MeasurementKind`]s, with unit conversions (degE7, mm, hPa,
//! mrad/s, PWM) and the geodetic origin → NED. No clock here: the stamp is returned in the
//! sender's seconds and [`crate::clock`] maps it.
//!
//! How the model's channels are fed (section 2.5 of the paper):
//! - attitude, eq. (25): ATTITUDE or ATTITUDE_QUATERNION angles (ZYX Euler, as the model);
//! - angular rate: the rates of ATTITUDE / ATTITUDE_QUATERNION, or the gyros of HIGHRES_IMU
//!   (when its `fields_updated` flags the three gyros) and SCALED_IMU (mrad/s). Three NaN
//!   rates in an ATTITUDE message mean "no rates in this message" (senders with a separate
//!   gyro stream); one or two NaN are a fault and rejected;
//! - IMU velocity, eq. (24): the model's IMU channel is an *integrated* body velocity, what an
//!   INS reports, not raw specific force. It arrives as ODOMETRY from the IMU source with
//!   child frame BODY_FRD (vx, vy, vz). HIGHRES_IMU accelerations are not integrated here:
//!   the filter has no accelerometer channel, and an open-loop integration in the bridge
//!   would drift without bound (a departure the paper does not face: its IMU is simulated);
//! - DVL, eq. (27): VISION_POSITION_DELTA (body-frame displacement / time_delta) or
//!   VISION_SPEED_ESTIMATE (NED by MAVLink's definition, rotated into the body by the current
//!   attitude estimate; `sources.dvl_speed_frame = "body"` for drivers that send body speeds);
//!   a NaN third component means a DVL without the heave beam;
//! - depth, eq. (26): SCALED_PRESSURE2 absolute pressure, depth = (p − p_surface)/(ρ g);
//! - slant range: RANGING_BEACON (mm), the buoy's position from the message (degE7; the
//!   altitude above MSL, or above the WGS-84 ellipsoid as `alt_type` says, converted with
//!   `origin.geoid_height_m`), or, when the message has none (INT32_MAX), the buoy's latest
//!   own fix;
//! - buoy fixes: GPS_RAW_INT (3D fix or better) or GLOBAL_POSITION_INT from each buoy's
//!   system id; a fix at latitude = longitude = 0 is "no fix" and refused;
//! - thruster codes ū, eq. (9): ACTUATOR_OUTPUT_STATUS (`actuator[i]` = code/128) or
//!   SERVO_OUTPUT_RAW (code = (PWM − 1500)/400 · 128).
//!
//! Frames carrying the bridge's own system and component ids are never taken as input (a
//! router that echoes the bridge's output back, a source whose compid is left out).

use auvnav_mavlink_dialect::auvnav::*;
use auvnav_model::MeasurementKind;
use mavlink_core::{MavHeader, Message, MessageData};
use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};

use crate::clock::{ms, usec, usec32, Stamp, StreamKey};
use crate::config::{BuoyConfig, Config, RangingTime, Source, Sources, SpeedFrame, WaterConfig};
use crate::geo::Origin;

/// Why a sensor message was refused; names the message and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// NaN or infinite field.
    #[error("{msg}: non-finite {field}")]
    NonFinite {
        /// Message name.
        msg: &'static str,
        /// Field.
        field: &'static str,
    },
    /// A RANGING_BEACON from a beacon id not configured.
    #[error("RANGING_BEACON: unknown beacon id {id}")]
    UnknownBeacon {
        /// Beacon id.
        id: u16,
    },
    /// A range marked invalid or zero.
    #[error("RANGING_BEACON: invalid range {range_mm} mm from beacon {id}")]
    InvalidRange {
        /// Beacon id.
        id: u16,
        /// Range field.
        range_mm: u32,
    },
    /// No position in the message and no fix from the buoy yet.
    #[error("RANGING_BEACON: beacon {id} has no position yet")]
    NoBeaconPosition {
        /// Beacon id.
        id: u16,
    },
    /// Pressure below the surface pressure by more than the tolerance.
    #[error("SCALED_PRESSURE2: depth {depth:.2} m is above the surface")]
    AboveSurface {
        /// Computed depth, m.
        depth: f64,
    },
    /// Quaternion far from unit norm.
    #[error("ATTITUDE_QUATERNION: norm {norm:.3} is not 1")]
    BadQuaternion {
        /// Its norm.
        norm: f64,
    },
    /// A frame the bridge does not handle.
    #[error("{msg}: unsupported frame {frame}")]
    Frame {
        /// Message.
        msg: &'static str,
        /// Frame as a number.
        frame: u8,
    },
    /// Zero or absurd time interval.
    #[error("VISION_POSITION_DELTA: time_delta_usec = {0}")]
    BadDelta(u64),
    /// A GPS fix without a position: fix type below 3D, or latitude = longitude = 0.
    #[error("{msg}: buoy {buoy} has no fix (fix type {fix}, lat/lon {lat_e7}/{lon_e7})")]
    NoFix {
        /// Message.
        msg: &'static str,
        /// Buoy index.
        buoy: usize,
        /// Fix type (3 for GLOBAL_POSITION_INT, which has none).
        fix: u8,
        /// Latitude, degE7.
        lat_e7: i32,
        /// Longitude, degE7.
        lon_e7: i32,
    },
    /// A sensor message carrying the bridge's own ids (its own output coming back).
    #[error("{msg} from our own ids {sysid}/{compid}")]
    OwnIds {
        /// Message.
        msg: &'static str,
        /// System id.
        sysid: u8,
        /// Component id.
        compid: u8,
    },
}

/// Input rejections counted by reason (decoder and clock); the navigator counts its own in
/// `Health::rejected_by_reason`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rejections {
    /// NaN or infinite fields.
    pub non_finite: u64,
    /// RANGING_BEACON from an unconfigured beacon id.
    pub unknown_beacon: u64,
    /// Zero or invalid ranges.
    pub invalid_range: u64,
    /// A range without a beacon position.
    pub no_beacon_position: u64,
    /// Depths above the surface.
    pub above_surface: u64,
    /// Quaternions far from unit norm.
    pub bad_quaternion: u64,
    /// Unsupported frames.
    pub bad_frame: u64,
    /// Bad VISION_POSITION_DELTA intervals.
    pub bad_delta: u64,
    /// Buoy fixes without a fix.
    pub no_fix: u64,
    /// Sensor messages from the bridge's own ids.
    pub own_ids: u64,
    /// Stamps too far ahead of the arrival-mapped time (unconfirmed jumps).
    pub stamp_ahead: u64,
    /// Stamps in the past of their stream (and unconfirmed reboots).
    pub stamp_past: u64,
    /// Non-finite stamps.
    pub stamp_non_finite: u64,
    /// Measurements older than the filter time by more than `late_tolerance_s`.
    pub late: u64,
    /// Measurements that would make the navigator predict further than `max_predict_s`.
    pub predict_too_far: u64,
}

impl Rejections {
    /// Counts one decoder rejection.
    pub fn count(&mut self, e: &DecodeError) {
        let c = match e {
            DecodeError::NonFinite { .. } => &mut self.non_finite,
            DecodeError::UnknownBeacon { .. } => &mut self.unknown_beacon,
            DecodeError::InvalidRange { .. } => &mut self.invalid_range,
            DecodeError::NoBeaconPosition { .. } => &mut self.no_beacon_position,
            DecodeError::AboveSurface { .. } => &mut self.above_surface,
            DecodeError::BadQuaternion { .. } => &mut self.bad_quaternion,
            DecodeError::Frame { .. } => &mut self.bad_frame,
            DecodeError::BadDelta(_) => &mut self.bad_delta,
            DecodeError::NoFix { .. } => &mut self.no_fix,
            DecodeError::OwnIds { .. } => &mut self.own_ids,
        };
        *c += 1;
    }

    /// Counts one clock rejection (duplicates are not rejections: counted apart).
    pub fn count_clock(&mut self, e: &crate::clock::ClockError) {
        use crate::clock::ClockError;
        match e {
            ClockError::Ahead { .. } => self.stamp_ahead += 1,
            ClockError::Past { .. } => self.stamp_past += 1,
            ClockError::NonFinite => self.stamp_non_finite += 1,
            ClockError::Duplicate { .. } => {}
        }
    }
}

impl Rejections {
    /// Every reason with its count, in declaration order.
    pub fn by_reason(&self) -> [(&'static str, u64); 15] {
        [
            ("non_finite", self.non_finite),
            ("unknown_beacon", self.unknown_beacon),
            ("invalid_range", self.invalid_range),
            ("no_beacon_position", self.no_beacon_position),
            ("above_surface", self.above_surface),
            ("bad_quaternion", self.bad_quaternion),
            ("bad_frame", self.bad_frame),
            ("bad_delta", self.bad_delta),
            ("no_fix", self.no_fix),
            ("own_ids", self.own_ids),
            ("stamp_ahead", self.stamp_ahead),
            ("stamp_past", self.stamp_past),
            ("stamp_non_finite", self.stamp_non_finite),
            ("late", self.late),
            ("predict_too_far", self.predict_too_far),
        ]
    }
}

impl std::ops::AddAssign for Rejections {
    fn add_assign(&mut self, o: Self) {
        self.non_finite += o.non_finite;
        self.unknown_beacon += o.unknown_beacon;
        self.invalid_range += o.invalid_range;
        self.no_beacon_position += o.no_beacon_position;
        self.above_surface += o.above_surface;
        self.bad_quaternion += o.bad_quaternion;
        self.bad_frame += o.bad_frame;
        self.bad_delta += o.bad_delta;
        self.no_fix += o.no_fix;
        self.own_ids += o.own_ids;
        self.stamp_ahead += o.stamp_ahead;
        self.stamp_past += o.stamp_past;
        self.stamp_non_finite += o.stamp_non_finite;
        self.late += o.late;
        self.predict_too_far += o.predict_too_far;
    }
}

/// Message ids of the sensor messages the decoder reads (the generated constants).
pub const SENSOR_IDS: [u32; 13] = [
    ATTITUDE_DATA::ID,
    ATTITUDE_QUATERNION_DATA::ID,
    HIGHRES_IMU_DATA::ID,
    SCALED_IMU_DATA::ID,
    ODOMETRY_DATA::ID,
    VISION_POSITION_DELTA_DATA::ID,
    VISION_SPEED_ESTIMATE_DATA::ID,
    SCALED_PRESSURE2_DATA::ID,
    RANGING_BEACON_DATA::ID,
    GPS_RAW_INT_DATA::ID,
    GLOBAL_POSITION_INT_DATA::ID,
    ACTUATOR_OUTPUT_STATUS_DATA::ID,
    SERVO_OUTPUT_RAW_DATA::ID,
];

/// Up to two measurements from one message (ATTITUDE carries attitude and rates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decoded {
    /// The stream the stamp belongs to.
    pub key: StreamKey,
    /// Sender's time.
    pub stamp: Stamp,
    /// The measurements.
    pub kinds: [Option<MeasurementKind>; 2],
}

/// What a message meant to the bridge.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Not a sensor message from a configured source.
    Ignored,
    /// Sensor data.
    Data(Decoded),
    /// SET_GPS_GLOBAL_ORIGIN.
    SetOrigin {
        /// degE7.
        lat: i32,
        /// degE7.
        lon: i32,
        /// mm.
        alt: i32,
    },
    /// A sensor message refused.
    Rejected(DecodeError),
}

/// Stateful decoder: the configuration and the buoys' latest fixes.
#[derive(Debug, Clone)]
pub struct Decoder {
    sources: Sources,
    buoys: Vec<BuoyConfig>,
    /// Local frame origin (replaced by SET_GPS_GLOBAL_ORIGIN).
    pub origin: Origin,
    water: WaterConfig,
    last_fix: Vec<Option<Vector3<f64>>>,
    own: Option<(u8, u8)>,
    geoid_height: f64,
}

fn finite(msg: &'static str, field: &'static str, v: &[f32]) -> Result<(), DecodeError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(DecodeError::NonFinite { msg, field })
    }
}

fn v3(a: f32, b: f32, c: f32) -> Vector3<f64> {
    Vector3::new(a as f64, b as f64, c as f64)
}

/// Rates triple: Ok(None) when all three are NaN (not reported), error when some are.
fn rates(msg: &'static str, r: [f32; 3]) -> Result<Option<Vector3<f64>>, DecodeError> {
    if r.iter().all(|x| x.is_nan()) {
        Ok(None)
    } else {
        finite(msg, "rates", &r)?;
        Ok(Some(v3(r[0], r[1], r[2])))
    }
}

/// The reception stamp and the emission time (both on the sender's clock, s) of a ping whose
/// RANGING_BEACON `time_usec` is `time_usec` and whose one-way travel time is `travel` =
/// range / c. The stamp the clock maps is always the reception (the time the measurement
/// exists at the vehicle, the one its arrival follows); `None` for instantaneous ranges.
pub fn ping_times(what: RangingTime, time_usec: u64, travel: f64) -> (Stamp, Option<f64>) {
    let stamp = usec(time_usec);
    match what {
        RangingTime::Reception => (stamp, Some(stamp.secs - travel)),
        RangingTime::Emission => (
            Stamp {
                secs: stamp.secs + travel,
                ..stamp
            },
            Some(stamp.secs),
        ),
        RangingTime::Instantaneous => (stamp, None),
    }
}

/// A decoded slant range's emission time moved onto the navigator clock: the decoder gives
/// it on the sender's clock (`stamp` the reception there), the clock maps the reception to
/// `t`, and the emission keeps its distance to the reception. Other kinds are unchanged.
pub fn on_navigator_clock(kind: MeasurementKind, stamp: f64, t: f64) -> MeasurementKind {
    match kind {
        MeasurementKind::SlantRange {
            buoy,
            range,
            buoy_position,
            emitted: Some(e),
        } => MeasurementKind::SlantRange {
            buoy,
            range,
            buoy_position,
            // e + 0 when the stamp is the navigator time (`clock = "source"`): exact.
            emitted: Some(e + (t - stamp)),
        },
        k => k,
    }
}

/// ZYX Euler angles (φ, θ, ψ) of a quaternion (w, x, y, z), normalised first.
pub fn euler_from_quaternion(q: [f64; 4]) -> Vector3<f64> {
    let [w, x, y, z] = q;
    let (phi, theta, psi) =
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)).euler_angles();
    Vector3::new(phi, theta, psi)
}

/// Quaternion (w, x, y, z) of ZYX Euler angles (φ, θ, ψ).
pub fn quaternion_from_euler(e: &Vector3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_euler_angles(e.x, e.y, e.z);
    [q.w, q.i, q.j, q.k]
}

/// Body-to-NED rotation of ZYX Euler angles (eq. 3, J1).
pub fn rotation(e: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_euler_angles(e.x, e.y, e.z)
}

impl Decoder {
    /// A decoder for these sources and buoys.
    pub fn new(
        sources: Sources,
        buoys: Vec<BuoyConfig>,
        origin: Origin,
        water: WaterConfig,
    ) -> Self {
        let n = buoys.len();
        Decoder {
            sources,
            buoys,
            origin,
            water,
            last_fix: vec![None; n],
            own: None,
            geoid_height: 0.0,
        }
    }

    /// The decoder of a bridge configuration: its sources, buoys, water, geoid height and
    /// its own ids (never taken as input).
    pub fn from_config(cfg: &Config, origin: Origin) -> Self {
        let mut d = Decoder::new(cfg.sources.clone(), cfg.buoys.clone(), origin, cfg.water);
        d.own = Some((cfg.identity.sysid, cfg.our_compid()));
        d.geoid_height = cfg.origin.geoid_height_m;
        d
    }

    /// Number of configured buoys.
    pub fn buoy_count(&self) -> usize {
        self.buoys.len()
    }

    /// Depth (m, down) of an absolute pressure in hPa, eq. (26) inverted: Δp / (ρ g).
    pub fn depth_from_hpa(&self, p_hpa: f64) -> f64 {
        (p_hpa - self.water.surface_pressure_hpa) * 100.0
            / (self.water.density * self.water.gravity)
    }

    /// Absolute pressure (hPa) at a depth: what a pressure sensor reports (for `simulate`).
    pub fn hpa_from_depth(water: &WaterConfig, depth: f64) -> f64 {
        water.surface_pressure_hpa + depth * water.density * water.gravity / 100.0
    }

    /// Buoy `buoy`'s broadcast position (latitude and longitude in 1e-7°, altitude in mm) as
    /// a fix measurement, remembered as the buoy's last fix. Refused below a 3-D fix, and at
    /// exactly (0°, 0°), which receivers without a fix report (`msg` names the message).
    fn buoy_fix(
        &mut self,
        msg: &'static str,
        buoy: usize,
        fix: u8,
        lat_e7: i32,
        lon_e7: i32,
        alt_mm: i32,
    ) -> Result<MeasurementKind, DecodeError> {
        if fix < GpsFixType::GPS_FIX_TYPE_3D_FIX as u8 || (lat_e7 == 0 && lon_e7 == 0) {
            return Err(DecodeError::NoFix {
                msg,
                buoy,
                fix,
                lat_e7,
                lon_e7,
            });
        }
        let position = self
            .origin
            .ned_from_e7(lat_e7, lon_e7, alt_mm as f64 * 1e-3);
        self.last_fix[buoy] = Some(position);
        Ok(MeasurementKind::BuoyFix { buoy, position })
    }

    fn buoy_of_sysid(&self, sys: u8, comp: u8) -> Option<usize> {
        self.buoys
            .iter()
            .position(|b| b.sysid == sys && b.compid.is_none_or(|c| c == comp))
    }

    /// The configured source of a sensor message (None: not a sensor message).
    fn source_of(&self, msg: &MavMessage, sys: u8) -> Option<Source> {
        let s = &self.sources;
        Some(match msg {
            MavMessage::ATTITUDE(_) | MavMessage::ATTITUDE_QUATERNION(_) => s.attitude,
            MavMessage::HIGHRES_IMU(_) | MavMessage::SCALED_IMU(_) | MavMessage::ODOMETRY(_) => {
                s.imu
            }
            MavMessage::VISION_POSITION_DELTA(_) | MavMessage::VISION_SPEED_ESTIMATE(_) => s.dvl,
            MavMessage::SCALED_PRESSURE2(_) => s.depth,
            MavMessage::RANGING_BEACON(_) => s.ranging,
            MavMessage::ACTUATOR_OUTPUT_STATUS(_) | MavMessage::SERVO_OUTPUT_RAW(_) => s.thrusters,
            MavMessage::GPS_RAW_INT(_) | MavMessage::GLOBAL_POSITION_INT(_) => {
                let b = self.buoys.iter().find(|b| b.sysid == sys)?;
                Source {
                    sysid: Some(b.sysid),
                    compid: b.compid,
                }
            }
            _ => return None,
        })
    }

    /// Decodes one message (SET_GPS_GLOBAL_ORIGIN is superseded by a command in new XMLs, but
    /// ArduSub and ground stations still send it). `attitude` is the current attitude estimate (φ, θ, ψ), used to
    /// rotate NED velocities into the body.
    #[allow(deprecated)]
    pub fn decode(&mut self, h: &MavHeader, msg: &MavMessage, attitude: &Vector3<f64>) -> Outcome {
        match self.decode_inner(h, msg, attitude) {
            Ok(Some(d)) => Outcome::Data(d),
            Ok(None) => {
                if let MavMessage::SET_GPS_GLOBAL_ORIGIN(o) = msg {
                    Outcome::SetOrigin {
                        lat: o.latitude,
                        lon: o.longitude,
                        alt: o.altitude,
                    }
                } else {
                    Outcome::Ignored
                }
            }
            Err(e) => Outcome::Rejected(e),
        }
    }

    fn decode_inner(
        &mut self,
        h: &MavHeader,
        msg: &MavMessage,
        attitude: &Vector3<f64>,
    ) -> Result<Option<Decoded>, DecodeError> {
        let sys = h.system_id as u8;
        let comp = h.component_id;
        if self.own == Some((sys, comp)) {
            // Our own ids match a source only when it names both explicitly (a standalone
            // bridge's system 1 / component 1 beside thruster outputs the configuration says
            // come from exactly there); a wildcard never takes our own output back as input.
            if let Some(src) = self.source_of(msg, sys) {
                if src.matches(sys, comp) && (src.sysid.is_none() || src.compid.is_none()) {
                    return Err(DecodeError::OwnIds {
                        msg: msg.message_name(),
                        sysid: sys,
                        compid: comp,
                    });
                }
            }
        }
        let s = &self.sources;
        let one = |id: u32, stamp: Stamp, k: MeasurementKind| Decoded {
            key: (sys, comp, id, 0),
            stamp,
            kinds: [Some(k), None],
        };
        let out = match msg {
            MavMessage::ATTITUDE(a) if s.attitude.matches(sys, comp) => {
                finite("ATTITUDE", "angles", &[a.roll, a.pitch, a.yaw])?;
                let r = rates("ATTITUDE", [a.rollspeed, a.pitchspeed, a.yawspeed])?;
                Decoded {
                    key: (sys, comp, ATTITUDE_DATA::ID, 0),
                    stamp: ms(a.time_boot_ms),
                    kinds: [
                        Some(MeasurementKind::Attitude(v3(a.roll, a.pitch, a.yaw))),
                        r.map(MeasurementKind::AngularRate),
                    ],
                }
            }
            MavMessage::ATTITUDE_QUATERNION(a) if s.attitude.matches(sys, comp) => {
                finite("ATTITUDE_QUATERNION", "q", &[a.q1, a.q2, a.q3, a.q4])?;
                let q = [a.q1 as f64, a.q2 as f64, a.q3 as f64, a.q4 as f64];
                let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                if (norm - 1.0).abs() > 0.05 {
                    return Err(DecodeError::BadQuaternion { norm });
                }
                let q = q.map(|x| x / norm);
                let r = rates(
                    "ATTITUDE_QUATERNION",
                    [a.rollspeed, a.pitchspeed, a.yawspeed],
                )?;
                Decoded {
                    key: (sys, comp, ATTITUDE_QUATERNION_DATA::ID, 0),
                    stamp: ms(a.time_boot_ms),
                    kinds: [
                        Some(MeasurementKind::Attitude(euler_from_quaternion(q))),
                        r.map(MeasurementKind::AngularRate),
                    ],
                }
            }
            MavMessage::HIGHRES_IMU(m) if s.imu.matches(sys, comp) => {
                let gyro = HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_XGYRO
                    | HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_YGYRO
                    | HighresImuUpdatedFlags::HIGHRES_IMU_UPDATED_ZGYRO;
                if !m.fields_updated.contains(gyro) {
                    return Ok(None);
                }
                finite("HIGHRES_IMU", "gyro", &[m.xgyro, m.ygyro, m.zgyro])?;
                let mut d = one(
                    HIGHRES_IMU_DATA::ID,
                    usec(m.time_usec),
                    MeasurementKind::AngularRate(v3(m.xgyro, m.ygyro, m.zgyro)),
                );
                d.key.3 = m.id as u16;
                d
            }
            MavMessage::SCALED_IMU(m) if s.imu.matches(sys, comp) => one(
                SCALED_IMU_DATA::ID,
                ms(m.time_boot_ms),
                MeasurementKind::AngularRate(
                    Vector3::new(m.xgyro as f64, m.ygyro as f64, m.zgyro as f64) * 1e-3,
                ),
            ),
            MavMessage::ODOMETRY(o) if s.imu.matches(sys, comp) => {
                if o.child_frame_id != MavFrame::MAV_FRAME_BODY_FRD {
                    return Err(DecodeError::Frame {
                        msg: "ODOMETRY",
                        frame: o.child_frame_id as u8,
                    });
                }
                finite("ODOMETRY", "velocity", &[o.vx, o.vy, o.vz])?;
                one(
                    ODOMETRY_DATA::ID,
                    usec(o.time_usec),
                    MeasurementKind::ImuVelocity(v3(o.vx, o.vy, o.vz)),
                )
            }
            MavMessage::VISION_POSITION_DELTA(d) if s.dvl.matches(sys, comp) => {
                if d.time_delta_usec == 0 || d.time_delta_usec > 10_000_000 {
                    return Err(DecodeError::BadDelta(d.time_delta_usec));
                }
                finite(
                    "VISION_POSITION_DELTA",
                    "position_delta",
                    &d.position_delta[..2],
                )?;
                let dt = usec(d.time_delta_usec).secs;
                let w = d.position_delta[2];
                if w.is_infinite() {
                    return Err(DecodeError::NonFinite {
                        msg: "VISION_POSITION_DELTA",
                        field: "position_delta",
                    });
                }
                one(
                    VISION_POSITION_DELTA_DATA::ID,
                    usec(d.time_usec),
                    MeasurementKind::Dvl {
                        u: d.position_delta[0] as f64 / dt,
                        v: d.position_delta[1] as f64 / dt,
                        w: (!w.is_nan()).then(|| w as f64 / dt),
                    },
                )
            }
            MavMessage::VISION_SPEED_ESTIMATE(v) if s.dvl.matches(sys, comp) => {
                finite("VISION_SPEED_ESTIMATE", "x, y", &[v.x, v.y])?;
                if v.z.is_infinite() {
                    return Err(DecodeError::NonFinite {
                        msg: "VISION_SPEED_ESTIMATE",
                        field: "z",
                    });
                }
                let has_w = !v.z.is_nan();
                let raw = v3(v.x, v.y, if has_w { v.z } else { 0.0 });
                let body = match s.dvl_speed_frame {
                    SpeedFrame::Body => raw,
                    SpeedFrame::Ned => rotation(attitude).inverse() * raw,
                };
                one(
                    VISION_SPEED_ESTIMATE_DATA::ID,
                    usec(v.usec),
                    MeasurementKind::Dvl {
                        u: body.x,
                        v: body.y,
                        w: has_w.then_some(body.z),
                    },
                )
            }
            MavMessage::SCALED_PRESSURE2(p) if s.depth.matches(sys, comp) => {
                finite("SCALED_PRESSURE2", "press_abs", &[p.press_abs])?;
                let depth = self.depth_from_hpa(p.press_abs as f64);
                if depth < -self.water.above_surface_tolerance_m {
                    return Err(DecodeError::AboveSurface { depth });
                }
                one(
                    SCALED_PRESSURE2_DATA::ID,
                    ms(p.time_boot_ms),
                    MeasurementKind::Depth(depth),
                )
            }
            MavMessage::RANGING_BEACON(r) if s.ranging.matches(sys, comp) => {
                let buoy = self
                    .buoys
                    .iter()
                    .position(|b| b.beacon_id == r.beacon_id)
                    .ok_or(DecodeError::UnknownBeacon { id: r.beacon_id })?;
                if r.range == u32::MAX || r.range == 0 {
                    return Err(DecodeError::InvalidRange {
                        id: r.beacon_id,
                        range_mm: r.range,
                    });
                }
                let pos = if r.lat == i32::MAX || r.lon == i32::MAX {
                    self.last_fix[buoy].ok_or(DecodeError::NoBeaconPosition { id: r.beacon_id })?
                } else {
                    // Above MSL: the origin's datum.
                    let alt = if r.alt.is_nan() {
                        self.origin.alt
                    } else if r.alt_type == RangingBeaconAltType::RANGING_BEACON_ALT_TYPE_WGS84 {
                        r.alt as f64 - self.geoid_height
                    } else {
                        r.alt as f64
                    };
                    finite("RANGING_BEACON", "alt", &[alt as f32])?;
                    self.origin.ned_from_e7(r.lat, r.lon, alt)
                };
                let range = r.range as f64 * 1e-3;
                let (stamp, emitted) = ping_times(
                    self.sources.ranging_time,
                    r.time_usec,
                    range / self.water.sound_speed,
                );
                let mut d = one(
                    RANGING_BEACON_DATA::ID,
                    stamp,
                    MeasurementKind::SlantRange {
                        buoy,
                        range,
                        buoy_position: pos,
                        emitted,
                    },
                );
                d.key.3 = r.beacon_id;
                d
            }
            MavMessage::GPS_RAW_INT(g) => {
                let Some(buoy) = self.buoy_of_sysid(sys, comp) else {
                    return Ok(None);
                };
                let fix =
                    self.buoy_fix("GPS_RAW_INT", buoy, g.fix_type as u8, g.lat, g.lon, g.alt)?;
                one(GPS_RAW_INT_DATA::ID, usec(g.time_usec), fix)
            }
            MavMessage::GLOBAL_POSITION_INT(g) => {
                let Some(buoy) = self.buoy_of_sysid(sys, comp) else {
                    return Ok(None);
                };
                // The message has no fix type: a position is taken as a 3-D fix.
                let three_d = GpsFixType::GPS_FIX_TYPE_3D_FIX as u8;
                let fix =
                    self.buoy_fix("GLOBAL_POSITION_INT", buoy, three_d, g.lat, g.lon, g.alt)?;
                one(GLOBAL_POSITION_INT_DATA::ID, ms(g.time_boot_ms), fix)
            }
            MavMessage::ACTUATOR_OUTPUT_STATUS(a) if s.thrusters.matches(sys, comp) => {
                finite("ACTUATOR_OUTPUT_STATUS", "actuator", &a.actuator[..6])?;
                let mut c = [0.0; 6];
                for (ci, ai) in c.iter_mut().zip(&a.actuator) {
                    *ci = (*ai as f64 * 128.0).clamp(-128.0, 128.0);
                }
                one(
                    ACTUATOR_OUTPUT_STATUS_DATA::ID,
                    usec(a.time_usec),
                    MeasurementKind::ThrusterCodes(c),
                )
            }
            MavMessage::SERVO_OUTPUT_RAW(o) if s.thrusters.matches(sys, comp) => {
                let pwm = [
                    o.servo1_raw,
                    o.servo2_raw,
                    o.servo3_raw,
                    o.servo4_raw,
                    o.servo5_raw,
                    o.servo6_raw,
                ];
                let c = pwm.map(|p| ((p as f64 - 1500.0) / 400.0 * 128.0).clamp(-128.0, 128.0));
                one(
                    SERVO_OUTPUT_RAW_DATA::ID,
                    usec32(o.time_usec),
                    MeasurementKind::ThrusterCodes(c),
                )
            }
            _ => return Ok(None),
        };
        Ok(Some(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{compid, Config};

    fn dec() -> Decoder {
        let c = Config::default();
        Decoder::new(
            c.sources,
            c.buoys,
            Origin::from_deg(44.58, 33.46, 0.0),
            c.water,
        )
    }

    fn h(sys: u8, comp: u8) -> MavHeader {
        MavHeader {
            system_id: sys as u32,
            component_id: comp,
            sequence: 0,
        }
    }

    fn data(o: Outcome) -> Decoded {
        match o {
            Outcome::Data(d) => d,
            other => panic!("{other:?}"),
        }
    }

    const Z: Vector3<f64> = Vector3::new(0.0, 0.0, 0.0);

    #[test]
    fn depth_from_pressure_matches_hydrostatics() {
        let mut d = dec();
        // 10 m of sea water: Δp = 1025 · 9.80665 · 10 Pa = 1005.18 hPa.
        let m = MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
            time_boot_ms: 1500,
            press_abs: (1_013.25 + 1_005.181_625) as f32,
            ..Default::default()
        });
        let o = data(d.decode(&h(1, compid::DEPTH), &m, &Z));
        assert_eq!(o.stamp.secs, 1.5);
        match o.kinds[0] {
            Some(MeasurementKind::Depth(z)) => assert!((z - 10.0).abs() < 1e-3, "{z}"),
            ref k => panic!("{k:?}"),
        }
        // 1.1 m above the surface: impossible for a submarine's depth sensor.
        let above = MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
            press_abs: 900.0,
            ..Default::default()
        });
        // 0.13 m above, inside the 0.5 m tolerance (waves, sensor offset): passed on.
        let near = MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
            press_abs: 1000.0,
            ..Default::default()
        });
        assert!(matches!(
            d.decode(&h(1, compid::DEPTH), &near, &Z),
            Outcome::Data(_)
        ));
        assert!(matches!(
            d.decode(&h(1, compid::DEPTH), &above, &Z),
            Outcome::Rejected(DecodeError::AboveSurface { .. })
        ));
        // Another component's pressure is not ours.
        assert_eq!(d.decode(&h(1, 1), &m, &Z), Outcome::Ignored);
    }

    #[test]
    fn ranging_beacon_converts_units_and_maps_beacon_ids() {
        let mut d = dec();
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let (lat, lon, _) = o.e7_from_ned(&Vector3::new(30.0, -40.0, 0.0));
        let mk = |id: u16, range: u32, lat: i32| {
            MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
                time_usec: 2_000_000,
                beacon_id: id,
                range,
                lat,
                lon,
                alt: 0.0,
                ..Default::default()
            })
        };
        let r = data(d.decode(&h(1, compid::MODEM), &mk(2, 51_234, lat), &Z));
        match r.kinds[0] {
            Some(MeasurementKind::SlantRange {
                buoy,
                range,
                buoy_position,
                ..
            }) => {
                assert_eq!(buoy, 1);
                assert!((range - 51.234).abs() < 1e-12);
                assert!((buoy_position - Vector3::new(30.0, -40.0, 0.0)).norm() < 0.02);
            }
            ref k => panic!("{k:?}"),
        }
        assert_eq!(
            d.decode(&h(1, compid::MODEM), &mk(9, 1000, lat), &Z),
            Outcome::Rejected(DecodeError::UnknownBeacon { id: 9 })
        );
        assert!(matches!(
            d.decode(&h(1, compid::MODEM), &mk(1, u32::MAX, lat), &Z),
            Outcome::Rejected(DecodeError::InvalidRange { .. })
        ));
        // No position in the ping and no fix yet → refused; after the buoy's GPS fix → used.
        assert!(matches!(
            d.decode(&h(1, compid::MODEM), &mk(1, 1000, i32::MAX), &Z),
            Outcome::Rejected(DecodeError::NoBeaconPosition { id: 1 })
        ));
        let fix = MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
            time_usec: 1,
            lat,
            lon,
            alt: 0,
            fix_type: GpsFixType::GPS_FIX_TYPE_3D_FIX,
            ..Default::default()
        });
        let f = data(d.decode(&h(101, compid::GPS), &fix, &Z));
        assert!(matches!(
            f.kinds[0],
            Some(MeasurementKind::BuoyFix { buoy: 0, .. })
        ));
        let r = data(d.decode(&h(1, compid::MODEM), &mk(1, 1000, i32::MAX), &Z));
        assert!(matches!(
            r.kinds[0],
            Some(MeasurementKind::SlantRange { buoy: 0, .. })
        ));
    }

    #[test]
    fn attitude_gives_angles_and_rates_nan_rates_mean_absent() {
        let mut d = dec();
        let mut a = ATTITUDE_DATA {
            time_boot_ms: 100,
            roll: 0.1,
            pitch: -0.2,
            yaw: 3.0,
            rollspeed: 0.01,
            pitchspeed: 0.02,
            yawspeed: 0.03,
        };
        let o = data(d.decode(&h(1, compid::AHRS), &MavMessage::ATTITUDE(a.clone()), &Z));
        assert!(matches!(o.kinds[0], Some(MeasurementKind::Attitude(_))));
        assert!(
            matches!(o.kinds[1], Some(MeasurementKind::AngularRate(r)) if (r.z - 0.03).abs() < 1e-7)
        );
        a.rollspeed = f32::NAN;
        a.pitchspeed = f32::NAN;
        a.yawspeed = f32::NAN;
        let o = data(d.decode(&h(1, compid::AHRS), &MavMessage::ATTITUDE(a.clone()), &Z));
        assert_eq!(o.kinds[1], None);
        a.yawspeed = 0.0;
        assert!(matches!(
            d.decode(&h(1, compid::AHRS), &MavMessage::ATTITUDE(a.clone()), &Z),
            Outcome::Rejected(DecodeError::NonFinite { .. })
        ));
        a.roll = f32::NAN;
        assert!(matches!(
            d.decode(&h(1, compid::AHRS), &MavMessage::ATTITUDE(a), &Z),
            Outcome::Rejected(DecodeError::NonFinite { .. })
        ));
    }

    #[test]
    fn quaternion_and_euler_agree() {
        let e = Vector3::new(0.3, -0.4, 2.5);
        let q = quaternion_from_euler(&e);
        assert!((euler_from_quaternion(q) - e).norm() < 1e-12);
        // Against nalgebra's own conversion.
        let uq = nalgebra::UnitQuaternion::from_euler_angles(e.x, e.y, e.z);
        assert!((uq.w - q[0]).abs() < 1e-12 && (uq.i - q[1]).abs() < 1e-12);
    }

    #[test]
    fn dvl_delta_and_ned_speed_become_body_velocity() {
        let mut d = dec();
        let m = MavMessage::VISION_POSITION_DELTA(VISION_POSITION_DELTA_DATA {
            time_usec: 1_000_000,
            time_delta_usec: 200_000,
            position_delta: [0.1, -0.02, f32::NAN],
            ..Default::default()
        });
        let o = data(d.decode(&h(1, compid::DVL), &m, &Z));
        match o.kinds[0] {
            Some(MeasurementKind::Dvl { u, v, w }) => {
                assert!((u - 0.5).abs() < 1e-6 && (v + 0.1).abs() < 1e-6 && w.is_none())
            }
            ref k => panic!("{k:?}"),
        }
        // Heading east (ψ = 90°): a NED speed of 1 m/s east is 1 m/s surge.
        let att = Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let m = MavMessage::VISION_SPEED_ESTIMATE(VISION_SPEED_ESTIMATE_DATA {
            usec: 5,
            x: 0.0,
            y: 1.0,
            z: 0.0,
            ..Default::default()
        });
        match data(d.decode(&h(1, compid::DVL), &m, &att)).kinds[0] {
            Some(MeasurementKind::Dvl { u, v, w }) => {
                assert!((u - 1.0).abs() < 1e-9 && v.abs() < 1e-9 && w == Some(0.0))
            }
            ref k => panic!("{k:?}"),
        }
    }

    #[test]
    fn thrusters_and_imu_odometry() {
        let mut d = dec();
        let mut a = ACTUATOR_OUTPUT_STATUS_DATA::default();
        a.actuator[0] = 0.5;
        a.actuator[5] = -1.0;
        match data(d.decode(
            &h(1, compid::AUTOPILOT),
            &MavMessage::ACTUATOR_OUTPUT_STATUS(a),
            &Z,
        ))
        .kinds[0]
        {
            Some(MeasurementKind::ThrusterCodes(c)) => assert_eq!((c[0], c[5]), (64.0, -128.0)),
            ref k => panic!("{k:?}"),
        }
        let s = SERVO_OUTPUT_RAW_DATA {
            servo1_raw: 1900,
            servo2_raw: 1500,
            servo3_raw: 1100,
            ..Default::default()
        };
        match data(d.decode(
            &h(1, compid::AUTOPILOT),
            &MavMessage::SERVO_OUTPUT_RAW(s),
            &Z,
        ))
        .kinds[0]
        {
            Some(MeasurementKind::ThrusterCodes(c)) => {
                assert_eq!((c[0], c[1], c[2]), (128.0, 0.0, -128.0))
            }
            ref k => panic!("{k:?}"),
        }
        let o = ODOMETRY_DATA {
            time_usec: 7,
            vx: 1.0,
            child_frame_id: MavFrame::MAV_FRAME_BODY_FRD,
            ..Default::default()
        };
        let r = data(d.decode(&h(1, compid::IMU), &MavMessage::ODOMETRY(o.clone()), &Z));
        assert!(matches!(r.kinds[0], Some(MeasurementKind::ImuVelocity(v)) if v.x == 1.0));
        let bad = ODOMETRY_DATA {
            child_frame_id: MavFrame::MAV_FRAME_LOCAL_NED,
            ..o
        };
        assert!(matches!(
            d.decode(&h(1, compid::IMU), &MavMessage::ODOMETRY(bad), &Z),
            Outcome::Rejected(DecodeError::Frame { .. })
        ));
    }

    #[test]
    fn ranging_beacon_alt_type_is_honoured() {
        let mut c = Config::default();
        c.origin.geoid_height_m = 30.0;
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let mut d = Decoder::from_config(&c, o);
        let (lat, lon, _) = o.e7_from_ned(&Vector3::new(30.0, -40.0, 0.0));
        let mk = |alt_type| {
            MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
                time_usec: 2_000_000,
                beacon_id: 1,
                range: 1000,
                lat,
                lon,
                alt: 31.0,
                alt_type,
                ..Default::default()
            })
        };
        let z = |o: Outcome| match data(o).kinds[0] {
            Some(MeasurementKind::SlantRange { buoy_position, .. }) => buoy_position.z,
            ref k => panic!("{k:?}"),
        };
        // 31 m above the ellipsoid = 1 m above MSL (N = 30 m): z = −1.
        let wgs = z(d.decode(
            &h(1, compid::MODEM),
            &mk(RangingBeaconAltType::RANGING_BEACON_ALT_TYPE_WGS84),
            &Z,
        ));
        assert!((wgs + 1.0).abs() < 1e-9, "{wgs}");
        let msl = z(d.decode(
            &h(1, compid::MODEM),
            &mk(RangingBeaconAltType::RANGING_BEACON_ALT_TYPE_MSL),
            &Z,
        ));
        assert!((msl + 31.0).abs() < 1e-9, "{msl}");
    }

    #[test]
    fn buoy_fixes_without_a_fix_are_refused_and_not_stored() {
        let mut d = dec();
        let gpi = MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            time_boot_ms: 10,
            lat: 0,
            lon: 0,
            ..Default::default()
        });
        assert!(matches!(
            d.decode(&h(101, compid::GPS), &gpi, &Z),
            Outcome::Rejected(DecodeError::NoFix { buoy: 0, .. })
        ));
        let raw = MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
            time_usec: 1,
            lat: 445_800_000,
            lon: 334_600_000,
            fix_type: GpsFixType::GPS_FIX_TYPE_2D_FIX,
            ..Default::default()
        });
        assert!(matches!(
            d.decode(&h(102, compid::GPS), &raw, &Z),
            Outcome::Rejected(DecodeError::NoFix {
                buoy: 1,
                fix: 2,
                ..
            })
        ));
        // Nothing stored: a range without a position still has none.
        let r = MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
            time_usec: 2_000_000,
            beacon_id: 1,
            range: 1000,
            lat: i32::MAX,
            lon: i32::MAX,
            ..Default::default()
        });
        assert!(matches!(
            d.decode(&h(1, compid::MODEM), &r, &Z),
            Outcome::Rejected(DecodeError::NoBeaconPosition { id: 1 })
        ));
    }

    #[test]
    fn our_own_ids_match_only_a_source_that_names_them() {
        let mut c = Config::default();
        c.sources.attitude = crate::config::Source {
            sysid: Some(1),
            compid: None,
        };
        let mut d = Decoder::from_config(&c, Origin::from_deg(44.58, 33.46, 0.0));
        let att = MavMessage::ATTITUDE(ATTITUDE_DATA::default());
        // Standalone: we are 1/1 and send ATTITUDE ourselves.
        assert!(matches!(
            d.decode(&h(1, 1), &att, &Z),
            Outcome::Rejected(DecodeError::OwnIds {
                sysid: 1,
                compid: 1,
                ..
            })
        ));
        assert!(matches!(d.decode(&h(1, 5), &att, &Z), Outcome::Data(_)));
        // The default thruster source names 1/1 explicitly: taken.
        let servo = MavMessage::SERVO_OUTPUT_RAW(SERVO_OUTPUT_RAW_DATA::default());
        assert!(matches!(d.decode(&h(1, 1), &servo, &Z), Outcome::Data(_)));
    }
}
