//! Bridge configuration: link strings from the CLI and the TOML file (ids, buoys, rates,
//! water properties, timeouts, filter tuning). Every field has a default so a bridge runs with
//! no file at all against the `simulate` defaults.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use auvnav_model::nav::NavConfig;
use auvnav_model::validate::ConfigError as Invalid;
use serde::{Deserialize, Serialize};

/// Why a configuration or link string was refused; the message names the value.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// A `--input`/`--output` string that is not `kind:address`.
    #[error("bad link `{link}`: {why}")]
    Link {
        /// The string as given.
        link: String,
        /// What is expected.
        why: String,
    },
    /// TOML syntax, unknown key or wrong type.
    #[error("config {path}: {msg}")]
    Parse {
        /// File.
        path: String,
        /// Parser message (names the key).
        msg: String,
    },
    /// A value out of range: the model's error type, naming the dotted key, the value as
    /// read and what is allowed.
    #[error("config: {0}")]
    Invalid(#[from] auvnav_model::validate::ConfigError),
    /// The file could not be read.
    #[error("config {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
}

/// One transport endpoint, parsed from `udpin:HOST:PORT`, `udpout:…`, `tcpin:…`, `tcpout:…`,
/// `serial:DEVICE:BAUD`, `stdin` or `stdout`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum LinkSpec {
    /// Listen for UDP datagrams; reply to every peer that has written.
    UdpIn(SocketAddr),
    /// Send UDP datagrams to a fixed peer (and read what it sends back).
    UdpOut(SocketAddr),
    /// Accept any number of TCP clients.
    TcpIn(SocketAddr),
    /// Connect to a TCP server, reconnecting with back-off.
    TcpOut(SocketAddr),
    /// A serial device at a baud rate.
    Serial(PathBuf, u32),
    /// Read frames from standard input (for `auvnav-bridge simulate | auvnav-bridge`).
    Stdin,
    /// Write frames to standard output.
    Stdout,
}

impl std::fmt::Display for LinkSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LinkSpec::UdpIn(a) => write!(f, "udpin:{a}"),
            LinkSpec::UdpOut(a) => write!(f, "udpout:{a}"),
            LinkSpec::TcpIn(a) => write!(f, "tcpin:{a}"),
            LinkSpec::TcpOut(a) => write!(f, "tcpout:{a}"),
            LinkSpec::Serial(p, b) => write!(f, "serial:{}:{b}", p.display()),
            LinkSpec::Stdin => write!(f, "stdin"),
            LinkSpec::Stdout => write!(f, "stdout"),
        }
    }
}

impl std::str::FromStr for LinkSpec {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Self, ConfigError> {
        let bad = |why: &str| ConfigError::Link {
            link: s.to_string(),
            why: why.to_string(),
        };
        if s == "stdin" || s == "-" {
            return Ok(LinkSpec::Stdin);
        }
        if s == "stdout" {
            return Ok(LinkSpec::Stdout);
        }
        let (kind, rest) = s.split_once(':').ok_or_else(|| {
            bad("expected udpin:|udpout:|tcpin:|tcpout:|serial: followed by an address")
        })?;
        let addr = || -> Result<SocketAddr, ConfigError> {
            use std::net::ToSocketAddrs;
            let mut it = rest
                .to_socket_addrs()
                .map_err(|e| bad(&format!("address `{rest}`: {e} (want HOST:PORT)")))?;
            it.next()
                .ok_or_else(|| bad(&format!("address `{rest}` resolves to nothing")))
        };
        match kind {
            "udpin" => Ok(LinkSpec::UdpIn(addr()?)),
            "udpout" | "udp" => Ok(LinkSpec::UdpOut(addr()?)),
            "tcpin" => Ok(LinkSpec::TcpIn(addr()?)),
            "tcpout" | "tcp" => Ok(LinkSpec::TcpOut(addr()?)),
            "serial" => {
                let (dev, baud) = rest
                    .rsplit_once(':')
                    .ok_or_else(|| bad("want serial:DEVICE:BAUD"))?;
                let baud: u32 = baud
                    .parse()
                    .map_err(|_| bad(&format!("baud `{baud}` is not a number")))?;
                if dev.is_empty() || baud == 0 {
                    return Err(bad("want serial:DEVICE:BAUD with a device and a baud > 0"));
                }
                Ok(LinkSpec::Serial(PathBuf::from(dev), baud))
            }
            other => Err(bad(&format!(
                "unknown link kind `{other}` (udpin, udpout, tcpin, tcpout, serial, stdin, stdout)"
            ))),
        }
    }
}

