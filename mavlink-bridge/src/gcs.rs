//! The microservices a ground station (QGroundControl, MAVProxy, MAVSDK) speaks to a vehicle,
//! answered so that nothing it sends on connect is retried forever:
//!
//! - commands, as COMMAND_LONG or COMMAND_INT alike, always acknowledged: REQUEST_MESSAGE
//!   (any message the bridge produces), GET_HOME_POSITION, REQUEST_AUTOPILOT_CAPABILITIES,
//!   REQUEST_PROTOCOL_VERSION, SET_MESSAGE_INTERVAL / GET_MESSAGE_INTERVAL; every other
//!   command is UNSUPPORTED;
//! - parameters ([`crate::params`]): PARAM_REQUEST_LIST, PARAM_REQUEST_READ by name or index,
//!   PARAM_SET (handed to the core, which validates, applies and echoes), PARAM_ERROR for an
//!   unknown name or index;
//! - missions: an empty list for MISSION_REQUEST_LIST of every mission type, MISSION_ACK
//!   UNSUPPORTED for uploads (MISSION_COUNT) and MISSION_CLEAR_ALL;
//! - TIMESYNC and PING replies, an FTP NAK (the bridge has no file system to offer),
//!   REQUEST_DATA_STREAM for the legacy stream rates.
//!
//! In companion mode only requests addressed to the bridge's own component are answered
//! (the autopilot answers the broadcasts), and missions are the autopilot's.

// PING, REQUEST_DATA_STREAM and PROTOCOL_VERSION are superseded, and ground stations still send
// or ask for them.
#![allow(deprecated)]

use std::time::Instant;

use auvnav_mavlink_dialect::auvnav::*;
use mavlink_core::MessageData;

use crate::config::Config;
use crate::params;
use crate::schedule::Schedule;

/// The bridge on the network.
#[derive(Debug, Clone, Copy)]
pub struct Me {
    /// Our system id.
    pub sysid: u8,
    /// Our component id.
    pub compid: u8,
    /// Companion mode (beside an autopilot).
    pub companion: bool,
}

/// The sender of a request.
#[derive(Debug, Clone, Copy)]
pub struct Peer {
    /// System id.
    pub sysid: u8,
    /// Component id.
    pub compid: u8,
}

/// A PARAM_SET for the core to validate and apply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSet {
    /// Parameter index in [`params::PARAMS`].
    pub index: usize,
    /// Requested value.
    pub value: f32,
    /// Who asked (PARAM_ERROR goes back to them).
    pub from: (u8, u8),
}

/// What the rest of the bridge provides to the services.
pub struct Env<'a> {
    /// Configuration in use (parameter values, group rates).
    pub cfg: &'a Config,
    /// Periodic messages.
    pub schedule: &'a mut Schedule,
    /// Now.
    pub now: Instant,
    /// Now on the bridge clock, ns (TIMESYNC).
    pub boot_ns: i64,
    /// The message with this id as the bridge would send it now, if it has one.
    pub produce: &'a dyn Fn(u32) -> Option<MavMessage>,
}

impl Me {
    /// True when a request with these targets is for us: our system (or broadcast) and our
    /// component (or broadcast, except in companion mode where broadcasts are the autopilot's).
    fn addressed(&self, target_system: u8, target_component: u8) -> bool {
        (target_system == self.sysid || target_system == 0)
            && (target_component == self.compid || (target_component == 0 && !self.companion))
    }
}

/// A command, from COMMAND_LONG or COMMAND_INT (whose x, y, z no command here uses).
struct Command {
    command: MavCmd,
    param: [f32; 4],
}

const PROTOCOL_VERSION: u16 = 200;

fn autopilot_version() -> MavMessage {
    let v = env!("CARGO_PKG_VERSION");
    let mut parts = v.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
    let (ma, mi, pa) = (
        parts.next().unwrap_or(0),
        parts.next().unwrap_or(0),
        parts.next().unwrap_or(0),
    );
    MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
        capabilities: MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT,
        // FIRMWARE_VERSION_TYPE_OFFICIAL (255) in the low byte.
        flight_sw_version: (ma << 24) | (mi << 16) | (pa << 8) | 255,
        ..Default::default()
    })
}

