//! Smoothing of the buoy positions broadcast in the pings (default mode).
//!
//! Each ping carries the buoy's own GPS position (Figure 1c); in the field that fix is noisy
//! (σ ≈ 1.5 m), and fusing a range against it costs that noise on every update. A small
//! constant-velocity Kalman filter per buoy (horizontal position and drift velocity, the
//! buoys drift with the surface current) averages the broadcast positions; the range update
//! then uses the smoothed position and adds its (much smaller) variance to R. The tracker
//! is fed by the pings only, never also by `BuoyFix`, so no GPS sample is counted twice.
//! The residual error of the smoothed position is correlated from ping to ping, which the
//! scalar range update treats as white: a small, documented approximation.

use nalgebra::{Matrix2, Matrix4, Vector2, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// One buoy's tracker: state [x, y, vx, vy] (NED, m, m/s) and covariance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BuoyTrack {
    t: f64,
    x: Vector4<f64>,
    p: Matrix4<f64>,
    z: f64,
    fixes: u32,
    last_input: Vector3<f64>,
}

impl BuoyTrack {
    /// Starts at the first broadcast position with the GPS variance `var` per axis and a drift
    /// velocity variance `var_v`.
    pub fn new(t: f64, pos: &Vector3<f64>, var: f64, var_v: f64) -> Self {
        Self {
            t,
            x: Vector4::new(pos.x, pos.y, 0.0, 0.0),
            p: Matrix4::from_diagonal(&Vector4::new(var, var, var_v, var_v)),
            z: pos.z,
            fixes: 1,
            last_input: *pos,
        }
    }

    fn predict(&mut self, t: f64, q: f64) {
        let dt = t - self.t;
        if !(dt > 0.0) {
            return;
        }
        let mut f = Matrix4::identity();
        f[(0, 2)] = dt;
        f[(1, 3)] = dt;
        // white-acceleration CV model, spectral density q per axis
        let (d2, d3) = (dt * dt, dt * dt * dt);
        let mut qm = Matrix4::zeros();
        for i in 0..2 {
            qm[(i, i)] = q * d3 / 3.0;
            qm[(i, i + 2)] = q * d2 / 2.0;
            qm[(i + 2, i)] = q * d2 / 2.0;
            qm[(i + 2, i + 2)] = q * dt;
        }
        self.x = f * self.x;
        self.p = f * self.p * f.transpose() + qm;
        self.t = t;
    }

    /// Fuses one broadcast position (variance `var` per horizontal axis) at time `t`.
    pub fn update(&mut self, t: f64, pos: &Vector3<f64>, var: f64, q: f64) {
        self.predict(t, q);
        let s = self.p.fixed_view::<2, 2>(0, 0).into_owned() + Matrix2::identity() * var;
        let Some(si) = s.try_inverse() else {
            return;
        };
        let k = self.p.fixed_view::<4, 2>(0, 0).into_owned() * si;
        let y = Vector2::new(pos.x - self.x[0], pos.y - self.x[1]);
        let ikh = {
            let mut m = Matrix4::identity();
            let kh = k * nalgebra::Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
            m -= kh;
            m
        };
        // Joseph form
        self.p = ikh * self.p * ikh.transpose() + k * (Matrix2::identity() * var) * k.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
        self.x += k * y;
        self.z = pos.z;
        self.fixes += 1;
        self.last_input = *pos;
    }

    /// The smoothed position at `t` (extrapolated with the drift) and its horizontal variance
    /// (the larger eigen-axis, conservatively the trace / 2 + off-diagonal magnitude).
    pub fn position(&self, t: f64) -> (Vector3<f64>, f64) {
        let dt = (t - self.t).max(0.0);
        let p = Vector3::new(
            self.x[0] + self.x[2] * dt,
            self.x[1] + self.x[3] * dt,
            self.z,
        );
        let var = 0.5 * (self.p[(0, 0)] + self.p[(1, 1)]) + self.p[(0, 1)].abs();
        (p, var + 0.5 * (self.p[(2, 2)] + self.p[(3, 3)]) * dt * dt)
    }

    /// The last broadcast position fused.
    pub fn last_input(&self) -> Vector3<f64> {
        self.last_input
    }

    /// Broadcast positions fused so far.
    pub fn fixes(&self) -> u32 {
        self.fixes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn smoothing_beats_the_raw_fix_on_a_drifting_buoy() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = Normal::new(0.0, 1.5).unwrap();
        let v = Vector2::new(0.2, -0.1);
        let truth = |t: f64| Vector3::new(10.0 + v.x * t, 20.0 + v.y * t, 0.0);
        let noisy = |t: f64, rng: &mut ChaCha8Rng| {
            truth(t) + Vector3::new(n.sample(rng), n.sample(rng), 0.0)
        };
        let mut tr = BuoyTrack::new(0.0, &noisy(0.0, &mut rng), 2.25, 0.1);
        let (mut se_raw, mut se_smooth, mut cnt) = (0.0, 0.0, 0.0);
        for k in 1..300 {
            let t = k as f64;
            let z = noisy(t, &mut rng);
            tr.update(t, &z, 2.25, 1e-4);
            if k > 60 {
                se_raw += (z - truth(t)).xy().norm_squared();
                se_smooth += (tr.position(t).0 - truth(t)).xy().norm_squared();
                cnt += 1.0;
            }
        }
        let raw = (se_raw / cnt).sqrt();
        let smooth = (se_smooth / cnt).sqrt();
        assert!(smooth < 0.3 * raw, "raw {raw}, smoothed {smooth}");
        let (_, var) = tr.position(299.0);
        // the claimed variance is the right order: within a factor 3 of the realised MSE/axis
        let mse_axis = smooth * smooth / 2.0;
        assert!(
            var > mse_axis / 3.0 && var < mse_axis * 3.0,
            "var {var} vs {mse_axis}"
        );
    }
}
