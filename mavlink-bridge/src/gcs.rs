//! The few answers a ground station waits for when it meets a vehicle, so QGroundControl's
//! connection sequence completes instead of timing out: AUTOPILOT_VERSION (asked by
//! MAV_CMD_REQUEST_MESSAGE or MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES), an empty parameter list
//! (one read-only parameter, AUVNAV_VERSION), an empty mission, and a COMMAND_ACK
//! (UNSUPPORTED) for every other command addressed to the bridge. Standalone mode only.

use auvnav_mavlink_dialect::auvnav::*;

const VERSION_PARAM: &str = "AUVNAV_VERSION";

fn for_us(target_system: u8, target_component: u8, sysid: u8, compid: u8) -> bool {
    (target_system == sysid || target_system == 0)
        && (target_component == compid || target_component == 0)
}

fn version_param() -> MavMessage {
    MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
        param_value: 1.0,
        param_count: 1,
        param_index: 0,
        param_id: VERSION_PARAM.into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    })
}

fn autopilot_version() -> MavMessage {
    let v = env!("CARGO_PKG_VERSION");
    let mut parts = v.split('.').map(|p| p.parse::<u32>().unwrap_or(0));
    let (ma, mi, pa) = (
        parts.next().unwrap_or(0),
        parts.next().unwrap_or(0),
        parts.next().unwrap_or(0),
    );
    MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
        capabilities: MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2,
        // FIRMWARE_VERSION_TYPE_OFFICIAL (255) in the low byte.
        flight_sw_version: (ma << 24) | (mi << 16) | (pa << 8) | 255,
        ..Default::default()
    })
}

/// Answers to `msg` from `from_sys`/`from_comp`, pushed onto `out`.
/// (MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES is superseded but older ground stations still send it.)
#[allow(deprecated)]
pub fn answer(
    msg: &MavMessage,
    sysid: u8,
    compid: u8,
    from_sys: u8,
    from_comp: u8,
    out: &mut Vec<MavMessage>,
) {
    match msg {
        MavMessage::COMMAND_LONG(c)
            if for_us(c.target_system, c.target_component, sysid, compid) =>
        {
            let wants_version = matches!(c.command, MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES)
                || (matches!(c.command, MavCmd::MAV_CMD_REQUEST_MESSAGE) && c.param1 == 148.0);
            if wants_version {
                out.push(autopilot_version());
            }
            out.push(MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
                command: c.command,
                result: if wants_version {
                    MavResult::MAV_RESULT_ACCEPTED
                } else {
                    MavResult::MAV_RESULT_UNSUPPORTED
                },
                progress: 0,
                result_param2: 0,
                target_system: from_sys,
                target_component: from_comp,
            }));
        }
        MavMessage::PARAM_REQUEST_LIST(p)
            if for_us(p.target_system, p.target_component, sysid, compid) =>
        {
            out.push(version_param());
        }
        MavMessage::PARAM_REQUEST_READ(p)
            if for_us(p.target_system, p.target_component, sysid, compid) =>
        {
            let name = p.param_id.to_str().unwrap_or("").trim_end_matches('\0');
            if p.param_index == 0 || name == VERSION_PARAM {
                out.push(version_param());
            }
        }
        MavMessage::MISSION_REQUEST_LIST(m)
            if for_us(m.target_system, m.target_component, sysid, compid) =>
        {
            out.push(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: 0,
                target_system: from_sys,
                target_component: from_comp,
                mission_type: m.mission_type,
                opaque_id: 0,
            }));
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ground_station_requests_get_answers_only_when_addressed_to_us() {
        let mut out = Vec::new();
        let req = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            param1: 148.0,
            target_system: 1,
            target_component: 1,
            ..Default::default()
        });
        answer(&req, 1, 1, 255, 190, &mut out);
        assert!(matches!(out[0], MavMessage::AUTOPILOT_VERSION(_)));
        assert!(
            matches!(&out[1], MavMessage::COMMAND_ACK(a) if a.result == MavResult::MAV_RESULT_ACCEPTED && a.target_system == 255)
        );
        out.clear();
        answer(&req, 2, 1, 255, 190, &mut out);
        assert!(out.is_empty());
        let arm = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            target_system: 1,
            target_component: 1,
            ..Default::default()
        });
        answer(&arm, 1, 1, 255, 190, &mut out);
        assert!(
            matches!(&out[0], MavMessage::COMMAND_ACK(a) if a.result == MavResult::MAV_RESULT_UNSUPPORTED)
        );
        out.clear();
        answer(
            &MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
                target_system: 1,
                target_component: 0,
            }),
            1,
            1,
            255,
            190,
            &mut out,
        );
        assert!(matches!(&out[0], MavMessage::PARAM_VALUE(p) if p.param_count == 1));
        out.clear();
        answer(
            &MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
                target_system: 1,
                target_component: 1,
                mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
            }),
            1,
            1,
            255,
            190,
            &mut out,
        );
        assert!(matches!(&out[0], MavMessage::MISSION_COUNT(m) if m.count == 0));
    }
}