/// Which role the bridge plays on the network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The bridge is the vehicle (component 1, MAV_TYPE_SUBMARINE) for a ground station.
    #[default]
    Standalone,
    /// The bridge is an onboard component beside an autopilot (ArduSub) and feeds it.
    Companion,
}

/// How message timestamps become navigator time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ClockMode {
    /// Each source's clock is mapped onto the bridge's monotonic clock by the smallest
    /// observed transport delay (robust to jitter, to reboots and to unsynchronised clocks).
    #[default]
    Wall,
    /// All sources share one time base (a synchronised vehicle, or `simulate --speed X`):
    /// navigator time = message time − the first message time seen.
    Source,
}

/// What the companion mode sends to the autopilot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CompanionOutput {
    /// ODOMETRY, frame LOCAL_FRD, child BODY_FRD (what ArduSub accepts as external navigation).
    #[default]
    Odometry,
    /// GPS_INPUT (a position fix, like Water Linked's UGPS).
    GpsInput,
}

/// A sensor source: the MAVLink system and component the bridge accepts a message kind from.
/// `None` accepts any.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Source {
    /// System id, or any.
    pub sysid: Option<u8>,
    /// Component id, or any.
    pub compid: Option<u8>,
}

impl Source {
    /// A source with both ids fixed.
    pub const fn ids(sysid: u8, compid: u8) -> Self {
        Source {
            sysid: Some(sysid),
            compid: Some(compid),
        }
    }

    /// True when a frame from (`sysid`, `compid`) belongs to this source.
    pub fn matches(&self, sysid: u8, compid: u8) -> bool {
        self.sysid.is_none_or(|s| s == sysid) && self.compid.is_none_or(|c| c == compid)
    }
}

/// Where each sensor kind comes from. Defaults match `auvnav-bridge simulate`: the vehicle's
/// sensors are system 1 with the MAV_COMPONENT ids of their kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sources {
    /// ATTITUDE / ATTITUDE_QUATERNION (AHRS).
    pub attitude: Source,
    /// HIGHRES_IMU / SCALED_IMU (gyro rates) and ODOMETRY child BODY_FRD (integrated velocity).
    pub imu: Source,
    /// VISION_POSITION_DELTA / VISION_SPEED_ESTIMATE.
    pub dvl: Source,
    /// SCALED_PRESSURE2.
    pub depth: Source,
    /// RANGING_BEACON (the vehicle's acoustic modem).
    pub ranging: Source,
    /// SERVO_OUTPUT_RAW / ACTUATOR_OUTPUT_STATUS (the thruster commands, the filter's input ū).
    pub thrusters: Source,
    /// Frame of VISION_SPEED_ESTIMATE: `ned` (MAVLink and ArduPilot) or `body`.
    pub dvl_speed_frame: SpeedFrame,
    /// What RANGING_BEACON's `time_usec` stamps: the ping's `reception` at the vehicle or its
    /// `emission` at the buoy (the other is derived with `water.sound_speed`), or
    /// `instantaneous` for a source whose ranges are geometry at the stamp.
    pub ranging_time: RangingTime,
}

/// What a RANGING_BEACON `time_usec` is the time of. A one-way travel-time modem knows both
/// ends of the flight, t_r = t_e + r/c; the navigator takes the vehicle at reception and the
/// buoy at emission (`MeasurementKind::SlantRange::emitted`), so the decoder hands it both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RangingTime {
    /// The stamp is the reception at the vehicle; emission = reception − range / c.
    #[default]
    Reception,
    /// The stamp is the emission at the buoy; reception = emission + range / c.
    Emission,
    /// No time of flight: both positions at the stamp (the paper's instantaneous ranges, what
    /// `simulate` sends for a scenario without `time_of_flight`).
    Instantaneous,
}

/// Frame of a velocity message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SpeedFrame {
    /// North-east-down, rotated into the body with the current attitude estimate.
    #[default]
    Ned,
    /// Body FRD.
    Body,
}