fn protocol_version() -> MavMessage {
    MavMessage::PROTOCOL_VERSION(PROTOCOL_VERSION_DATA {
        version: PROTOCOL_VERSION,
        min_version: 100,
        max_version: PROTOCOL_VERSION,
        ..Default::default()
    })
}

fn ack(command: MavCmd, result: MavResult, to: Peer) -> MavMessage {
    MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
        command,
        result,
        progress: 0,
        result_param2: 0,
        target_system: to.sysid,
        target_component: to.compid,
    })
}

/// PARAM_ERROR for a request of `id`/`index` from `to`.
pub fn param_error(id: &str, index: i16, error: MavParamError, to: (u8, u8)) -> MavMessage {
    let mut name = id.to_string();
    name.truncate(16);
    MavMessage::PARAM_ERROR(PARAM_ERROR_DATA {
        param_index: index,
        target_system: to.0,
        target_component: to.1,
        param_id: name.as_str().into(),
        error,
    })
}

fn param_name(id: &mavlink_core::types::CharArray<16>) -> String {
    id.to_str().unwrap_or("").trim_end_matches('\0').to_string()
}

/// One message the bridge can produce by id, for REQUEST_MESSAGE (None: not ours).
fn requested(id: u32, env: &Env) -> Option<MavMessage> {
    match id {
        AUTOPILOT_VERSION_DATA::ID => Some(autopilot_version()),
        PROTOCOL_VERSION_DATA::ID => Some(protocol_version()),
        _ => (env.produce)(id),
    }
}

fn command(c: &Command, from: Peer, env: &mut Env, out: &mut Vec<MavMessage>) {
    use MavCmd::*;
    use MavResult::*;
    let mut then: Option<MavMessage> = None;
    let result = match c.command {
        MAV_CMD_REQUEST_MESSAGE => {
            let id = c.param[0];
            if id.is_finite() && id >= 0.0 && id.fract() == 0.0 {
                match requested(id as u32, env) {
                    Some(m) => {
                        then = Some(m);
                        MAV_RESULT_ACCEPTED
                    }
                    // One of ours that has nothing to say yet (no estimate before the first fix).
                    None if env.schedule.has(id as u32) => MAV_RESULT_TEMPORARILY_REJECTED,
                    None => MAV_RESULT_UNSUPPORTED,
                }
            } else {
                MAV_RESULT_DENIED
            }
        }
        MAV_CMD_GET_HOME_POSITION => {
            then = (env.produce)(HOME_POSITION_DATA::ID);
            MAV_RESULT_ACCEPTED
        }
        MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES => {
            then = Some(autopilot_version());
            MAV_RESULT_ACCEPTED
        }
        MAV_CMD_REQUEST_PROTOCOL_VERSION => {
            then = Some(protocol_version());
            MAV_RESULT_ACCEPTED
        }
        MAV_CMD_SET_MESSAGE_INTERVAL => {
            let (id, us) = (c.param[0], c.param[1]);
            let valid = id.is_finite() && id >= 0.0 && us.is_finite() && us >= -1.0;
            if !valid {
                MAV_RESULT_DENIED
            } else if !env.schedule.has(id as u32) {
                MAV_RESULT_UNSUPPORTED
            } else if env.schedule.set_interval(
                id as u32,
                us.min(i32::MAX as f32) as i32,
                &env.cfg.rates,
                env.now,
            ) {
                MAV_RESULT_ACCEPTED
            } else {
                MAV_RESULT_DENIED
            }
        }
        MAV_CMD_GET_MESSAGE_INTERVAL => {
            let id = c.param[0];
            if id.is_finite() && id >= 0.0 && id <= u16::MAX as f32 {
                then = Some(MavMessage::MESSAGE_INTERVAL(MESSAGE_INTERVAL_DATA {
                    interval_us: env.schedule.interval_us(id as u32),
                    message_id: id as u16,
                }));
                MAV_RESULT_ACCEPTED
            } else {
                MAV_RESULT_DENIED
            }
        }
        _ => MAV_RESULT_UNSUPPORTED,
    };
    // The answer first, then the ack (a client waiting for the ack has its answer by then).
    out.extend(then);
    out.push(ack(c.command, result, from));
}

