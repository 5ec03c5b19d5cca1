//! Drifting surface buoys (section 2.4, Table 5, eq. 23).
//!
//! Departure from the paper: the paper describes the buoy as a rigid body "similar to
//! MMT-300" with the inertia tensor of eq. (23). Here each buoy's horizontal position is
//! kinematic — it moves with the surface current plus a random walk. That suffices because
//! (i) a 12 kg spar with ~0.1 m² wetted side area reaches the current's speed within seconds
//! (drag time constant m/(½ρC_dA·|u|) ≈ 12/(0.5·1025·1·0.06·0.2) ≈ 2 s), far shorter than the
//! 1 s–300 s scales of the mission; (ii) the navigation never sees the buoy's dynamics, only the
//! position its GPS reports; (iii) wave-induced heave and tilt of the transducer are below the
//! Table 2 range error. The eq. (23) tensor is still provided ([`inertia_tensor`]) for anyone
//! who wants the rigid-body buoy.

use nalgebra::{Matrix3, Vector3};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::normal::standard_normal;
use crate::validate::{self, ConfigError};

/// Table 5: buoy mass, kg.
pub const MASS: f64 = 12.0;
/// Table 5: buoy length, m.
pub const LENGTH: f64 = 0.36;
/// Table 5: buoy radius, m.
pub const RADIUS: f64 = 0.08;

/// Eq. (23): inertia tensor of a solid cylinder of mass `m`, radius `r`, length `l` about its
/// centre, axis along body z (the buoy floats upright).
pub fn inertia_tensor(m: f64, r: f64, l: f64) -> Matrix3<f64> {
    let transverse = m * (3.0 * r * r + l * l) / 12.0;
    Matrix3::from_diagonal(&Vector3::new(transverse, transverse, 0.5 * m * r * r))
}

/// One buoy of the scenario's `[[buoys]]` array.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuoyConfig {
    /// Initial position, NED m (z: transducer depth, usually 0).
    pub position: [f64; 3],
    /// Random-walk intensity per horizontal axis, m/√s (position σ grows as σ·√t).
    pub walk_sigma: f64,
    /// GPS fix σ per horizontal axis, m (RTK ≈ 0.02, plain GPS ≈ 1.5).
    pub fix_sigma: f64,
    /// Windows [t0, t1] (s) in which the buoy is silent: no fix, no range.
    #[serde(default)]
    pub outages: Vec<[f64; 2]>,
}

impl BuoyConfig {
    /// True when `t` lies in one of the outage windows.
    pub fn silent_at(&self, t: f64) -> bool {
        self.outages.iter().any(|w| t >= w[0] && t <= w[1])
    }

    /// Rejects non-finite positions, negative σ and inverted windows, naming `buoys[i].key`.
    pub fn validate(&self, i: usize) -> Result<(), ConfigError> {
        for (k, v) in self.position.iter().enumerate() {
            validate::finite(&format!("buoys[{i}].position[{k}]"), *v)?;
        }
        validate::non_negative(&format!("buoys[{i}].walk_sigma"), self.walk_sigma)?;
        validate::non_negative(&format!("buoys[{i}].fix_sigma"), self.fix_sigma)?;
        for (j, w) in self.outages.iter().enumerate() {
            let key = format!("buoys[{i}].outages[{j}]");
            validate::finite(&key, w[0])?;
            validate::finite(&key, w[1])?;
            if w[1] < w[0] {
                return Err(ConfigError::new(key, w, "an outage window needs t0 <= t1"));
            }
        }
        Ok(())
    }
}

/// The true state of one drifting buoy.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Buoy {
    /// True position, NED m.
    pub position: Vector3<f64>,
    walk_sigma: f64,
    rng: ChaCha8Rng,
}

impl Buoy {
    /// A buoy at its configured initial position, drawing its walk from `rng`.
    pub fn new(config: &BuoyConfig, rng: ChaCha8Rng) -> Self {
        Self {
            position: Vector3::from(config.position),
            walk_sigma: config.walk_sigma,
            rng,
        }
    }

    /// Drifts with the current over `dt` seconds: p ← p + c·dt; the current's vertical
    /// component is ignored (the buoy floats).
    pub fn drift(&mut self, current: &Vector3<f64>, dt: f64) {
        self.position.x += current.x * dt;
        self.position.y += current.y * dt;
    }

    /// Adds the random walk accumulated over `dt` seconds, σ√dt·(n_x, n_y, 0). The simulation
    /// draws it on a coarser grid than the RK4 step (every 0.1 s): a Brownian increment over
    /// an interval is exact whatever the interval, and the walk is far below the drift.
    pub fn walk(&mut self, dt: f64) {
        let s = self.walk_sigma * dt.sqrt();
        // `rand_distr::StandardNormal`'s draws, inlined (crate::normal)
        let nx = standard_normal(&mut self.rng);
        let ny = standard_normal(&mut self.rng);
        self.position.x += s * nx;
        self.position.y += s * ny;
    }

    /// Drift plus walk over `dt` seconds.
    pub fn step(&mut self, current: &Vector3<f64>, dt: f64) {
        self.drift(current, dt);
        self.walk(dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Eq. (23) with Table 5's numbers, computed by hand: (1/12)·12·(3·0.08² + 0.36²) = 0.1488,
    /// ½·12·0.08² = 0.0384 kg·m².
    #[test]
    fn eq23_table5() {
        let i = inertia_tensor(MASS, RADIUS, LENGTH);
        assert!((i[(0, 0)] - 0.1488).abs() < 1e-12);
        assert!((i[(1, 1)] - 0.1488).abs() < 1e-12);
        assert!((i[(2, 2)] - 0.0384).abs() < 1e-12);
        assert_eq!(i[(0, 1)], 0.0);
        assert_eq!(i[(1, 2)], 0.0);
    }

    /// The drift speed over a long run equals the current, within 4σ of the random walk's
    /// displacement; the walk's spread matches σ√t.
    #[test]
    fn drift_follows_current() {
        let cfg = BuoyConfig {
            position: [0.0, 0.0, 0.0],
            walk_sigma: 0.05,
            fix_sigma: 0.0,
            outages: vec![],
        };
        let current = Vector3::new(0.15, 0.05, 0.3);
        let (t, dt, runs) = (300.0, 0.01, 60);
        let mut disp_x = Vec::new();
        for s in 0..runs {
            let mut b = Buoy::new(&cfg, ChaCha8Rng::seed_from_u64(s));
            for _ in 0..(t / dt) as usize {
                b.step(&current, dt);
            }
            assert_eq!(b.position.z, 0.0);
            disp_x.push(b.position.x - current.x * t);
            let vy = b.position.y / t;
            // one run: walk σ over 300 s is 0.05·√300 = 0.87 m → speed error σ 0.0029 m/s
            assert!(
                (vy - current.y).abs() < 4.0 * 0.05 * t.sqrt() / t,
                "vy {vy}"
            );
        }
        let var = disp_x.iter().map(|d| d * d).sum::<f64>() / runs as f64;
        let expect = 0.05f64.powi(2) * t;
        // sample variance of N normals: relative SE √(2/N)
        assert!(
            (var - expect).abs() < 4.0 * expect * (2.0 / runs as f64).sqrt(),
            "{var} vs {expect}"
        );
    }
}
