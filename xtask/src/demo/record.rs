//! The demo's recording of one simulated mission: truth at a fixed output rate and every
//! measurement in the output row of the interval it was sampled in.

use auvnav_model::sim::Truth;
use auvnav_model::state::NAMES;
use auvnav_model::{Measurement, MeasurementKind};

/// Measurement columns of one output row (NaN = no sample in this row).
#[derive(Debug, Clone)]
pub struct Row {
    /// Time, s.
    pub t: f64,
    /// Vehicle truth [η; ν].
    pub truth: [f64; 12],
    /// Thruster codes applied.
    pub codes: [f64; 6],
    /// True buoy positions, NED m.
    pub buoys: Vec<[f64; 3]>,
    /// imu u v w, attitude φ θ ψ, rates p q r, dvl u v w, depth.
    pub channels: [f64; 13],
    /// Slant range per buoy.
    pub ranges: Vec<f64>,
    /// Buoy GPS fix per buoy, NED m.
    pub fixes: Vec<[f64; 3]>,
}

/// Names of [`Row::channels`] in order.
pub const CHANNELS: [&str; 13] = [
    "imu_u",
    "imu_v",
    "imu_w",
    "att_phi",
    "att_theta",
    "att_psi",
    "rate_p",
    "rate_q",
    "rate_r",
    "dvl_u",
    "dvl_v",
    "dvl_w",
    "depth",
];

impl Row {
    /// A row for `truth` with every measurement column empty.
    pub fn new(truth: &Truth) -> Self {
        let n = truth.buoys.len();
        let mut x = [0.0; 12];
        x.copy_from_slice(truth.vehicle.as_slice());
        Self {
            t: truth.t,
            truth: x,
            codes: truth.codes,
            buoys: truth.buoys.iter().map(|b| [b.x, b.y, b.z]).collect(),
            channels: [f64::NAN; 13],
            ranges: vec![f64::NAN; n],
            fixes: vec![[f64::NAN; 3]; n],
        }
    }

    /// Writes one measurement into its columns (a later sample of the same channel in the
    /// same row replaces an earlier one).
    pub fn put(&mut self, m: &Measurement) {
        let c = &mut self.channels;
        match m.kind {
            MeasurementKind::ImuVelocity(v) => c[0..3].copy_from_slice(v.as_slice()),
            MeasurementKind::Attitude(v) => c[3..6].copy_from_slice(v.as_slice()),
            MeasurementKind::AngularRate(v) => c[6..9].copy_from_slice(v.as_slice()),
            MeasurementKind::Dvl { u, v, w } => {
                c[9] = u;
                c[10] = v;
                c[11] = w.unwrap_or(f64::NAN);
            }
            MeasurementKind::Depth(z) => c[12] = z,
            MeasurementKind::SlantRange { buoy, range, .. } => {
                if let Some(r) = self.ranges.get_mut(buoy) {
                    *r = range;
                }
            }
            MeasurementKind::BuoyFix { buoy, position } => {
                if let Some(f) = self.fixes.get_mut(buoy) {
                    *f = [position.x, position.y, position.z];
                }
            }
            MeasurementKind::ThrusterCodes(_) => {}
        }
    }
}

/// CSV header for rows with `buoys` buoys.
pub fn header(buoys: usize) -> String {
    let mut h = vec!["t".to_string()];
    h.extend(NAMES.iter().map(|n| format!("truth_{n}")));
    h.extend((1..=6).map(|i| format!("code_{i}")));
    for i in 1..=buoys {
        h.extend(["x", "y", "z"].iter().map(|a| format!("buoy{i}_{a}")));
    }
    h.extend(CHANNELS.iter().map(|s| s.to_string()));
    h.extend((1..=buoys).map(|i| format!("range{i}")));
    for i in 1..=buoys {
        h.extend(["x", "y", "z"].iter().map(|a| format!("fix{i}_{a}")));
    }
    h.join(",")
}

/// One CSV line; empty fields where a channel had no sample in this row.
pub fn line(row: &Row) -> String {
    let f = |v: f64| {
        if v.is_finite() {
            format!("{v:.6}")
        } else {
            String::new()
        }
    };
    let mut out = vec![format!("{:.3}", row.t)];
    out.extend(row.truth.iter().map(|&v| f(v)));
    out.extend(row.codes.iter().map(|&v| f(v)));
    for b in &row.buoys {
        out.extend(b.iter().map(|&v| f(v)));
    }
    out.extend(row.channels.iter().map(|&v| f(v)));
    out.extend(row.ranges.iter().map(|&v| f(v)));
    for p in &row.fixes {
        out.extend(p.iter().map(|&v| f(v)));
    }
    out.join(",")
}