/// Component ids `simulate` uses (MAV_COMPONENT values).
pub mod compid {
    /// MAV_COMP_ID_IMU.
    pub const IMU: u8 = 200;
    /// MAV_COMP_ID_IMU_2 (AHRS).
    pub const AHRS: u8 = 201;
    /// MAV_COMP_ID_PATHPLANNER is not a DVL; DVL drivers commonly use MAV_COMP_ID_ONBOARD_COMPUTER (191).
    pub const DVL: u8 = 191;
    /// MAV_COMP_ID_PERIPHERAL (depth sensor).
    pub const DEPTH: u8 = 158;
    /// MAV_COMP_ID_ODID_TXRX_1 is radio; the acoustic modem uses MAV_COMP_ID_USER1 (25).
    pub const MODEM: u8 = 25;
    /// MAV_COMP_ID_AUTOPILOT1 (thruster outputs).
    pub const AUTOPILOT: u8 = 1;
    /// MAV_COMP_ID_GPS (on a buoy).
    pub const GPS: u8 = 220;
    /// MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY (the bridge in companion mode).
    pub const BRIDGE_COMPANION: u8 = 197;
}

impl Default for Sources {
    fn default() -> Self {
        Sources {
            attitude: Source::ids(1, compid::AHRS),
            imu: Source::ids(1, compid::IMU),
            dvl: Source::ids(1, compid::DVL),
            depth: Source::ids(1, compid::DEPTH),
            ranging: Source::ids(1, compid::MODEM),
            thrusters: Source::ids(1, compid::AUTOPILOT),
            dvl_speed_frame: SpeedFrame::Ned,
            ranging_time: RangingTime::Reception,
        }
    }
}

/// One surface buoy: which beacon id its pings carry and which system sends its GPS fixes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuoyConfig {
    /// RANGING_BEACON.beacon_id of this buoy.
    pub beacon_id: u16,
    /// System id of the buoy's GPS_RAW_INT / GLOBAL_POSITION_INT.
    pub sysid: u8,
    /// Component id of its fixes (any when absent).
    #[serde(default)]
    pub compid: Option<u8>,
}

/// Geodetic origin of the local NED frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OriginConfig {
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Altitude (MSL) of the NED origin, m (the sea surface: 0).
    pub alt_m: f64,
    /// Accept one SET_GPS_GLOBAL_ORIGIN (like ArduSub: once per boot).
    pub accept_set_origin: bool,
    /// Height of mean sea level above the WGS-84 ellipsoid at the origin (the geoid
    /// undulation N), m: a RANGING_BEACON altitude of `alt_type` WGS84 is h − N above MSL.
    pub geoid_height_m: f64,
    /// True when the configuration names the origin (an `[origin]` table in the file); false
    /// for the built-in default (44.58° N, 33.46° E), which the bridge warns about loudly.
    #[serde(skip_serializing, default = "yes")]
    pub given: bool,
}

fn yes() -> bool {
    true
}

impl OriginConfig {
    /// An origin the configuration names.
    pub fn at(lat_deg: f64, lon_deg: f64, alt_m: f64) -> Self {
        OriginConfig {
            lat_deg,
            lon_deg,
            alt_m,
            given: true,
            ..OriginConfig::default()
        }
    }

    /// The built-in default, not named by the configuration (not written back to a file).
    pub fn is_missing(&self) -> bool {
        !self.given
    }
}

impl Default for OriginConfig {
    fn default() -> Self {
        OriginConfig {
            lat_deg: 44.58,
            lon_deg: 33.46,
            alt_m: 0.0,
            accept_set_origin: true,
            geoid_height_m: 0.0,
            given: false,
        }
    }
}

/// Water properties for pressure → depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WaterConfig {
    /// Density, kg/m³ (sea water 1025, fresh 997).
    pub density: f64,
    /// Pressure at the surface, hPa.
    pub surface_pressure_hpa: f64,
    /// Gravity, m/s².
    pub gravity: f64,
    /// Depths above the surface by more than this (m) are rejected as impossible.
    pub above_surface_tolerance_m: f64,
    /// Nominal speed of sound c, m/s: converts a slant range into its travel time (see
    /// `sources.ranging_time`); the modem's own value, as the scenario's
    /// `sensors.range.sound_speed`.
    pub sound_speed: f64,
}

