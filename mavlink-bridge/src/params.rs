//! The runtime tunables as MAVLink parameters: the filter's noise models, gate and
//! re-initialisation rules (`NAV_*`) and the bridge's output rates and timeouts (`BR_*`).
//!
//! Every parameter is a view of one field of the [`Config`]: a PARAM_SET changes a copy of the
//! configuration and [`Config::validate`] — the same check a configuration file passes —
//! decides whether it is taken. All values travel as MAV_PARAM_TYPE_REAL32 (integers and
//! booleans are exact in a float; booleans are 0 or 1), so a ground station needs no
//! integer-encoding convention.

use auvnav_mavlink_dialect::auvnav::{MavParamError, MavParamType, PARAM_VALUE_DATA};

use crate::config::{Config, ConfigError};

/// What a parameter holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real number.
    Real,
    /// A whole number.
    Int,
    /// 0 or 1.
    Bool,
}

/// One parameter.
#[derive(Debug, Clone, Copy)]
pub struct Param {
    /// MAVLink parameter id (at most 16 characters).
    pub name: &'static str,
    /// What it holds.
    pub kind: Kind,
    /// The configuration key it views.
    pub key: &'static str,
    /// True when the navigator must be reconfigured after a change.
    pub filter: bool,
    get: fn(&Config) -> f64,
    set: Option<fn(&mut Config, f64)>,
}

impl Param {
    /// Its value in `cfg`.
    pub fn get(&self, cfg: &Config) -> f64 {
        (self.get)(cfg)
    }

    /// True when a ground station cannot set it.
    pub fn read_only(&self) -> bool {
        self.set.is_none()
    }
}

/// Why a PARAM_SET or PARAM_REQUEST_READ was refused.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// No parameter has this name or index.
    #[error("unknown parameter `{0}`")]
    Unknown(String),
    /// The parameter cannot be set.
    #[error("{0} is read-only")]
    ReadOnly(&'static str),
    /// Not a number of the parameter's kind (a fraction for an integer, 0.5 for a boolean, NaN).
    #[error("{name} = {value}: not a {kind:?} value")]
    Type {
        /// Parameter.
        name: &'static str,
        /// Value received.
        value: f32,
        /// What it holds.
        kind: Kind,
    },
    /// The configuration check refused the value.
    #[error("{name}: {source}")]
    Invalid {
        /// Parameter.
        name: &'static str,
        /// The check's reason.
        source: ConfigError,
    },
    /// The navigator refused the new tuning (its key under `filter.`, the value, why).
    #[error("{name}: navigator refused {source}")]
    Navigator {
        /// Parameter.
        name: &'static str,
        /// The navigator's reason.
        source: auvnav_model::validate::ConfigError,
    },
}

impl ParamError {
    /// The PARAM_ERROR code.
    pub fn code(&self) -> MavParamError {
        match self {
            ParamError::Unknown(_) => MavParamError::MAV_PARAM_ERROR_DOES_NOT_EXIST,
            ParamError::ReadOnly(_) => MavParamError::MAV_PARAM_ERROR_READ_ONLY,
            ParamError::Type { .. } => MavParamError::MAV_PARAM_ERROR_TYPE_MISMATCH,
            ParamError::Invalid { .. } | ParamError::Navigator { .. } => {
                MavParamError::MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE
            }
        }
    }
}

/// The package version as one number, major·10000 + minor·100 + patch.
fn version_number() -> f64 {
    let mut parts = env!("CARGO_PKG_VERSION")
        .split('.')
        .map(|p| p.parse::<f64>().unwrap_or(0.0));
    let mut v = 0.0;
    for scale in [10_000.0, 100.0, 1.0] {
        v += scale * parts.next().unwrap_or(0.0);
    }
    v
}

macro_rules! real {
    ($name:literal, $filter:literal, $key:literal, $($f:ident).+) => {
        Param {
            name: $name,
            kind: Kind::Real,
            key: $key,
            filter: $filter,
            get: |c| c.$($f).+ as f64,
            set: Some(|c, v| c.$($f).+ = v),
        }
    };
}

