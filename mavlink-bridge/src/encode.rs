//! Estimate → MAVLink messages, for ground stations (standalone mode) and for an autopilot
//! (companion mode). Nothing non-finite is ever sent: an estimate with a non-finite value
//! produces no position message at all.

use auvnav_mavlink_dialect::auvnav::*;
use auvnav_model::nav::Estimate;
use auvnav_model::state::{PHI, PSI, THETA, U, W, X, Y, Z};
use nalgebra::Vector3;

use crate::decode::{quaternion_from_euler, rotation};
use crate::framing::LinkCounters;
use crate::geo::Origin;

/// Which sensor groups exist and which are healthy, for SYS_STATUS and HEARTBEAT.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorHealth {
    /// Seen at least once.
    pub present: MavSysStatusSensor,
    /// Not timed out.
    pub healthy: MavSysStatusSensor,
}

/// Everything the encoder needs besides the estimate.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// Local origin.
    pub origin: &'a Origin,
    /// Bridge time since start, ms (time_boot_ms of outgoing messages).
    pub boot_ms: u32,
    /// Sensor health.
    pub sensors: SensorHealth,
    /// True once the navigator has fused a position measurement.
    pub has_position: bool,
    /// True when no sensor has timed out and rejections are not persistent.
    pub healthy: bool,
}

fn f(v: f64) -> f32 {
    if v.is_finite() {
        v as f32
    } else {
        0.0
    }
}

fn ok(e: &Estimate) -> bool {
    e.state.iter().all(|v| v.is_finite()) && e.covariance.iter().all(|v| v.is_finite())
}

/// Wraps an angle to (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// Time of the estimate in microseconds (its own time, not the send time).
pub fn est_usec(e: &Estimate) -> u64 {
    (e.t.max(0.0) * 1e6).round() as u64
}

/// NED velocity of the estimate: R(Θ) ν (eq. 3).
pub fn ned_velocity(e: &Estimate) -> Vector3<f64> {
    let att = Vector3::new(e.state[PHI], e.state[THETA], e.state[PSI]);
    rotation(&att) * Vector3::new(e.state[U], e.state[U + 1], e.state[W])
}

/// HEARTBEAT of the bridge in its mode.
pub fn heartbeat(companion: bool, ctx: &Context) -> MavMessage {
    let status = if !ctx.has_position {
        MavState::MAV_STATE_STANDBY
    } else if ctx.healthy {
        MavState::MAV_STATE_ACTIVE
    } else {
        MavState::MAV_STATE_CRITICAL
    };
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: if companion {
            MavType::MAV_TYPE_ONBOARD_CONTROLLER
        } else {
            MavType::MAV_TYPE_SUBMARINE
        },
        autopilot: if companion {
            MavAutopilot::MAV_AUTOPILOT_INVALID
        } else {
            MavAutopilot::MAV_AUTOPILOT_GENERIC
        },
        base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
        system_status: status,
        mavlink_version: 3,
    })
}

/// GLOBAL_POSITION_INT (what QGroundControl draws the vehicle from).
pub fn global_position_int(e: &Estimate, ctx: &Context) -> Option<MavMessage> {
    if !ok(e) {
        return None;
    }
    let p = Vector3::new(e.state[X], e.state[Y], e.state[Z]);
    let (lat, lon, alt) = ctx.origin.e7_from_ned(&p);
    let v = ned_velocity(e);
    let cm = |x: f64| (x * 100.0).round().clamp(i16::MIN as f64, i16::MAX as f64) as i16;
    let hdg = (wrap_pi(e.state[PSI]).to_degrees().rem_euclid(360.0) * 100.0).round() as u16 % 36000;
    Some(MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: ctx.boot_ms,
        lat,
        lon,
        alt,
        relative_alt: (-(p.z) * 1000.0).round() as i32,
        vx: cm(v.x),
        vy: cm(v.y),
        vz: cm(v.z),
        hdg,
    }))
}

/// LOCAL_POSITION_NED (time = the estimate's time on the navigator clock).
pub fn local_position_ned(e: &Estimate) -> Option<MavMessage> {
    if !ok(e) {
        return None;
    }
    let v = ned_velocity(e);
    Some(MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
        time_boot_ms: (est_usec(e) / 1000) as u32,
        x: f(e.state[X]),
        y: f(e.state[Y]),
        z: f(e.state[Z]),
        vx: f(v.x),
        vy: f(v.y),
        vz: f(v.z),
    }))
}