impl Default for WaterConfig {
    fn default() -> Self {
        WaterConfig {
            density: 1025.0,
            surface_pressure_hpa: 1013.25,
            gravity: 9.80665,
            above_surface_tolerance_m: 0.5,
            sound_speed: 1500.0,
        }
    }
}

/// Output rates, Hz (0 disables a message).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rates {
    /// HEARTBEAT.
    pub heartbeat: f64,
    /// GLOBAL_POSITION_INT, LOCAL_POSITION_NED, ATTITUDE (standalone), ODOMETRY / GPS_INPUT.
    pub position: f64,
    /// ODOMETRY in standalone mode.
    pub odometry: f64,
    /// SYS_STATUS, EKF_STATUS_REPORT, GPS_GLOBAL_ORIGIN.
    pub status: f64,
    /// AUVNAV_BRIDGE_STATS.
    pub stats: f64,
    /// Send ODOMETRY right after every fused measurement (lowest latency, for autopilots).
    pub on_update: bool,
}

impl Default for Rates {
    fn default() -> Self {
        Rates {
            heartbeat: 1.0,
            position: 10.0,
            odometry: 10.0,
            status: 1.0,
            stats: 1.0,
            on_update: false,
        }
    }
}

/// Clock mapping and sensor supervision.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimingConfig {
    /// How message timestamps become navigator time.
    pub clock: ClockMode,
    /// A sensor silent for this long (s) is reported timed out and health degrades.
    pub sensor_timeout_s: f64,
    /// A measurement older than the filter time by less than this (s) is fused at the filter
    /// time; older ones are rejected as late. Never fused twice either way.
    pub late_tolerance_s: f64,
    /// A timestamp more than this (s) behind the previous one of the same stream is a reboot of
    /// the source (wall clock: re-synchronised); less is "timestamp in the past" and rejected.
    pub reboot_threshold_s: f64,
    /// A stamp further ahead than this (s) of the time its arrival maps to is refused (and
    /// moves no offset) until the stream's next stamp confirms the jump.
    pub max_ahead_s: f64,
    /// No measurement makes the navigator predict further than this (s) in one step; a gap
    /// that stays longer for a second of wall time restarts the navigator at the new time.
    pub max_predict_s: f64,
    /// `clock = "source"`: how many times faster than the wall the source clock may run while
    /// nothing arrives (`simulate --speed X` runs X times faster).
    pub max_source_rate: f64,
    /// A `udpin` peer (a ground station that wrote to the bridge) silent for this long (s) is
    /// no longer sent to.
    pub peer_timeout_s: f64,
}

impl Default for TimingConfig {
    fn default() -> Self {
        TimingConfig {
            clock: ClockMode::Wall,
            sensor_timeout_s: 30.0,
            late_tolerance_s: 0.05,
            reboot_threshold_s: 60.0,
            max_ahead_s: 1.0,
            max_predict_s: 60.0,
            max_source_rate: 50.0,
            peer_timeout_s: 10.0,
        }
    }
}

/// Identity on the network and signing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IdentityConfig {
    /// Our system id (standalone: the vehicle's; companion: the autopilot's).
    pub sysid: u8,
    /// Our component id (None: 1 in standalone, 197 in companion mode).
    pub compid: Option<u8>,
    /// What companion mode sends.
    pub companion_output: CompanionOutput,
    /// A 32-byte MAVLink 2 signing key (raw 32 bytes or 64 hex characters). When set, every
    /// outgoing frame is signed and unsigned or badly signed frames are dropped and counted.
    pub signing_key_file: Option<PathBuf>,
    /// Signing link id.
    pub signing_link_id: u8,
}

impl Default for IdentityConfig {
    fn default() -> Self {
        IdentityConfig {
            sysid: 1,
            compid: None,
            companion_output: CompanionOutput::Odometry,
            signing_key_file: None,
            signing_link_id: 0,
        }
    }
}

