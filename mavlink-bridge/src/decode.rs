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
//! - slant range: RANGING_BEACON (mm), the buoy's position from the message (degE7, WGS-84
//!   altitude), or, when the message has none (INT32_MAX), the buoy's latest own fix;
//! - buoy fixes: GPS_RAW_INT (fix ≥ 2D) or GLOBAL_POSITION_INT from each buoy's system id;
//! - thruster codes ū, eq. (9): ACTUATOR_OUTPUT_STATUS (`actuator[i]` = code/128) or
//!   SERVO_OUTPUT_RAW (code = (PWM − 1500)/400 · 128).

use auvnav_mavlink_dialect::auvnav::*;
use auvnav_model::MeasurementKind;
use mavlink_core::MavHeader;
use nalgebra::{Rotation3, Vector3};

use crate::clock::{ms, usec, StreamKey};
use crate::config::{BuoyConfig, Sources, SpeedFrame, WaterConfig};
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
    /// A GPS fix without a position.
    #[error("{msg}: buoy {buoy} has no fix (fix type {fix})")]
    NoFix {
        /// Message.
        msg: &'static str,
        /// Buoy index.
        buoy: usize,
        /// Fix type.
        fix: u8,
    },
}

/// Up to two measurements from one message (ATTITUDE carries attitude and rates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decoded {
    /// The stream the stamp belongs to.
    pub key: StreamKey,
    /// Sender's time, s.
    pub stamp: f64,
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

/// ZYX Euler angles of a unit quaternion (w, x, y, z).
pub fn euler_from_quaternion(q: [f64; 4]) -> Vector3<f64> {
    let [w, x, y, z] = q;
    let phi = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    let theta = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
    let psi = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    Vector3::new(phi, theta, psi)
}

/// Quaternion (w, x, y, z) of ZYX Euler angles.
pub fn quaternion_from_euler(e: &Vector3<f64>) -> [f64; 4] {
    let (sr, cr) = (e.x * 0.5).sin_cos();
    let (sp, cp) = (e.y * 0.5).sin_cos();
    let (sy, cy) = (e.z * 0.5).sin_cos();
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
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
        }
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

    fn buoy_of_sysid(&self, sys: u8, comp: u8) -> Option<usize> {
        self.buoys
            .iter()
            .position(|b| b.sysid == sys && b.compid.is_none_or(|c| c == comp))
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
        let s = &self.sources;
        let one = |id: u32, stamp: f64, k: MeasurementKind| Decoded {
            key: (sys, comp, id, 0),
            stamp,
            kinds: [Some(k), None],
        };
        let out = match msg {
            MavMessage::ATTITUDE(a) if s.attitude.matches(sys, comp) => {
                finite("ATTITUDE", "angles", &[a.roll, a.pitch, a.yaw])?;
                let r = rates("ATTITUDE", [a.rollspeed, a.pitchspeed, a.yawspeed])?;
                Decoded {
                    key: (sys, comp, 30, 0),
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
                    key: (sys, comp, 31, 0),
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
                    105,
                    usec(m.time_usec),
                    MeasurementKind::AngularRate(v3(m.xgyro, m.ygyro, m.zgyro)),
                );
                d.key.3 = m.id as u16;
                d
            }
            MavMessage::SCALED_IMU(m) if s.imu.matches(sys, comp) => one(
                26,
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
                    331,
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
                let dt = usec(d.time_delta_usec);
                let w = d.position_delta[2];
                if w.is_infinite() {
                    return Err(DecodeError::NonFinite {
                        msg: "VISION_POSITION_DELTA",
                        field: "position_delta",
                    });
                }
                one(
                    11011,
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
                    103,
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
                one(137, ms(p.time_boot_ms), MeasurementKind::Depth(depth))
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
                    let alt = if r.alt.is_nan() {
                        self.origin.alt
                    } else {
                        r.alt as f64
                    };
                    finite("RANGING_BEACON", "alt", &[alt as f32])?;
                    self.origin.ned_from_e7(r.lat, r.lon, alt)
                };
                let mut d = one(
                    513,
                    usec(r.time_usec),
                    MeasurementKind::SlantRange {
                        buoy,
                        range: r.range as f64 * 1e-3,
                        buoy_position: pos,
                    },
                );
                d.key.3 = r.beacon_id;
                d
            }
            MavMessage::GPS_RAW_INT(g) => {
                let Some(buoy) = self.buoy_of_sysid(sys, comp) else {
                    return Ok(None);
                };
                if (g.fix_type as u8) < (GpsFixType::GPS_FIX_TYPE_2D_FIX as u8) {
                    return Err(DecodeError::NoFix {
                        msg: "GPS_RAW_INT",
                        buoy,
                        fix: g.fix_type as u8,
                    });
                }
                let p = self.origin.ned_from_e7(g.lat, g.lon, g.alt as f64 * 1e-3);
                self.last_fix[buoy] = Some(p);
                one(
                    24,
                    usec(g.time_usec),
                    MeasurementKind::BuoyFix { buoy, position: p },
                )
            }
            MavMessage::GLOBAL_POSITION_INT(g) => {
                let Some(buoy) = self.buoy_of_sysid(sys, comp) else {
                    return Ok(None);
                };
                let p = self.origin.ned_from_e7(g.lat, g.lon, g.alt as f64 * 1e-3);
                self.last_fix[buoy] = Some(p);
                one(
                    33,
                    ms(g.time_boot_ms),
                    MeasurementKind::BuoyFix { buoy, position: p },
                )
            }
            MavMessage::ACTUATOR_OUTPUT_STATUS(a) if s.thrusters.matches(sys, comp) => {
                finite("ACTUATOR_OUTPUT_STATUS", "actuator", &a.actuator[..6])?;
                let mut c = [0.0; 6];
                for (ci, ai) in c.iter_mut().zip(&a.actuator) {
                    *ci = (*ai as f64 * 128.0).clamp(-128.0, 128.0);
                }
                one(375, usec(a.time_usec), MeasurementKind::ThrusterCodes(c))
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
                    36,
                    usec(o.time_usec as u64),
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
        assert_eq!(o.stamp, 1.5);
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
}