/// ATTITUDE of the estimate.
pub fn attitude(e: &Estimate) -> Option<MavMessage> {
    if !ok(e) {
        return None;
    }
    let s = &e.state;
    Some(MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: (est_usec(e) / 1000) as u32,
        roll: f(wrap_pi(s[PHI])),
        pitch: f(wrap_pi(s[THETA])),
        yaw: f(wrap_pi(s[PSI])),
        rollspeed: f(s[9]),
        pitchspeed: f(s[10]),
        yawspeed: f(s[11]),
    }))
}

/// Upper-right triangle, row-major, of the 6×6 block of P starting at `k` (MAVLink's layout).
fn upper21(e: &Estimate, k: usize) -> [f32; 21] {
    let mut out = [0.0f32; 21];
    let mut n = 0;
    for i in 0..6 {
        for j in i..6 {
            out[n] = f(e.covariance[(k + i, k + j)]);
            n += 1;
        }
    }
    out
}

/// ODOMETRY with covariances. Standalone: frame LOCAL_NED; companion: LOCAL_FRD (what
/// ArduSub accepts; the position is still north-east-down about the origin, yaw aligned);
/// child frame BODY_FRD in both (ν is a body velocity).
pub fn odometry(e: &Estimate, companion: bool, reset_counter: u8) -> Option<MavMessage> {
    if !ok(e) {
        return None;
    }
    let s = &e.state;
    let q = quaternion_from_euler(&Vector3::new(s[PHI], s[THETA], s[PSI]));
    Some(MavMessage::ODOMETRY(ODOMETRY_DATA {
        time_usec: est_usec(e),
        frame_id: if companion {
            MavFrame::MAV_FRAME_LOCAL_FRD
        } else {
            MavFrame::MAV_FRAME_LOCAL_NED
        },
        child_frame_id: MavFrame::MAV_FRAME_BODY_FRD,
        x: f(s[X]),
        y: f(s[Y]),
        z: f(s[Z]),
        q: q.map(f),
        vx: f(s[6]),
        vy: f(s[7]),
        vz: f(s[8]),
        rollspeed: f(s[9]),
        pitchspeed: f(s[10]),
        yawspeed: f(s[11]),
        pose_covariance: upper21(e, 0),
        velocity_covariance: upper21(e, 6),
        reset_counter,
        estimator_type: MavEstimatorType::MAV_ESTIMATOR_TYPE_NAIVE,
        quality: 0,
    }))
}

/// GPS_INPUT for an autopilot that takes the acoustic fix as a GPS (companion mode option).
pub fn gps_input(e: &Estimate, ctx: &Context) -> Option<MavMessage> {
    if !ok(e) || !ctx.has_position {
        return None;
    }
    let p = Vector3::new(e.state[X], e.state[Y], e.state[Z]);
    let (lat, lon, _) = ctx.origin.e7_from_ned(&p);
    let (_, _, alt) = ctx.origin.geodetic_from_ned(&p);
    let v = ned_velocity(e);
    let h = e.covariance[(X, X)]
        .max(e.covariance[(Y, Y)])
        .max(0.0)
        .sqrt();
    let vacc = e.covariance[(Z, Z)].max(0.0).sqrt();
    Some(MavMessage::GPS_INPUT(GPS_INPUT_DATA {
        time_usec: est_usec(e),
        gps_id: 0,
        ignore_flags: GpsInputIgnoreFlags::empty(),
        time_week_ms: 0,
        time_week: 0,
        fix_type: GpsFixType::GPS_FIX_TYPE_3D_FIX,
        lat,
        lon,
        alt: f(alt),
        hdop: 1.0,
        vdop: 1.0,
        vn: f(v.x),
        ve: f(v.y),
        vd: f(v.z),
        speed_accuracy: f((e.covariance[(U, U)] + e.covariance[(U + 1, U + 1)])
            .max(0.0)
            .sqrt()),
        horiz_accuracy: f(h),
        vert_accuracy: f(vacc),
        satellites_visible: 10,
        yaw: 0,
    }))
}

/// GPS_GLOBAL_ORIGIN.
pub fn gps_global_origin(o: &Origin, usec: u64) -> MavMessage {
    MavMessage::GPS_GLOBAL_ORIGIN(GPS_GLOBAL_ORIGIN_DATA {
        latitude: (o.lat.to_degrees() * 1e7).round() as i32,
        longitude: (o.lon.to_degrees() * 1e7).round() as i32,
        altitude: (o.alt * 1000.0).round() as i32,
        time_usec: usec,
    })
}