/// The whole TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Role on the network.
    pub mode: Mode,
    /// Links to read sensors from (CLI `--input` adds to these).
    pub inputs: Vec<String>,
    /// Links to publish on (CLI `--output` adds to these).
    pub outputs: Vec<String>,
    /// Ids and signing.
    pub identity: IdentityConfig,
    /// Sensor sources.
    pub sources: Sources,
    /// The buoys, in the navigator's buoy order (index 0 first).
    pub buoys: Vec<BuoyConfig>,
    /// Local frame origin (a missing `[origin]` is warned about on stderr and in STATUSTEXT).
    #[serde(skip_serializing_if = "OriginConfig::is_missing")]
    pub origin: OriginConfig,
    /// Pressure → depth.
    pub water: WaterConfig,
    /// Output rates.
    pub rates: Rates,
    /// Clock and timeouts.
    pub timing: TimingConfig,
    /// Initial state guess x̂0 (12 values, NED m, rad, m/s, rad/s); zeros by default.
    pub initial_state: Option<Vec<f64>>,
    /// Navigator tuning (the scenario's `[filter]` table).
    pub filter: NavConfig,
    /// Fuse slant ranges (false: ranges are decoded and counted but not pushed, the filter
    /// dead-reckons on the other sensors). A ground station sets it as NAV_USE_RANGES.
    pub use_ranges: bool,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            mode: Mode::Standalone,
            inputs: Vec::new(),
            outputs: Vec::new(),
            identity: IdentityConfig::default(),
            sources: Sources::default(),
            buoys: vec![
                BuoyConfig {
                    beacon_id: 1,
                    sysid: 101,
                    compid: None,
                },
                BuoyConfig {
                    beacon_id: 2,
                    sysid: 102,
                    compid: None,
                },
            ],
            origin: OriginConfig::default(),
            water: WaterConfig::default(),
            rates: Rates::default(),
            timing: TimingConfig::default(),
            initial_state: None,
            filter: NavConfig::default(),
            use_ranges: true,
        }
    }
}

/// The parser's own message on one line, prefixed with where it points: toml's `Display`
/// draws the offending line with a caret over several lines, which a log line or an
/// `auvnav-bridge: error:` line cannot carry.
fn parse_message(text: &str, e: &toml::de::Error) -> String {
    let what = e.message().trim_end();
    match e.span() {
        Some(span) => {
            let before = text.get(..span.start).unwrap_or(text);
            let line = before.matches('\n').count() + 1;
            let column = before.chars().rev().take_while(|&c| c != '\n').count() + 1;
            format!("line {line}, column {column}: {what}")
        }
        None => what.to_string(),
    }
}