/// MAVLink FTP: a NAK with UnknownCommand for every request (header: seq u16, session,
/// opcode, size, req_opcode, burst_complete, padding, offset u32, then data).
fn ftp_nak(req: &FILE_TRANSFER_PROTOCOL_DATA, from: Peer) -> MavMessage {
    const NAK: u8 = 129;
    const ERR_UNKNOWN_COMMAND: u8 = 7;
    let p = &req.payload;
    let seq = u16::from_le_bytes([p[0], p[1]]).wrapping_add(1);
    let mut payload = [0u8; 251];
    payload[0..2].copy_from_slice(&seq.to_le_bytes());
    payload[2] = p[2]; // session
    payload[3] = NAK;
    payload[4] = 1; // size of data
    payload[5] = p[3]; // the request's opcode
    payload[12] = ERR_UNKNOWN_COMMAND;
    MavMessage::FILE_TRANSFER_PROTOCOL(FILE_TRANSFER_PROTOCOL_DATA {
        target_network: 0,
        target_system: from.sysid,
        target_component: from.compid,
        payload,
    })
}

/// Answers `msg` from `from`, pushing replies onto `out`; a PARAM_SET is returned for the core.
pub fn answer(
    msg: &MavMessage,
    me: Me,
    from: Peer,
    env: &mut Env,
    out: &mut Vec<MavMessage>,
) -> Option<ParamSet> {
    if from.sysid == me.sysid && from.compid == me.compid {
        return None; // our own frames routed back
    }
    let missions = !me.companion;
    match msg {
        MavMessage::COMMAND_LONG(c) if me.addressed(c.target_system, c.target_component) => {
            let cmd = Command {
                command: c.command,
                param: [c.param1, c.param2, c.param3, c.param4],
            };
            command(&cmd, from, env, out);
        }
        MavMessage::COMMAND_INT(c) if me.addressed(c.target_system, c.target_component) => {
            let cmd = Command {
                command: c.command,
                param: [c.param1, c.param2, c.param3, c.param4],
            };
            command(&cmd, from, env, out);
        }
        MavMessage::PARAM_REQUEST_LIST(p) if me.addressed(p.target_system, p.target_component) => {
            for i in 0..params::PARAMS.len() {
                out.push(MavMessage::PARAM_VALUE(params::value(env.cfg, i)));
            }
        }
        MavMessage::PARAM_REQUEST_READ(p) if me.addressed(p.target_system, p.target_component) => {
            let name = param_name(&p.param_id);
            match params::find(&name, p.param_index) {
                Ok(i) => out.push(MavMessage::PARAM_VALUE(params::value(env.cfg, i))),
                Err(e) => out.push(param_error(
                    &name,
                    p.param_index,
                    e.code(),
                    (from.sysid, from.compid),
                )),
            }
        }
        MavMessage::PARAM_SET(p) if me.addressed(p.target_system, p.target_component) => {
            let name = param_name(&p.param_id);
            match params::index_of(&name) {
                Some(index) => {
                    return Some(ParamSet {
                        index,
                        value: p.param_value,
                        from: (from.sysid, from.compid),
                    })
                }
                None => out.push(param_error(
                    &name,
                    -1,
                    MavParamError::MAV_PARAM_ERROR_DOES_NOT_EXIST,
                    (from.sysid, from.compid),
                )),
            }
        }
        MavMessage::MISSION_REQUEST_LIST(m)
            if missions && me.addressed(m.target_system, m.target_component) =>
        {
            out.push(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: 0,
                target_system: from.sysid,
                target_component: from.compid,
                mission_type: m.mission_type,
                opaque_id: 0,
            }));
        }
        MavMessage::MISSION_COUNT(m)
            if missions && me.addressed(m.target_system, m.target_component) =>
        {
            out.push(mission_unsupported(m.mission_type, from));
        }
        MavMessage::MISSION_CLEAR_ALL(m)
            if missions && me.addressed(m.target_system, m.target_component) =>
        {
            out.push(mission_unsupported(m.mission_type, from));
        }
        // A request (tc1 = 0) gets our time in tc1 and its own ts1 back.
        MavMessage::TIMESYNC(t)
            if t.tc1 == 0
                && (t.target_system == 0 || me.addressed(t.target_system, t.target_component)) =>
        {
            out.push(MavMessage::TIMESYNC(TIMESYNC_DATA {
                tc1: env.boot_ns,
                ts1: t.ts1,
                target_system: from.sysid,
                target_component: from.compid,
            }));
        }
        // A ping request is addressed to everyone (0, 0); a reply names its requester.
        MavMessage::PING(p) if p.target_system == 0 && p.target_component == 0 => {
            out.push(MavMessage::PING(PING_DATA {
                time_usec: p.time_usec,
                seq: p.seq,
                target_system: from.sysid,
                target_component: from.compid,
            }));
        }
        MavMessage::FILE_TRANSFER_PROTOCOL(f)
            if (f.target_system == me.sysid || f.target_system == 0)
                && (f.target_component == me.compid
                    || (f.target_component == 0 && !me.companion)) =>
        {
            out.push(ftp_nak(f, from));
        }
        MavMessage::REQUEST_DATA_STREAM(r) if me.addressed(r.target_system, r.target_component) => {
            env.schedule.set_stream(
                r.req_stream_id,
                r.req_message_rate,
                r.start_stop != 0,
                &env.cfg.rates,
                env.now,
            );
        }
        _ => {}
    }
    None
}