/// Every parameter, in index order.
pub static PARAMS: [Param; 27] = [
    Param {
        name: "AUVNAV_VERSION",
        kind: Kind::Int,
        key: "(package version, major*10000 + minor*100 + patch)",
        filter: false,
        get: |_| version_number(),
        set: None,
    },
    real!(
        "NAV_GATE_SIGMA",
        true,
        "filter.gate_sigma",
        filter.gate_sigma
    ),
    real!(
        "NAV_SIG_RANGE",
        true,
        "filter.sigma_range",
        filter.sigma_range
    ),
    real!(
        "NAV_SIG_DEPTH",
        true,
        "filter.sigma_depth",
        filter.sigma_depth
    ),
    real!("NAV_SIG_DVL", true, "filter.sigma_dvl", filter.sigma_dvl),
    real!(
        "NAV_SIG_ATT",
        true,
        "filter.sigma_attitude",
        filter.sigma_attitude
    ),
    real!("NAV_SIG_RATE", true, "filter.sigma_rate", filter.sigma_rate),
    real!(
        "NAV_SIG_IMU_VEL",
        true,
        "filter.sigma_imu_velocity",
        filter.sigma_imu_velocity
    ),
    real!(
        "NAV_SIG_BUOY_POS",
        true,
        "filter.sigma_buoy_position",
        filter.sigma_buoy_position
    ),
    real!(
        "NAV_RNG_BIAS_SIG",
        true,
        "filter.range_bias_sigma",
        filter.range_bias_sigma
    ),
    real!("NAV_Q_POS", true, "filter.q_position", filter.q_position),
    real!("NAV_Q_ATT", true, "filter.q_attitude", filter.q_attitude),
    real!("NAV_Q_VEL", true, "filter.q_velocity", filter.q_velocity),
    real!("NAV_Q_RATE", true, "filter.q_rate", filter.q_rate),
    Param {
        name: "NAV_REINIT_AFTER",
        kind: Kind::Int,
        key: "filter.reinit_after",
        filter: true,
        get: |c| c.filter.reinit_after as f64,
        set: Some(|c, v| c.filter.reinit_after = v as u32),
    },
    real!(
        "NAV_PAIR_WINDOW",
        true,
        "filter.pair_window",
        filter.pair_window
    ),
    real!(
        "NAV_STALE_RANGE",
        true,
        "filter.stale_range",
        filter.stale_range
    ),
    Param {
        name: "NAV_USE_RANGES",
        kind: Kind::Bool,
        key: "use_ranges",
        filter: false,
        get: |c| c.use_ranges as u8 as f64,
        set: Some(|c, v| c.use_ranges = v != 0.0),
    },
    real!("BR_RATE_HB", false, "rates.heartbeat", rates.heartbeat),
    real!("BR_RATE_POS", false, "rates.position", rates.position),
    real!("BR_RATE_ODO", false, "rates.odometry", rates.odometry),
    real!("BR_RATE_STATUS", false, "rates.status", rates.status),
    real!("BR_RATE_STATS", false, "rates.stats", rates.stats),
    Param {
        name: "BR_ON_UPDATE",
        kind: Kind::Bool,
        key: "rates.on_update",
        filter: false,
        get: |c| c.rates.on_update as u8 as f64,
        set: Some(|c, v| c.rates.on_update = v != 0.0),
    },
    real!(
        "BR_SENS_TIMEOUT",
        false,
        "timing.sensor_timeout_s",
        timing.sensor_timeout_s
    ),
    real!(
        "BR_LATE_TOL",
        false,
        "timing.late_tolerance_s",
        timing.late_tolerance_s
    ),
    real!(
        "BR_REBOOT_THR",
        false,
        "timing.reboot_threshold_s",
        timing.reboot_threshold_s
    ),
];

/// Index of the parameter called `name`.
pub fn index_of(name: &str) -> Option<usize> {
    PARAMS.iter().position(|p| p.name == name)
}

/// The parameter named by a request: `index` when ≥ 0, else `name`.
pub fn find(name: &str, index: i16) -> Result<usize, ParamError> {
    if index >= 0 {
        let i = index as usize;
        return if i < PARAMS.len() {
            Ok(i)
        } else {
            Err(ParamError::Unknown(format!("#{index}")))
        };
    }
    index_of(name).ok_or_else(|| ParamError::Unknown(name.to_string()))
}