/// SYS_STATUS: which sensors exist and are healthy; link drops in errors_comm.
pub fn sys_status(ctx: &Context, c: &LinkCounters) -> MavMessage {
    let drops = c.bad_crc + c.unknown_id + c.parse_error + c.unsigned_dropped + c.truncated;
    let total = drops + c.frames_ok;
    let rate = if total > 0 {
        (drops as f64 / total as f64 * 10_000.0) as u16
    } else {
        0
    };
    MavMessage::SYS_STATUS(SYS_STATUS_DATA {
        onboard_control_sensors_present: ctx.sensors.present,
        onboard_control_sensors_enabled: ctx.sensors.present,
        onboard_control_sensors_health: ctx.sensors.healthy,
        load: 0,
        voltage_battery: u16::MAX,
        current_battery: -1,
        drop_rate_comm: rate,
        errors_comm: drops.min(u16::MAX as u64) as u16,
        errors_count1: c.bad_crc.min(u16::MAX as u64) as u16,
        errors_count2: c.unknown_id.min(u16::MAX as u64) as u16,
        errors_count3: c.parse_error.min(u16::MAX as u64) as u16,
        errors_count4: c.unsigned_dropped.min(u16::MAX as u64) as u16,
        battery_remaining: -1,
        ..Default::default()
    })
}

/// EKF_STATUS_REPORT. The variance fields carry the filter's own variances (m², (m/s)², rad²),
/// not ArduPilot's normalised innovation ratios; the flags say what the solution provides.
pub fn ekf_status_report(e: &Estimate, ctx: &Context) -> MavMessage {
    let p = &e.covariance;
    let mut flags = EkfStatusFlags::empty();
    if ok(e) {
        flags |= EkfStatusFlags::EKF_ATTITUDE
            | EkfStatusFlags::EKF_VELOCITY_HORIZ
            | EkfStatusFlags::EKF_VELOCITY_VERT
            | EkfStatusFlags::EKF_POS_VERT_ABS;
        if ctx.has_position {
            flags |= EkfStatusFlags::EKF_POS_HORIZ_REL | EkfStatusFlags::EKF_POS_HORIZ_ABS;
        }
    }
    if !ctx.has_position {
        flags |= EkfStatusFlags::EKF_UNINITIALIZED;
    }
    MavMessage::EKF_STATUS_REPORT(EKF_STATUS_REPORT_DATA {
        velocity_variance: f(p[(U, U)] + p[(U + 1, U + 1)] + p[(W, W)]),
        pos_horiz_variance: f(p[(X, X)] + p[(Y, Y)]),
        pos_vert_variance: f(p[(Z, Z)]),
        compass_variance: f(p[(PSI, PSI)]),
        terrain_alt_variance: 0.0,
        flags,
        airspeed_variance: 0.0,
    })
}

/// STATUSTEXT (text cut to MAVLink's 50 characters).
pub fn statustext(severity: MavSeverity, text: &str) -> MavMessage {
    let mut t = text.to_string();
    while t.len() > 50 {
        t.pop();
    }
    MavMessage::STATUSTEXT(STATUSTEXT_DATA {
        severity,
        text: t.as_str().into(),
        id: 0,
        chunk_seq: 0,
    })
}

/// Counters accumulated by the bridge core (beyond the link layer's).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CoreCounters {
    /// Measurements pushed to the navigator.
    pub measurements: u64,
    /// Accepted by the navigator.
    pub fused: u64,
    /// Refused by the decoder or the clock.
    pub rejected_decode: u64,
    /// Refused by the navigator.
    pub rejected_nav: u64,
    /// Duplicates dropped (same stream, same stamp).
    pub duplicates: u64,
    /// Frames sent.
    pub tx_frames: u64,
    /// Sends that failed.
    pub tx_errors: u64,
}

