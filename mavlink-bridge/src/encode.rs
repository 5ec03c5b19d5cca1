//! Estimate → MAVLink messages, for ground stations (standalone mode) and for an autopilot
//! (companion mode). Nothing non-finite is ever sent: an estimate with a non-finite value
//! produces no position message at all.

use auvnav_mavlink_dialect::auvnav::*;
use auvnav_model::angle::wrap_pi;
use auvnav_model::nav::Estimate;
use auvnav_model::state::{PHI, PSI, THETA, U, W, X, Y, Z};
use nalgebra::Vector3;

use crate::decode::{quaternion_from_euler, rotation};
use crate::framing::LinkCounters;
use crate::geo::Origin;

/// Which sensor groups exist and which are healthy, for SYS_STATUS and HEARTBEAT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorHealth {
    /// Seen at least once.
    pub present: MavSysStatusSensor,
    /// Present and not timed out.
    pub healthy: MavSysStatusSensor,
}

impl Default for SensorHealth {
    /// Nothing seen (the generated bitflags' own default is their first flag, not empty).
    fn default() -> Self {
        SensorHealth {
            present: MavSysStatusSensor::empty(),
            healthy: MavSysStatusSensor::empty(),
        }
    }
}

/// Everything the encoder needs besides the estimate.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    /// Local origin.
    pub origin: &'a Origin,
    /// Now on the bridge clock (ms since the bridge started): the one `time_boot_ms` clock.
    pub boot_ms: u32,
    /// The estimate's time on the same clock, µs (see [`boot_us`]).
    pub est_boot_us: u64,
    /// Now on the system clock, µs since the UNIX epoch (0 when the clock is before 1970).
    pub unix_us: u64,
    /// Sensor health.
    pub sensors: SensorHealth,
    /// True once the navigator has fused a position measurement.
    pub has_position: bool,
    /// True when no sensor has timed out and the navigator does not call itself degraded
    /// (HEARTBEAT ACTIVE rather than CRITICAL).
    pub healthy: bool,
    /// The filter's 1-σ slant-range error, m (the "user equivalent range error" of the DOPs).
    pub range_sigma: f64,
    /// Buoys heard within the filter's `stale_range` (GPS_INPUT.satellites_visible).
    pub buoys_heard: u8,
    /// Last innovation test ratios (NIS over the gate threshold; 0 when none ran).
    pub ratios: Ratios,
}

/// Innovation test ratios of the last updates by channel group: NIS divided by the χ² gate
/// threshold of its degrees of freedom, so 1 is the edge of the gate (ESTIMATOR_STATUS).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Ratios {
    /// Velocity channels (DVL, IMU velocity).
    pub velocity: f64,
    /// Horizontal position (slant ranges, fixes).
    pub horizontal: f64,
    /// Vertical position (pressure depth).
    pub vertical: f64,
    /// Heading (attitude channel).
    pub heading: f64,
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

/// Seconds on the bridge clock → µs, saturating (never wraps, never negative).
pub fn boot_us(s: f64) -> u64 {
    if s.is_finite() && s > 0.0 {
        (s * 1e6).round().min(u64::MAX as f64) as u64
    } else {
        0
    }
}

/// µs → `time_boot_ms`, saturating at u32::MAX (49.7 days) instead of wrapping.
pub fn boot_ms(us: u64) -> u32 {
    (us / 1000).min(u32::MAX as u64) as u32
}

/// Navigator time of the estimate in µs (ODOMETRY.time_usec, see [`odometry`]).
pub fn est_usec(e: &Estimate) -> u64 {
    boot_us(e.t)
}

/// NED velocity of the estimate: R(Θ) ν (eq. 3).
pub fn ned_velocity(e: &Estimate) -> Vector3<f64> {
    let att = Vector3::new(e.state[PHI], e.state[THETA], e.state[PSI]);
    rotation(&att) * Vector3::new(e.state[U], e.state[U + 1], e.state[W])
}

/// Horizontal 1-σ position error √(Pxx + Pyy) (DRMS), m.
pub fn horizontal_sigma(e: &Estimate) -> f64 {
    (e.covariance[(X, X)] + e.covariance[(Y, Y)])
        .max(0.0)
        .sqrt()
}