impl Config {
    /// Parses and validates TOML text; `path` only names the file in errors.
    pub fn from_toml_str(text: &str, path: &str) -> Result<Self, ConfigError> {
        let c: Config = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: path.to_string(),
            msg: parse_message(text, &e),
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Reads, parses and validates a TOML file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Range checks serde cannot express.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let inv =
            |key: &str, value: f64, why: &str| ConfigError::Invalid(Invalid::new(key, value, why));
        let pos = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(inv(key, v, "must be finite and > 0"))
            }
        };
        let nonneg = |key: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(inv(key, v, "must be finite and >= 0"))
            }
        };
        pos("water.density", self.water.density)?;
        pos(
            "water.surface_pressure_hpa",
            self.water.surface_pressure_hpa,
        )?;
        pos("water.gravity", self.water.gravity)?;
        if !(1000.0..=2000.0).contains(&self.water.sound_speed) {
            return Err(inv(
                "water.sound_speed",
                self.water.sound_speed,
                "must be in [1000, 2000] m/s",
            ));
        }
        nonneg(
            "water.above_surface_tolerance_m",
            self.water.above_surface_tolerance_m,
        )?;
        if !(-90.0..=90.0).contains(&self.origin.lat_deg) {
            return Err(inv(
                "origin.lat_deg",
                self.origin.lat_deg,
                "must be in [-90, 90]",
            ));
        }
        if !(-180.0..=180.0).contains(&self.origin.lon_deg) {
            return Err(inv(
                "origin.lon_deg",
                self.origin.lon_deg,
                "must be in [-180, 180]",
            ));
        }
        if !self.origin.alt_m.is_finite() {
            return Err(inv("origin.alt_m", self.origin.alt_m, "must be finite"));
        }
        for (k, v) in [
            ("rates.heartbeat", self.rates.heartbeat),
            ("rates.position", self.rates.position),
            ("rates.odometry", self.rates.odometry),
            ("rates.status", self.rates.status),
            ("rates.stats", self.rates.stats),
        ] {
            nonneg(k, v)?;
            if v > 1000.0 {
                return Err(inv(k, v, "must be <= 1000 Hz"));
            }
        }
        pos("timing.sensor_timeout_s", self.timing.sensor_timeout_s)?;
        nonneg("timing.late_tolerance_s", self.timing.late_tolerance_s)?;
        pos("timing.reboot_threshold_s", self.timing.reboot_threshold_s)?;
        pos("timing.max_ahead_s", self.timing.max_ahead_s)?;
        pos("timing.max_predict_s", self.timing.max_predict_s)?;
        pos("timing.max_source_rate", self.timing.max_source_rate)?;
        pos("timing.peer_timeout_s", self.timing.peer_timeout_s)?;
        if self.timing.peer_timeout_s > 1e6 {
            return Err(inv(
                "timing.peer_timeout_s",
                self.timing.peer_timeout_s,
                "must be <= 1e6 s",
            ));
        }
        if !self.origin.geoid_height_m.is_finite() {
            return Err(inv(
                "origin.geoid_height_m",
                self.origin.geoid_height_m,
                "must be finite",
            ));
        }
        if self.identity.sysid == 0 {
            return Err(Invalid::new(
                "identity.sysid",
                self.identity.sysid,
                "must be 1..=255 (0 is broadcast)",
            )
            .into());
        }
        let mut seen = std::collections::HashSet::new();
        for (i, b) in self.buoys.iter().enumerate() {
            if !seen.insert(b.beacon_id) {
                return Err(Invalid::new(
                    format!("buoys[{i}].beacon_id"),
                    b.beacon_id,
                    "beacon ids must be unique",
                )
                .into());
            }
        }
        if let Some(x0) = &self.initial_state {
            if x0.len() != 12 || x0.iter().any(|v| !v.is_finite()) {
                return Err(Invalid::new("initial_state", x0, "must be 12 finite numbers").into());
            }
        }
        for l in self.inputs.iter().chain(&self.outputs) {
            l.parse::<LinkSpec>()?;
        }
        if self.buoys.is_empty() || self.buoys.len() > auvnav_model::nav::MAX_BUOYS {
            return Err(Invalid::new(
                "buoys",
                self.buoys.len(),
                format!("want 1..={} [[buoys]]", auvnav_model::nav::MAX_BUOYS),
            )
            .into());
        }
        let mut f = self.filter.clone();
        f.buoys = self.buoys.len();
        f.validate().map_err(|e| e.in_section("filter"))?;
        Ok(())
    }

    /// The navigator's configuration: `[filter]` with the buoy count of `[[buoys]]` (the
    /// bridge's buoy list is the one authority on how many there are).
    pub fn nav_config(&self) -> NavConfig {
        let mut f = self.filter.clone();
        f.buoys = self.buoys.len().clamp(1, auvnav_model::nav::MAX_BUOYS);
        f
    }

    /// Our component id for the mode.
    pub fn our_compid(&self) -> u8 {
        self.identity.compid.unwrap_or(match self.mode {
            Mode::Standalone => 1,
            Mode::Companion => compid::BRIDGE_COMPANION,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_strings_parse_and_print_back() {
        for s in [
            "udpin:127.0.0.1:14550",
            "udpout:127.0.0.1:14551",
            "tcpin:0.0.0.0:5760",
            "tcpout:127.0.0.1:5761",
            "serial:/dev/ttyUSB0:115200",
        ] {
            let l: LinkSpec = s.parse().unwrap();
            assert_eq!(l.to_string(), s);
        }
        assert_eq!("-".parse::<LinkSpec>().unwrap(), LinkSpec::Stdin);
    }

    #[test]
    fn bad_link_strings_name_the_value() {
        for s in [
            "udpin",
            "foo:1.2.3.4:5",
            "udpin:nohostport",
            "serial:/dev/x:fast",
            "tcpin:1.2.3.4:99999",
        ] {
            let e = s.parse::<LinkSpec>().unwrap_err().to_string();
            assert!(e.contains(s), "{e}");
        }
    }

    #[test]
    fn a_written_config_reads_back_the_same() {
        let mut c = Config::default();
        c.initial_state = Some((0..12).map(|i| i as f64 * 0.5).collect());
        c.timing.clock = ClockMode::Source;
        c.identity.signing_key_file = Some(PathBuf::from("/tmp/k"));
        let text = toml::to_string(&c).unwrap();
        assert_eq!(Config::from_toml_str(&text, "x").unwrap(), c);
    }

    #[test]
    fn config_rejects_unknown_keys_and_bad_values() {
        assert!(Config::from_toml_str("bogus = 1", "x")
            .unwrap_err()
            .to_string()
            .contains("bogus"));
        let e = Config::from_toml_str("[water]\ndensity = -3.0", "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("water.density") && e.contains("-3"), "{e}");
        let e = Config::from_toml_str("outputs = [\"udpfoo:1\"]", "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("udpfoo"), "{e}");
        let c = Config::from_toml_str(
            "mode = \"companion\"\n[[buoys]]\nbeacon_id = 7\nsysid = 50\n[timing]\nsensor_timeout_s = 2.0",
            "x",
        )
        .unwrap();
        assert_eq!(c.mode, Mode::Companion);
        assert_eq!(c.buoys.len(), 1);
        assert_eq!(c.our_compid(), compid::BRIDGE_COMPANION);
        assert_eq!(c.timing.sensor_timeout_s, 2.0);
    }

    /// Every out-of-range value is refused with its dotted key and the value as read (the
    /// model's `ConfigError`), never an empty one; the navigator's own check is named under
    /// `filter.`.
    #[test]
    fn range_errors_name_the_key_and_the_value() {
        let two_ids =
            "[[buoys]]\nbeacon_id = 1\nsysid = 101\n[[buoys]]\nbeacon_id = 1\nsysid = 102";
        for (text, key, value) in [
            ("[water]\ndensity = -3.0", "water.density", "-3.0"),
            ("[water]\nsound_speed = nan", "water.sound_speed", "NaN"),
            ("[rates]\nstats = 2000.0", "rates.stats", "2000.0"),
            ("[identity]\nsysid = 0", "identity.sysid", "0"),
            ("initial_state = [1.0]", "initial_state", "[1.0]"),
            ("buoys = []", "buoys", "0"),
            (two_ids, "buoys[1].beacon_id", "1"),
            ("[filter]\ngate_sigma = -1.0", "filter.gate_sigma", "-1.0"),
        ] {
            let e = Config::from_toml_str(text, "t.toml").unwrap_err();
            let ConfigError::Invalid(inv) = &e else {
                panic!("{text}: {e}")
            };
            assert_eq!(
                (inv.key.as_str(), inv.value.as_str()),
                (key, value),
                "{text}"
            );
            assert!(
                e.to_string()
                    .starts_with(&format!("config: `{key}` = {value}: ")),
                "{e}"
            );
        }
    }

    /// A syntax or type error names the file, line and column and the parser's message on one
    /// line (toml's own rendering draws the line with a caret over several).
    #[test]
    fn parse_errors_are_one_line_with_their_position() {
        for (text, want) in [
            (
                "[identity]\nsysid = \"x\"",
                "config t.toml: line 2, column 9: invalid type: string \"x\", expected u8",
            ),
            (
                "[water]\ndensty = 1000.0",
                "config t.toml: line 2, column 1: unknown field `densty`",
            ),
            ("[rates\n", "config t.toml: line 1, column 7: "),
        ] {
            let e = Config::from_toml_str(text, "t.toml").unwrap_err();
            assert!(matches!(e, ConfigError::Parse { .. }), "{text}: {e}");
            let shown = e.to_string();
            assert!(shown.starts_with(want), "{text}: {shown}");
            assert!(!shown.contains('\n') && !shown.contains('|'), "{shown}");
        }
    }

    /// The ranging time and the sound speed have defaults a real modem stamps with and are
    /// read from the file.
    #[test]
    fn ranging_time_and_sound_speed_are_read() {
        let c = Config::default();
        assert_eq!(c.sources.ranging_time, RangingTime::Reception);
        assert_eq!(c.water.sound_speed, 1500.0);
        let c = Config::from_toml_str(
            "[sources]\nranging_time = \"emission\"\n[water]\nsound_speed = 1480.0",
            "t.toml",
        )
        .unwrap();
        assert_eq!(c.sources.ranging_time, RangingTime::Emission);
        assert_eq!(c.water.sound_speed, 1480.0);
        assert!(Config::from_toml_str("[sources]\nranging_time = \"later\"", "t.toml").is_err());
    }
}