/// AUVNAV_BRIDGE_STATS.
pub fn stats(boot_ms: u32, l: &LinkCounters, c: &CoreCounters) -> MavMessage {
    let s = |v: u64| v.min(u32::MAX as u64) as u32;
    MavMessage::AUVNAV_BRIDGE_STATS(AUVNAV_BRIDGE_STATS_DATA {
        time_boot_ms: boot_ms,
        frames_ok: s(l.frames_ok),
        bad_crc: s(l.bad_crc),
        unknown_id: s(l.unknown_id),
        parse_error: s(l.parse_error),
        unsigned_dropped: s(l.unsigned_dropped),
        garbage_bytes: s(l.garbage_bytes + l.truncated),
        measurements: s(c.measurements),
        fused: s(c.fused),
        rejected_decode: s(c.rejected_decode + c.duplicates),
        rejected_nav: s(c.rejected_nav),
        tx_frames: s(c.tx_frames),
        tx_errors: s(c.tx_errors),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use auvnav_model::nav::Health;
    use auvnav_model::{Cov12, State12};

    fn est() -> Estimate {
        let mut s = State12::zeros();
        s[X] = 10.0;
        s[Y] = -5.0;
        s[Z] = 3.0;
        s[PSI] = std::f64::consts::FRAC_PI_2;
        s[U] = 1.0;
        let mut p = Cov12::identity() * 0.01;
        p[(X, Y)] = 0.002;
        p[(Y, X)] = 0.002;
        Estimate {
            t: 12.345,
            state: s,
            covariance: p,
            health: Health::default(),
            biases: Default::default(),
        }
    }

    #[test]
    fn positions_and_velocities_in_mavlink_units() {
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let ctx = Context {
            origin: &o,
            boot_ms: 1000,
            sensors: SensorHealth::default(),
            has_position: true,
            healthy: true,
        };
        let e = est();
        let MavMessage::GLOBAL_POSITION_INT(g) = global_position_int(&e, &ctx).unwrap() else {
            panic!()
        };
        let back = o.ned_from_e7(g.lat, g.lon, g.alt as f64 / 1000.0);
        assert!(
            (back - Vector3::new(10.0, -5.0, 3.0)).norm() < 0.02,
            "{back}"
        );
        assert_eq!(g.relative_alt, -3000);
        // Heading east at 1 m/s surge: vy = +100 cm/s.
        assert_eq!((g.vx, g.vy, g.hdg), (0, 100, 9000));
        let MavMessage::LOCAL_POSITION_NED(l) = local_position_ned(&e).unwrap() else {
            panic!()
        };
        assert_eq!((l.time_boot_ms, l.x, l.y, l.z), (12345, 10.0, -5.0, 3.0));
    }

    #[test]
    fn odometry_frames_and_covariance_layout() {
        let e = est();
        let MavMessage::ODOMETRY(o) = odometry(&e, true, 0).unwrap() else {
            panic!()
        };
        assert_eq!(o.frame_id, MavFrame::MAV_FRAME_LOCAL_FRD);
        assert_eq!(o.child_frame_id, MavFrame::MAV_FRAME_BODY_FRD);
        assert_eq!(o.pose_covariance[0], 0.01);
        assert_eq!(o.pose_covariance[1], 0.002); // (x, y)
        assert_eq!(o.pose_covariance[6], 0.01); // (y, y) starts the second row
        assert_eq!(o.time_usec, 12_345_000);
        let MavMessage::ODOMETRY(o) = odometry(&e, false, 0).unwrap() else {
            panic!()
        };
        assert_eq!(o.frame_id, MavFrame::MAV_FRAME_LOCAL_NED);
    }

    #[test]
    fn non_finite_estimates_are_never_sent() {
        let mut e = est();
        e.state[X] = f64::NAN;
        assert!(local_position_ned(&e).is_none());
        assert!(odometry(&e, false, 0).is_none());
        assert!(attitude(&e).is_none());
        let MavMessage::EKF_STATUS_REPORT(r) = ekf_status_report(
            &e,
            &Context {
                origin: &Origin::from_deg(0.0, 0.0, 0.0),
                boot_ms: 0,
                sensors: SensorHealth::default(),
                has_position: false,
                healthy: false,
            },
        ) else {
            panic!()
        };
        assert!(r.flags.contains(EkfStatusFlags::EKF_UNINITIALIZED));
    }

    #[test]
    fn gps_input_carries_the_fix_and_its_accuracy() {
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let mut ctx = Context {
            origin: &o,
            boot_ms: 0,
            sensors: SensorHealth::default(),
            has_position: false,
            healthy: true,
        };
        let e = est();
        // No fix before the first range.
        assert!(gps_input(&e, &ctx).is_none());
        ctx.has_position = true;
        let MavMessage::GPS_INPUT(g) = gps_input(&e, &ctx).unwrap() else {
            panic!()
        };
        assert_eq!(g.fix_type, GpsFixType::GPS_FIX_TYPE_3D_FIX);
        assert!((g.horiz_accuracy - 0.1).abs() < 1e-6); // sqrt(0.01)
        assert_eq!(g.alt, -3.0); // 3 m deep
        assert!((g.ve - 1.0).abs() < 1e-6); // heading east at 1 m/s
        let back = o.ned_from_e7(g.lat, g.lon, 0.0);
        assert!((back.x - 10.0).abs() < 0.02 && (back.y + 5.0).abs() < 0.02);
    }

    #[test]
    fn statustext_is_cut_to_fifty_characters() {
        let MavMessage::STATUSTEXT(s) =
            statustext(MavSeverity::MAV_SEVERITY_WARNING, &"x".repeat(80))
        else {
            panic!()
        };
        assert_eq!(s.text.to_str().unwrap().len(), 50);
    }
}