/// Vertical 1-σ position error √Pzz, m.
pub fn vertical_sigma(e: &Estimate) -> f64 {
    e.covariance[(Z, Z)].max(0.0).sqrt()
}

/// Speed 1-σ error √(Puu + Pvv + Pww), m/s (a rotation leaves the trace unchanged, so the
/// body-frame variances give the NED speed error).
pub fn speed_sigma(e: &Estimate) -> f64 {
    (e.covariance[(U, U)] + e.covariance[(U + 1, U + 1)] + e.covariance[(W, W)])
        .max(0.0)
        .sqrt()
}

/// ODOMETRY.quality / confidence: −1 when the solution has failed (HEARTBEAT CRITICAL: a
/// sensor timed out, a buoy unheard for too long, a run of rejected ranges, a non-finite
/// estimate), else 1–100 from the horizontal error: 100 / (1 + σ_h / 1 m), so 0.1 m → 91,
/// 1 m → 50, 10 m → 9.
pub fn quality(e: &Estimate, ctx: &Context) -> i8 {
    if !ctx.healthy || !ok(e) {
        return -1;
    }
    (100.0 / (1.0 + horizontal_sigma(e)))
        .round()
        .clamp(1.0, 100.0) as i8
}

/// HEARTBEAT of the bridge in its mode. No flight mode is claimed (base_mode 0, custom_mode 0):
/// the bridge navigates and controls nothing, and a custom-mode flag would make ground
/// stations show and offer another autopilot's modes (ArduSub's for a submarine).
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
        base_mode: MavModeFlag::empty(),
        system_status: status,
        mavlink_version: 3,
    })
}

/// GLOBAL_POSITION_INT (what QGroundControl draws the vehicle from); none before the first
/// position fix.
pub fn global_position_int(e: &Estimate, ctx: &Context) -> Option<MavMessage> {
    if !ok(e) || !ctx.has_position {
        return None;
    }
    let p = Vector3::new(e.state[X], e.state[Y], e.state[Z]);
    let (lat, lon, alt) = ctx.origin.e7_from_ned(&p);
    let v = ned_velocity(e);
    let cm = |x: f64| (x * 100.0).round().clamp(i16::MIN as f64, i16::MAX as f64) as i16;
    let hdg = (wrap_pi(e.state[PSI]).to_degrees().rem_euclid(360.0) * 100.0).round() as u16 % 36000;
    Some(MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: boot_ms(ctx.est_boot_us),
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

/// LOCAL_POSITION_NED; none before the first position fix.
pub fn local_position_ned(e: &Estimate, ctx: &Context) -> Option<MavMessage> {
    if !ok(e) || !ctx.has_position {
        return None;
    }
    let v = ned_velocity(e);
    Some(MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
        time_boot_ms: boot_ms(ctx.est_boot_us),
        x: f(e.state[X]),
        y: f(e.state[Y]),
        z: f(e.state[Z]),
        vx: f(v.x),
        vy: f(v.y),
        vz: f(v.z),
    }))
}

/// ATTITUDE of the estimate.
pub fn attitude(e: &Estimate, ctx: &Context) -> Option<MavMessage> {
    if !ok(e) {
        return None;
    }
    let s = &e.state;
    Some(MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: boot_ms(ctx.est_boot_us),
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

/// ODOMETRY with covariances; none before the first position fix. Standalone: frame
/// LOCAL_NED; companion: LOCAL_FRD (what ArduSub accepts; the position is still
/// north-east-down about the origin, yaw aligned); child frame BODY_FRD in both (ν is a body
/// velocity). `time_usec` is the estimate's navigator time (the bridge clock with
/// `clock = "wall"`, the sensors' common clock with `clock = "source"`): the clock an
/// autopilot's timestamp jitter filter maps. `estimator_type` GPS_INS: acoustic ranges in the
/// role of satellite ranges, fused with inertial and velocity sensors.
pub fn odometry(
    e: &Estimate,
    ctx: &Context,
    companion: bool,
    reset_counter: u8,
) -> Option<MavMessage> {
    if !ok(e) || !ctx.has_position {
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
        estimator_type: MavEstimatorType::MAV_ESTIMATOR_TYPE_GPS_INS,
        quality: quality(e, ctx),
    }))
}