fn mission_unsupported(mission_type: MavMissionType, to: Peer) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: to.sysid,
        target_component: to.compid,
        mavtype: MavMissionResult::MAV_MISSION_UNSUPPORTED,
        mission_type,
        opaque_id: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ME: Me = Me {
        sysid: 1,
        compid: 1,
        companion: false,
    };
    const GCS: Peer = Peer {
        sysid: 255,
        compid: 190,
    };

    fn run(msg: MavMessage, me: Me) -> (Vec<MavMessage>, Option<ParamSet>, Schedule) {
        let cfg = Config::default();
        let now = Instant::now();
        let mut schedule = Schedule::new(&cfg, now);
        let produce = |id: u32| match id {
            HOME_POSITION_DATA::ID => Some(MavMessage::HOME_POSITION(Default::default())),
            _ => None,
        };
        let mut env = Env {
            cfg: &cfg,
            schedule: &mut schedule,
            now,
            boot_ns: 42,
            produce: &produce,
        };
        let mut out = Vec::new();
        let set = answer(&msg, me, GCS, &mut env, &mut out);
        (out, set, schedule)
    }

    fn long(command: MavCmd, p1: f32, p2: f32) -> MavMessage {
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command,
            param1: p1,
            param2: p2,
            target_system: 1,
            target_component: 1,
            ..Default::default()
        })
    }

    fn acked(out: &[MavMessage]) -> MavResult {
        match out.last().unwrap() {
            MavMessage::COMMAND_ACK(a) => {
                assert_eq!((a.target_system, a.target_component), (255, 190));
                a.result
            }
            m => panic!("not an ack: {m:?}"),
        }
    }

    #[test]
    fn commands_long_and_int_are_acked_alike_and_only_when_addressed_to_us() {
        let (out, _, _) = run(long(MavCmd::MAV_CMD_REQUEST_MESSAGE, 148.0, 0.0), ME);
        assert_eq!(acked(&out), MavResult::MAV_RESULT_ACCEPTED);
        assert!(matches!(out[0], MavMessage::AUTOPILOT_VERSION(_)));
        let int = MavMessage::COMMAND_INT(COMMAND_INT_DATA {
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            param1: HOME_POSITION_DATA::ID as f32,
            target_system: 1,
            target_component: 0,
            ..Default::default()
        });
        let (out, _, _) = run(int, ME);
        assert_eq!(acked(&out), MavResult::MAV_RESULT_ACCEPTED);
        assert!(matches!(out[0], MavMessage::HOME_POSITION(_)));
        let (out, _, _) = run(long(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, 1.0, 0.0), ME);
        assert_eq!(acked(&out), MavResult::MAV_RESULT_UNSUPPORTED);
        assert_eq!(out.len(), 1);
        // Another system, or a broadcast component in companion mode: not ours.
        let other = Me { sysid: 2, ..ME };
        assert!(
            run(long(MavCmd::MAV_CMD_REQUEST_MESSAGE, 148.0, 0.0), other)
                .0
                .is_empty()
        );
        let companion = Me {
            compid: 197,
            companion: true,
            ..ME
        };
        let broadcast = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            target_system: 1,
            target_component: 0,
            ..Default::default()
        });
        assert!(run(broadcast, companion).0.is_empty());
        // A message we send but have nothing for yet; one we never send.
        let (out, _, _) = run(long(MavCmd::MAV_CMD_REQUEST_MESSAGE, 33.0, 0.0), ME);
        assert_eq!(acked(&out), MavResult::MAV_RESULT_TEMPORARILY_REJECTED);
        let (out, _, _) = run(long(MavCmd::MAV_CMD_REQUEST_MESSAGE, 9999.0, 0.0), ME);
        assert_eq!(acked(&out), MavResult::MAV_RESULT_UNSUPPORTED);
    }

    #[test]
    fn message_intervals_are_set_and_read_back() {
        let (out, _, s) = run(
            long(MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, 33.0, 250_000.0),
            ME,
        );
        assert_eq!(acked(&out), MavResult::MAV_RESULT_ACCEPTED);
        assert_eq!(s.interval_us(33), 250_000);
        let (out, _, _) = run(
            long(MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, 9999.0, 250_000.0),
            ME,
        );
        assert_eq!(acked(&out), MavResult::MAV_RESULT_UNSUPPORTED);
        let (out, _, _) = run(long(MavCmd::MAV_CMD_GET_MESSAGE_INTERVAL, 0.0, 0.0), ME);
        assert_eq!(acked(&out), MavResult::MAV_RESULT_ACCEPTED);
        assert!(
            matches!(&out[0], MavMessage::MESSAGE_INTERVAL(m) if m.message_id == 0 && m.interval_us == 1_000_000)
        );
    }

    #[test]
    fn parameters_list_read_set_and_errors() {
        let (out, _, _) = run(
            MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
                target_system: 1,
                target_component: 0,
            }),
            ME,
        );
        assert_eq!(out.len(), params::PARAMS.len());
        let read = |name: &str, index: i16| {
            MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                param_index: index,
                target_system: 1,
                target_component: 1,
                param_id: name.into(),
            })
        };
        let (out, _, _) = run(read("NAV_GATE_SIGMA", -1), ME);
        assert!(
            matches!(&out[0], MavMessage::PARAM_VALUE(v) if v.param_value == 5.0 && v.param_index == 1)
        );
        let (out, _, _) = run(read("", 2), ME);
        assert!(matches!(&out[0], MavMessage::PARAM_VALUE(v) if v.param_index == 2));
        let (out, _, _) = run(read("NO_SUCH_PARAM", -1), ME);
        assert!(
            matches!(&out[0], MavMessage::PARAM_ERROR(e) if e.error == MavParamError::MAV_PARAM_ERROR_DOES_NOT_EXIST && e.target_system == 255)
        );
        let set = |name: &str, v: f32| {
            MavMessage::PARAM_SET(PARAM_SET_DATA {
                param_value: v,
                target_system: 1,
                target_component: 1,
                param_id: name.into(),
                param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
            })
        };
        let (out, s, _) = run(set("NAV_GATE_SIGMA", 3.0), ME);
        assert!(out.is_empty());
        assert_eq!(
            s,
            Some(ParamSet {
                index: 1,
                value: 3.0,
                from: (255, 190)
            })
        );
        let (out, s, _) = run(set("NOPE", 3.0), ME);
        assert!(s.is_none());
        assert!(matches!(&out[0], MavMessage::PARAM_ERROR(e) if e.param_index == -1));
    }

    #[test]
    fn missions_time_ping_and_ftp_get_their_answers() {
        let (out, _, _) = run(
            MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: 3,
                target_system: 1,
                target_component: 1,
                mission_type: MavMissionType::MAV_MISSION_TYPE_FENCE,
                opaque_id: 0,
            }),
            ME,
        );
        assert!(
            matches!(&out[0], MavMessage::MISSION_ACK(a) if a.mavtype == MavMissionResult::MAV_MISSION_UNSUPPORTED && a.mission_type == MavMissionType::MAV_MISSION_TYPE_FENCE)
        );
        let (out, _, _) = run(
            MavMessage::MISSION_CLEAR_ALL(MISSION_CLEAR_ALL_DATA {
                target_system: 1,
                target_component: 1,
                mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
            }),
            ME,
        );
        assert!(matches!(&out[0], MavMessage::MISSION_ACK(_)));
        for t in [
            MavMissionType::MAV_MISSION_TYPE_MISSION,
            MavMissionType::MAV_MISSION_TYPE_FENCE,
            MavMissionType::MAV_MISSION_TYPE_RALLY,
        ] {
            let (out, _, _) = run(
                MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
                    target_system: 1,
                    target_component: 1,
                    mission_type: t,
                }),
                ME,
            );
            assert!(
                matches!(&out[0], MavMessage::MISSION_COUNT(m) if m.count == 0 && m.mission_type == t)
            );
        }
        let (out, _, _) = run(
            MavMessage::TIMESYNC(TIMESYNC_DATA {
                tc1: 0,
                ts1: 7,
                target_system: 0,
                target_component: 0,
            }),
            ME,
        );
        assert!(matches!(&out[0], MavMessage::TIMESYNC(t) if t.tc1 == 42 && t.ts1 == 7));
        // A TIMESYNC reply (tc1 ≠ 0) is not answered.
        let (out, _, _) = run(
            MavMessage::TIMESYNC(TIMESYNC_DATA {
                tc1: 5,
                ts1: 7,
                ..Default::default()
            }),
            ME,
        );
        assert!(out.is_empty());
        let (out, _, _) = run(
            MavMessage::PING(PING_DATA {
                time_usec: 11,
                seq: 3,
                target_system: 0,
                target_component: 0,
            }),
            ME,
        );
        assert!(
            matches!(&out[0], MavMessage::PING(p) if p.seq == 3 && p.time_usec == 11 && p.target_system == 255)
        );
        let mut payload = [0u8; 251];
        payload[0] = 9; // seq 9
        payload[3] = 3; // ListDirectory
        let (out, _, _) = run(
            MavMessage::FILE_TRANSFER_PROTOCOL(FILE_TRANSFER_PROTOCOL_DATA {
                target_network: 0,
                target_system: 1,
                target_component: 1,
                payload,
            }),
            ME,
        );
        let MavMessage::FILE_TRANSFER_PROTOCOL(n) = &out[0] else {
            panic!("{out:?}")
        };
        assert_eq!(
            (n.payload[0], n.payload[3], n.payload[5], n.payload[12]),
            (10, 129, 3, 7)
        );
    }
}