/// `cfg` with parameter `i` set to `value`, checked by [`Config::validate`].
pub fn set(cfg: &Config, i: usize, value: f32) -> Result<Config, ParamError> {
    let p = PARAMS
        .get(i)
        .ok_or_else(|| ParamError::Unknown(format!("#{i}")))?;
    let setter = p.set.ok_or(ParamError::ReadOnly(p.name))?;
    let v = value as f64;
    let type_ok = v.is_finite()
        && match p.kind {
            Kind::Real => true,
            Kind::Int => v.fract() == 0.0 && v >= 0.0 && v <= u32::MAX as f64,
            Kind::Bool => v == 0.0 || v == 1.0,
        };
    if !type_ok {
        return Err(ParamError::Type {
            name: p.name,
            value,
            kind: p.kind,
        });
    }
    let mut next = cfg.clone();
    setter(&mut next, v);
    next.validate().map_err(|source| ParamError::Invalid {
        name: p.name,
        source,
    })?;
    Ok(next)
}

/// PARAM_VALUE of parameter `i` in `cfg`.
pub fn value(cfg: &Config, i: usize) -> PARAM_VALUE_DATA {
    let p = &PARAMS[i];
    PARAM_VALUE_DATA {
        param_value: p.get(cfg) as f32,
        param_count: PARAMS.len() as u16,
        param_index: i as u16,
        param_id: p.name.into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_fit_mavlink_and_are_unique_and_read_back() {
        let cfg = Config::default();
        let mut seen = std::collections::HashSet::new();
        for (i, p) in PARAMS.iter().enumerate() {
            assert!(p.name.len() <= 16, "{}", p.name);
            assert!(seen.insert(p.name), "{}", p.name);
            assert_eq!(index_of(p.name), Some(i));
            let v = value(&cfg, i);
            assert_eq!(v.param_id.to_str().unwrap(), p.name);
            assert_eq!(v.param_value, p.get(&cfg) as f32);
            // Setting a parameter to its own value is always accepted (the defaults validate).
            if !p.read_only() {
                assert_eq!(set(&cfg, i, v.param_value).unwrap(), {
                    let mut c = cfg.clone();
                    (p.set.unwrap())(&mut c, v.param_value as f64);
                    c
                });
            }
        }
    }

    #[test]
    fn set_is_validated_like_the_config_file() {
        let cfg = Config::default();
        let gate = index_of("NAV_GATE_SIGMA").unwrap();
        assert_eq!(set(&cfg, gate, 3.0).unwrap().filter.gate_sigma, 3.0);
        let e = set(&cfg, gate, -1.0).unwrap_err();
        assert_eq!(e.code(), MavParamError::MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE);
        assert!(e.to_string().contains("filter.gate_sigma"), "{e}");
        let hb = index_of("BR_RATE_HB").unwrap();
        let e = set(&cfg, hb, 5000.0).unwrap_err();
        assert!(e.to_string().contains("rates.heartbeat"), "{e}");
        let ranges = index_of("NAV_USE_RANGES").unwrap();
        assert!(!set(&cfg, ranges, 0.0).unwrap().use_ranges);
        assert_eq!(
            set(&cfg, ranges, 0.5).unwrap_err().code(),
            MavParamError::MAV_PARAM_ERROR_TYPE_MISMATCH
        );
        let reinit = index_of("NAV_REINIT_AFTER").unwrap();
        assert!(matches!(
            set(&cfg, reinit, 0.0).unwrap_err(),
            ParamError::Invalid { .. }
        ));
        assert!(matches!(
            set(&cfg, reinit, 2.5).unwrap_err(),
            ParamError::Type { .. }
        ));
        assert!(matches!(
            set(&cfg, 0, 1.0).unwrap_err(),
            ParamError::ReadOnly("AUVNAV_VERSION")
        ));
        assert!(matches!(
            set(&cfg, gate, f32::NAN).unwrap_err(),
            ParamError::Type { .. }
        ));
        assert!(matches!(find("NOPE", -1), Err(ParamError::Unknown(_))));
        assert!(matches!(find("", 999), Err(ParamError::Unknown(_))));
        assert_eq!(find("NAV_GATE_SIGMA", -1).unwrap(), gate);
        assert_eq!(find("ignored", 0).unwrap(), 0);
    }

    /// A navigator refusal names the parameter, the key under `filter.` and the value.
    #[test]
    fn a_navigator_refusal_names_key_and_value() {
        let e = ParamError::Navigator {
            name: "NAV_Q_POS",
            source: auvnav_model::validate::ConfigError::new("q_position", 0.5, "is fixed")
                .in_section("filter"),
        };
        assert_eq!(
            e.to_string(),
            "NAV_Q_POS: navigator refused `filter.q_position` = 0.5: is fixed"
        );
    }
}