/// GPS − UTC, s: the leap seconds accumulated since the GPS epoch (18 since 2017-01-01; none
/// has been announced since; a new one needs this constant changed).
pub const GPS_LEAP_SECONDS: u64 = 18;
/// The GPS epoch (1980-01-06 00:00:00 UTC) in UNIX seconds.
pub const GPS_EPOCH_UNIX_S: u64 = 315_964_800;
const WEEK_MS: u64 = 7 * 24 * 3600 * 1000;

/// GPS week and milliseconds of the week of a UNIX time in µs (None before the GPS epoch).
pub fn gps_week(unix_us: u64) -> Option<(u16, u32)> {
    let unix_ms = unix_us / 1000;
    let gps_ms = (unix_ms + GPS_LEAP_SECONDS * 1000).checked_sub(GPS_EPOCH_UNIX_S * 1000)?;
    Some(((gps_ms / WEEK_MS) as u16, (gps_ms % WEEK_MS) as u32))
}

/// GPS_INPUT for an autopilot that takes the acoustic fix as a GPS (companion mode option);
/// none before the first position fix.
/// - fix_type: 3D while healthy; 2D when a sensor has timed out but the navigator still
///   calls its solution good; NO_FIX when the navigator calls it degraded (a buoy unheard
///   for `stale_range`, a run of rejected ranges).
/// - hdop, vdop: the filter's horizontal and vertical 1-σ errors divided by its 1-σ
///   slant-range error (position error = DOP × range error, the DOP definition), so buoy
///   geometry and time since the last fix both show.
/// - horiz/vert/speed_accuracy: 1-σ from P.
/// - time_week, time_week_ms: GPS time of the estimate from the system clock (UTC +
///   [`GPS_LEAP_SECONDS`]).
/// - satellites_visible: the number of buoys heard within `stale_range` (each a ranging
///   "satellite"); ArduPilot's minimum-satellites check must be set accordingly.
pub fn gps_input(e: &Estimate, ctx: &Context) -> Option<MavMessage> {
    if !ok(e) || !ctx.has_position {
        return None;
    }
    let p = Vector3::new(e.state[X], e.state[Y], e.state[Z]);
    let (lat, lon, _) = ctx.origin.e7_from_ned(&p);
    let (_, _, alt) = ctx.origin.geodetic_from_ned(&p);
    let v = ned_velocity(e);
    let (h, vz) = (horizontal_sigma(e), vertical_sigma(e));
    let uere = ctx.range_sigma.max(1e-3);
    let dop = |s: f64| f((s / uere).clamp(0.01, 99.99));
    // The estimate's age on the bridge clock moves its UNIX time back from now.
    let age_us = (ctx.boot_ms as u64 * 1000).saturating_sub(ctx.est_boot_us);
    let (week, week_ms) = gps_week(ctx.unix_us.saturating_sub(age_us)).unwrap_or((0, 0));
    let fix_type = if ctx.healthy {
        GpsFixType::GPS_FIX_TYPE_3D_FIX
    } else if e.health.ok {
        GpsFixType::GPS_FIX_TYPE_2D_FIX
    } else {
        GpsFixType::GPS_FIX_TYPE_NO_FIX
    };
    Some(MavMessage::GPS_INPUT(GPS_INPUT_DATA {
        time_usec: ctx.est_boot_us,
        gps_id: 0,
        ignore_flags: GpsInputIgnoreFlags::empty(),
        time_week_ms: week_ms,
        time_week: week,
        fix_type,
        lat,
        lon,
        alt: f(alt),
        hdop: dop(h),
        vdop: dop(vz),
        vn: f(v.x),
        ve: f(v.y),
        vd: f(v.z),
        speed_accuracy: f(speed_sigma(e)),
        horiz_accuracy: f(h),
        vert_accuracy: f(vz),
        satellites_visible: ctx.buoys_heard,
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

/// SET_GPS_GLOBAL_ORIGIN for the autopilot `target_system` (companion mode; superseded by a
/// command, but what ArduSub takes).
#[allow(deprecated)]
pub fn set_gps_global_origin(o: &Origin, target_system: u8, usec: u64) -> MavMessage {
    MavMessage::SET_GPS_GLOBAL_ORIGIN(SET_GPS_GLOBAL_ORIGIN_DATA {
        latitude: (o.lat.to_degrees() * 1e7).round() as i32,
        longitude: (o.lon.to_degrees() * 1e7).round() as i32,
        altitude: (o.alt * 1000.0).round() as i32,
        target_system,
        time_usec: usec,
    })
}

/// HOME_POSITION: the local origin (x = y = z = 0), the only fixed point the bridge knows.
pub fn home_position(ctx: &Context) -> MavMessage {
    let o = ctx.origin;
    MavMessage::HOME_POSITION(HOME_POSITION_DATA {
        latitude: (o.lat.to_degrees() * 1e7).round() as i32,
        longitude: (o.lon.to_degrees() * 1e7).round() as i32,
        altitude: (o.alt * 1000.0).round() as i32,
        q: [1.0, 0.0, 0.0, 0.0],
        time_usec: ctx.boot_ms as u64 * 1000,
        ..Default::default()
    })
}

/// SYSTEM_TIME: the system clock and the bridge clock side by side.
pub fn system_time(ctx: &Context) -> MavMessage {
    MavMessage::SYSTEM_TIME(SYSTEM_TIME_DATA {
        time_unix_usec: ctx.unix_us,
        time_boot_ms: ctx.boot_ms,
    })
}

/// EXTENDED_SYS_STATE: no VTOL, and the landed state is not known (a pressure sensor cannot
/// tell the seabed from hovering).
pub fn extended_sys_state() -> MavMessage {
    MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
        vtol_state: MavVtolState::MAV_VTOL_STATE_UNDEFINED,
        landed_state: MavLandedState::MAV_LANDED_STATE_UNDEFINED,
    })
}

/// ESTIMATOR_STATUS: what the solution provides (flags from the navigator's health and the
/// sensors seen), innovation test ratios from the last NIS of each channel group, and 1-σ
/// horizontal (√(Pxx+Pyy)) and vertical (√Pzz) accuracies from P.
pub fn estimator_status(e: &Estimate, ctx: &Context) -> MavMessage {
    let mut flags = EstimatorStatusFlags::empty();
    if ok(e) {
        let seen = |b: MavSysStatusSensor| ctx.sensors.healthy.contains(b);
        if seen(MavSysStatusSensor::MAV_SYS_STATUS_AHRS) {
            flags |= EstimatorStatusFlags::ESTIMATOR_ATTITUDE;
        }
        if seen(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_VISION_POSITION)
            || seen(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_ACCEL)
        {
            flags |= EstimatorStatusFlags::ESTIMATOR_VELOCITY_HORIZ
                | EstimatorStatusFlags::ESTIMATOR_VELOCITY_VERT;
        }
        if seen(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE) {
            flags |= EstimatorStatusFlags::ESTIMATOR_POS_VERT_ABS;
        }
        if ctx.has_position {
            if e.health.ok {
                flags |= EstimatorStatusFlags::ESTIMATOR_POS_HORIZ_REL
                    | EstimatorStatusFlags::ESTIMATOR_POS_HORIZ_ABS;
            } else {
                // Dead reckoning since the last good fix: predicted only.
                flags |= EstimatorStatusFlags::ESTIMATOR_PRED_POS_HORIZ_REL
                    | EstimatorStatusFlags::ESTIMATOR_PRED_POS_HORIZ_ABS;
            }
        } else {
            flags |= EstimatorStatusFlags::ESTIMATOR_CONST_POS_MODE;
        }
        if e.health.consecutive_range_rejections > 0 {
            // The range channel is being rejected: the acoustic counterpart of a GPS glitch.
            flags |= EstimatorStatusFlags::ESTIMATOR_GPS_GLITCH;
        }
    }
    MavMessage::ESTIMATOR_STATUS(ESTIMATOR_STATUS_DATA {
        time_usec: ctx.est_boot_us,
        vel_ratio: f(ctx.ratios.velocity),
        pos_horiz_ratio: f(ctx.ratios.horizontal),
        pos_vert_ratio: f(ctx.ratios.vertical),
        mag_ratio: f(ctx.ratios.heading),
        hagl_ratio: 0.0,
        tas_ratio: 0.0,
        pos_horiz_accuracy: f(horizontal_sigma(e)),
        pos_vert_accuracy: f(vertical_sigma(e)),
        flags,
    })
}

/// SYS_STATUS: which sensors exist (present = enabled: every sensor seen is used) and which
/// have an error, and nothing else — no extended subsystem, no battery (−1 and UINT16_MAX mean
/// "not measured"), no load figure. The health words say "no error" (1) for every bit except a
/// present sensor that timed out: that is MAVLink's definition, and ground stations read the
/// bits literally (MAVProxy announces a fence breach for a cleared geofence health bit even
/// with no fence present). Link losses of every kind ([`LinkCounters::dropped`], kernel
/// receive drops and signing failures included) give drop_rate_comm (in 0.01 % of the frames
/// received) and errors_comm; errors_count1..4 are bad CRC, unknown id, bad payload and
/// signing failures.
pub fn sys_status(ctx: &Context, c: &LinkCounters) -> MavMessage {
    // Every loss, kernel receive drops and signing failures included.
    let drops = c.dropped();
    let total = c.received();
    let rate = if total > 0 {
        (drops as f64 / total as f64 * 10_000.0) as u16
    } else {
        0
    };
    MavMessage::SYS_STATUS(SYS_STATUS_DATA {
        onboard_control_sensors_present: ctx.sensors.present,
        onboard_control_sensors_enabled: ctx.sensors.present,
        onboard_control_sensors_health: MavSysStatusSensor::all()
            - (ctx.sensors.present - ctx.sensors.healthy),
        load: 0,
        voltage_battery: u16::MAX,
        current_battery: -1,
        drop_rate_comm: rate,
        errors_comm: drops.min(u16::MAX as u64) as u16,
        errors_count1: c.bad_crc.min(u16::MAX as u64) as u16,
        errors_count2: c.unknown_id.min(u16::MAX as u64) as u16,
        errors_count3: c.parse_error.min(u16::MAX as u64) as u16,
        errors_count4: c.signing_failures().min(u16::MAX as u64) as u16,
        battery_remaining: -1,
        onboard_control_sensors_present_extended: MavSysStatusSensorExtended::empty(),
        onboard_control_sensors_enabled_extended: MavSysStatusSensorExtended::empty(),
        onboard_control_sensors_health_extended: MavSysStatusSensorExtended::all(),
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

/// AUVNAV_BRIDGE_STATS: every counter of the exit `stats:` line, each in its own field
/// (`restarts` is the core's navigator restarts), saturating at `u32::MAX`.
pub fn stats(boot_ms: u32, l: &LinkCounters, c: &CoreCounters, restarts: u64) -> MavMessage {
    let s = |v: u64| v.min(u32::MAX as u64) as u32;
    MavMessage::AUVNAV_BRIDGE_STATS(AUVNAV_BRIDGE_STATS_DATA {
        time_boot_ms: boot_ms,
        frames_ok: s(l.frames_ok),
        bad_crc: s(l.bad_crc),
        unknown_id: s(l.unknown_id),
        parse_error: s(l.parse_error),
        unsigned_dropped: s(l.unsigned_dropped),
        garbage_bytes: s(l.garbage_bytes),
        measurements: s(c.measurements),
        fused: s(c.fused),
        rejected_decode: s(c.rejected_decode),
        rejected_nav: s(c.rejected_nav),
        tx_frames: s(c.tx_frames),
        tx_errors: s(c.tx_errors),
        bad_signature: s(l.bad_signature),
        replayed: s(l.replayed),
        kernel_drops: s(l.kernel_drops),
        truncated: s(l.truncated),
        duplicates: s(c.duplicates),
        restarts: s(restarts),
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
            covariance: p.into(),
            health: Health {
                ok: true,
                ..Health::default()
            },
            biases: Default::default(),
        }
    }

    fn ctx(o: &Origin) -> Context<'_> {
        Context {
            origin: o,
            boot_ms: 13_000,
            est_boot_us: 12_345_000,
            unix_us: 0,
            sensors: SensorHealth::default(),
            has_position: true,
            healthy: true,
            range_sigma: 0.05,
            buoys_heard: 2,
            ratios: Ratios::default(),
        }
    }

    #[test]
    fn positions_and_velocities_in_mavlink_units_on_one_clock() {
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let ctx = ctx(&o);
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
        let MavMessage::LOCAL_POSITION_NED(l) = local_position_ned(&e, &ctx).unwrap() else {
            panic!()
        };
        let MavMessage::ATTITUDE(a) = attitude(&e, &ctx).unwrap() else {
            panic!()
        };
        // Every time_boot_ms is the estimate's time on the bridge clock.
        assert_eq!(
            (g.time_boot_ms, l.time_boot_ms, a.time_boot_ms),
            (12345, 12345, 12345)
        );
        assert_eq!((l.x, l.y, l.z), (10.0, -5.0, 3.0));
    }

    #[test]
    fn bridge_clock_conversions_saturate_instead_of_wrapping() {
        // A UNIX-time stamp (2026) in seconds: ms do not fit a u32.
        let unix_s = 1.8e9;
        assert_eq!(boot_ms(boot_us(unix_s)), u32::MAX);
        assert_eq!(boot_ms(boot_us(49.0 * 86400.0)), 4_233_600_000);
        assert_eq!(boot_us(-1.0), 0);
        assert_eq!(boot_us(f64::NAN), 0);
        assert_eq!(boot_us(f64::INFINITY), 0);
    }

    #[test]
    fn nothing_positional_before_the_first_fix() {
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let mut c = ctx(&o);
        c.has_position = false;
        let e = est();
        assert!(global_position_int(&e, &c).is_none());
        assert!(local_position_ned(&e, &c).is_none());
        assert!(odometry(&e, &c, true, 0).is_none());
        assert!(gps_input(&e, &c).is_none());
        assert!(attitude(&e, &c).is_some());
    }

    #[test]
    fn odometry_frames_covariance_layout_quality_and_type() {
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let mut c = ctx(&o);
        let e = est();
        let MavMessage::ODOMETRY(od) = odometry(&e, &c, true, 0).unwrap() else {
            panic!()
        };
        assert_eq!(od.frame_id, MavFrame::MAV_FRAME_LOCAL_FRD);
        assert_eq!(od.child_frame_id, MavFrame::MAV_FRAME_BODY_FRD);
        assert_eq!(od.pose_covariance[0], 0.01);
        assert_eq!(od.pose_covariance[1], 0.002); // (x, y)
        assert_eq!(od.pose_covariance[6], 0.01); // (y, y) starts the second row
        assert_eq!(od.time_usec, 12_345_000);
        assert_eq!(
            od.estimator_type,
            MavEstimatorType::MAV_ESTIMATOR_TYPE_GPS_INS
        );
        // σ_h = √0.02 ≈ 0.141 m → 100 / 1.141 ≈ 88.
        assert_eq!(od.quality, 88);
        let MavMessage::ODOMETRY(od) = odometry(&e, &c, false, 0).unwrap() else {
            panic!()
        };
        assert_eq!(od.frame_id, MavFrame::MAV_FRAME_LOCAL_NED);
        // Worse covariance, lower quality; a failed solution is −1.
        let mut wide = est();
        wide.covariance.write()[(X, X)] = 100.0;
        let q = quality(&wide, &c);
        assert!((1..=10).contains(&q), "{q}");
        c.healthy = false;
        assert_eq!(quality(&e, &c), -1);
    }

    #[test]
    fn non_finite_estimates_are_never_sent() {
        let o = Origin::from_deg(0.0, 0.0, 0.0);
        let mut c = ctx(&o);
        let mut e = est();
        e.state[X] = f64::NAN;
        assert!(local_position_ned(&e, &c).is_none());
        assert!(odometry(&e, &c, false, 0).is_none());
        assert!(attitude(&e, &c).is_none());
        assert!(gps_input(&e, &c).is_none());
        c.has_position = false;
        let MavMessage::EKF_STATUS_REPORT(r) = ekf_status_report(&e, &c) else {
            panic!()
        };
        assert!(r.flags.contains(EkfStatusFlags::EKF_UNINITIALIZED));
        let MavMessage::ESTIMATOR_STATUS(s) = estimator_status(&e, &c) else {
            panic!()
        };
        assert!(s.flags.is_empty());
    }

    #[test]
    fn gps_time_counts_leap_seconds_from_the_gps_epoch() {
        // 2017-01-01T00:00:00Z = UNIX 1483228800 = GPS week 1930, 0 d + 18 s into day 0
        // of the week (Sunday 2017-01-01).
        let (w, ms) = gps_week(1_483_228_800_000_000).unwrap();
        assert_eq!((w, ms), (1930, 18_000));
        assert_eq!(
            gps_week(GPS_EPOCH_UNIX_S * 1_000_000 - 18_000_000),
            Some((0, 0))
        );
        assert_eq!(gps_week(0), None);
    }

    #[test]
    fn gps_input_carries_the_fix_its_accuracy_dops_time_and_health() {
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let mut c = ctx(&o);
        c.unix_us = 1_483_228_800_000_000 + 655_000; // 0.655 s after the estimate's time
        let e = est();
        let MavMessage::GPS_INPUT(g) = gps_input(&e, &c).unwrap() else {
            panic!()
        };
        assert_eq!(g.fix_type, GpsFixType::GPS_FIX_TYPE_3D_FIX);
        let h = 0.02f64.sqrt();
        assert!((g.horiz_accuracy as f64 - h).abs() < 1e-6);
        assert!((g.vert_accuracy - 0.1).abs() < 1e-6);
        assert!((g.hdop as f64 - h / 0.05).abs() < 1e-4, "{}", g.hdop);
        assert!((g.vdop - 2.0).abs() < 1e-4, "{}", g.vdop);
        assert_eq!((g.time_week, g.time_week_ms), (1930, 18_000));
        assert_eq!(g.satellites_visible, 2);
        assert_eq!(g.alt, -3.0); // 3 m deep
        assert!((g.ve - 1.0).abs() < 1e-6); // heading east at 1 m/s
        let back = o.ned_from_e7(g.lat, g.lon, 0.0);
        assert!((back.x - 10.0).abs() < 0.02 && (back.y + 5.0).abs() < 0.02);
        // A timed-out sensor: 2D; the navigator degraded: no fix.
        c.healthy = false;
        let MavMessage::GPS_INPUT(g) = gps_input(&e, &c).unwrap() else {
            panic!()
        };
        assert_eq!(g.fix_type, GpsFixType::GPS_FIX_TYPE_2D_FIX);
        let mut bad = est();
        bad.health.ok = false;
        let MavMessage::GPS_INPUT(g) = gps_input(&bad, &c).unwrap() else {
            panic!()
        };
        assert_eq!(g.fix_type, GpsFixType::GPS_FIX_TYPE_NO_FIX);
    }

    #[test]
    fn heartbeat_and_sys_status_claim_no_mode_and_no_invented_subsystem() {
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let mut c = ctx(&o);
        c.sensors = SensorHealth {
            present: MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE,
            healthy: MavSysStatusSensor::empty(),
        };
        let MavMessage::HEARTBEAT(h) = heartbeat(false, &c) else {
            panic!()
        };
        assert_eq!(h.base_mode, MavModeFlag::empty());
        assert_eq!(h.custom_mode, 0);
        assert_eq!(h.mavtype, MavType::MAV_TYPE_SUBMARINE);
        let MavMessage::SYS_STATUS(s) = sys_status(&c, &LinkCounters::default()) else {
            panic!()
        };
        assert_eq!(
            s.onboard_control_sensors_present,
            MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
        );
        assert!(!s
            .onboard_control_sensors_present
            .contains(MavSysStatusSensor::MAV_SYS_STATUS_GEOFENCE));
        assert!(s.onboard_control_sensors_present_extended.is_empty());
        assert!(s.onboard_control_sensors_enabled_extended.is_empty());
        let lossy = LinkCounters {
            frames_ok: 900,
            bad_crc: 40,
            kernel_drops: 50,
            bad_signature: 10,
            ..Default::default()
        };
        let MavMessage::SYS_STATUS(l) = sys_status(&c, &lossy) else {
            panic!()
        };
        assert_eq!(
            (l.drop_rate_comm, l.errors_comm, l.errors_count4),
            (1000, 100, 10)
        );
        // Health: the timed-out pressure sensor has an error; nothing else does.
        assert!(!s
            .onboard_control_sensors_health
            .contains(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE));
        assert!(s
            .onboard_control_sensors_health
            .contains(MavSysStatusSensor::MAV_SYS_STATUS_GEOFENCE));
    }

    #[test]
    fn estimator_status_from_health_nis_and_covariance() {
        let o = Origin::from_deg(44.58, 33.46, 0.0);
        let mut c = ctx(&o);
        c.sensors.healthy = MavSysStatusSensor::MAV_SYS_STATUS_AHRS
            | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
            | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_VISION_POSITION;
        c.ratios.horizontal = 0.3;
        let e = est();
        let MavMessage::ESTIMATOR_STATUS(s) = estimator_status(&e, &c) else {
            panic!()
        };
        assert!(s.flags.contains(
            EstimatorStatusFlags::ESTIMATOR_ATTITUDE
                | EstimatorStatusFlags::ESTIMATOR_POS_HORIZ_ABS
                | EstimatorStatusFlags::ESTIMATOR_POS_VERT_ABS
                | EstimatorStatusFlags::ESTIMATOR_VELOCITY_HORIZ
        ));
        assert_eq!(s.pos_horiz_ratio, 0.3);
        assert!((s.pos_horiz_accuracy as f64 - 0.02f64.sqrt()).abs() < 1e-6);
        assert!((s.pos_vert_accuracy - 0.1).abs() < 1e-6);
        let mut degraded = est();
        degraded.health.ok = false;
        degraded.health.consecutive_range_rejections = 2;
        let MavMessage::ESTIMATOR_STATUS(s) = estimator_status(&degraded, &c) else {
            panic!()
        };
        assert!(!s
            .flags
            .contains(EstimatorStatusFlags::ESTIMATOR_POS_HORIZ_ABS));
        assert!(s.flags.contains(
            EstimatorStatusFlags::ESTIMATOR_PRED_POS_HORIZ_ABS
                | EstimatorStatusFlags::ESTIMATOR_GPS_GLITCH
        ));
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

    /// Every counter in its own field: distinct values, none summed into another, and the
    /// extension fields survive framing and parsing (mavlink-bindgen with extensions).
    #[test]
    fn stats_carries_every_counter_in_its_own_field() {
        let l = LinkCounters {
            frames_ok: 1,
            bad_crc: 2,
            unknown_id: 3,
            parse_error: 4,
            unsigned_dropped: 5,
            bad_signature: 6,
            replayed: 7,
            kernel_drops: 8,
            garbage_bytes: 9,
            truncated: 10,
        };
        let c = CoreCounters {
            measurements: 11,
            fused: 12,
            rejected_decode: 13,
            rejected_nav: 14,
            duplicates: 15,
            tx_frames: 16,
            tx_errors: u64::MAX,
        };
        let msg = stats(17, &l, &c, 18);
        let mut buf = [0u8; crate::framing::MAX_FRAME];
        let hdr = mavlink_core::MavHeader {
            system_id: 1,
            component_id: 1,
            sequence: 0,
        };
        let n = crate::framing::encode_v2(hdr, &msg, None, &mut buf);
        let mut frames = Vec::new();
        crate::framing::FrameParser::new()
            .push_datagram(&buf[..n], None, &mut |f| frames.push(f.msg));
        let [MavMessage::AUVNAV_BRIDGE_STATS(s)] = frames.as_slice() else {
            panic!("{frames:?}")
        };
        let got = [
            s.frames_ok,
            s.bad_crc,
            s.unknown_id,
            s.parse_error,
            s.unsigned_dropped,
            s.bad_signature,
            s.replayed,
            s.kernel_drops,
            s.garbage_bytes,
            s.truncated,
            s.measurements,
            s.fused,
            s.rejected_decode,
            s.rejected_nav,
            s.duplicates,
            s.tx_frames,
            s.time_boot_ms,
            s.restarts,
        ];
        assert_eq!(
            got,
            [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18]
        );
        assert_eq!(s.tx_errors, u32::MAX, "saturates");
    }
}
