//! The truth's disturbances at run time: the `[disturbance]` section
//! ([`DisturbanceConfig`](crate::disturbance::DisturbanceConfig)) turned into seeded processes.
//! The discrete-time model is written down in [`crate::disturbance`]; this file implements
//! exactly that, on RNG streams of its own so enabling a disturbance never reshuffles a
//! sensor's numbers.

use nalgebra::{Vector3, Vector6};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::disturbance::{DisturbanceConfig, ParameterMismatch};
use crate::normal::standard_normal;
use crate::sensors::gauss_markov::GaussMarkov;
use crate::sensors::{self};
use crate::vehicle::thrusters::Thrusters;
use crate::vehicle::VehicleParams;

/// RNG stream of the gust (the sensors use 1–6 and 1000–3999).
pub const GUST_STREAM: u64 = 4000;
/// RNG stream of the thrust noise.
pub const THRUST_STREAM: u64 = 4001;

/// The truth's parameters: the scenario's `[vehicle]` with the mismatch factors applied
/// (the filter and the controller keep `p`). Identity factors return `p` unchanged, bit for bit.
///
/// - mass: m (rigid body, eqs. 12–13; X_u̇ = −0.1·m of eq. 15; B = m·g when not given);
/// - added mass: ρ (eq. 15: Y_v̇ = Z_ẇ = −πρr²L, M_q̇ = N_ṙ = −πρr²L³/12), with C_D and C_L
///   divided by the same factor so the drag k = C·ρ/2·S (eq. 20) does not move with it;
/// - damping: C_D and C_L (eq. 20), the rotational damping and the stabilisers' lift;
/// - thrust: the thrust scale is k_D·u_top²/(…) (full forward thrust balances the eq. (20)
///   drag at the top speed), so u_top is scaled by √(thrust/damping): the damping factor does
///   not leak into the thrust, and the thrust factor scales every thruster's force.
pub fn truth_params(p: &VehicleParams, m: &ParameterMismatch) -> VehicleParams {
    if m.is_identity() {
        return p.clone();
    }
    let mut q = p.clone();
    q.mass = p.mass * m.mass;
    q.rho = p.rho * m.added_mass;
    q.drag_coefficient = p.drag_coefficient * m.damping / m.added_mass;
    q.lift_coefficient = p.lift_coefficient * m.damping / m.added_mass;
    q.rot_damping_linear = p.rot_damping_linear.map(|c| c * m.damping);
    q.rot_damping_quadratic = p.rot_damping_quadratic.map(|c| c * m.damping);
    q.fin_lift_coefficient = p.fin_lift_coefficient * m.damping;
    q.top_speed = p.top_speed * (m.thrust / m.damping).sqrt();
    q
}

/// The forces [`TruthNoise::draw_thrust`] evaluated, with what they were evaluated for.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DrawnForces {
    codes: [u64; 6],
    curve: [u64; 7],
    forces: [f64; 6],
}

impl DrawnForces {
    /// True when these are the forces of `codes` on `thrusters`' curve (every bit equal;
    /// the differences or-ed, not compared array by array: no `memcmp` call).
    #[inline]
    fn is_for(&self, codes: &[f64; 6], thrusters: &Thrusters) -> bool {
        let key = thrusters.curve_key();
        let codes = (self.codes.iter().zip(codes)).fold(0, |d, (a, b)| d | (a ^ b.to_bits()));
        let curve = (self.curve.iter().zip(&key)).fold(0, |d, (a, b)| d | (a ^ b));
        (codes | curve) == 0
    }
}

/// Gust and thrust-noise state of a running truth.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TruthNoise {
    gust_rng: ChaCha8Rng,
    /// North, east, down gust processes (exact AR(1) on the half step h/2), at the middle
    /// t_n + h/2 of the truth's current step: they are drawn one half step ahead.
    gust: [GaussMarkov; 3],
    /// The gust at the grid point t_n, held over the first half of the step.
    gust_start: [f64; 3],
    gust_on: bool,
    thrust_rng: ChaCha8Rng,
    sigma_fraction: f64,
    sigma_newton: f64,
    /// The force error of each thruster held over the current control period, N.
    thrust_error: [f64; 6],
    /// The codes (bits) the errors were last drawn for, the curve's key
    /// ([`Thrusters::curve_key`]) and the forces F(codes): τ of the same codes on the same
    /// curve ([`Self::tau`], each step of the period) takes them instead of evaluating the
    /// thrust curve again (the same values). Not serialized: a restored run evaluates.
    #[serde(skip)]
    drawn_forces: Option<DrawnForces>,
}

impl TruthNoise {
    /// The processes of `config` for a truth stepped every `h` seconds, under `seed`; the
    /// gust starts stationary (g(0) ~ N(0, σ²)) and lives on the half-step grid k·h/2 (see
    /// [`crate::disturbance`]): g(0) and g(1) are drawn here.
    pub fn new(config: &DisturbanceConfig, h: f64, seed: u64) -> Self {
        let mut gust_rng = sensors::rng(seed, GUST_STREAM);
        let g = &config.gust;
        let mut gust = [
            (g.sigma_horizontal, g.tau_horizontal),
            (g.sigma_horizontal, g.tau_horizontal),
            (g.sigma_vertical, g.tau_vertical),
        ]
        .map(|(s, tau)| GaussMarkov::new(s, tau, 0.5 * h, &mut gust_rng));
        let gust_start = gust.each_ref().map(GaussMarkov::value);
        let gust_on = g.sigma_horizontal > 0.0 || g.sigma_vertical > 0.0;
        if gust_on {
            for g in &mut gust {
                g.step(&mut gust_rng);
            }
        }
        Self {
            gust_rng,
            gust,
            gust_start,
            gust_on,
            thrust_rng: sensors::rng(seed, THRUST_STREAM),
            sigma_fraction: config.thrust.sigma_fraction,
            sigma_newton: config.thrust.sigma_newton,
            thrust_error: [0.0; 6],
            drawn_forces: None,
        }
    }

    /// True when the gust is on.
    pub fn gust_on(&self) -> bool {
        self.gust_on
    }

    /// True when thrust noise is on.
    pub fn thrust_on(&self) -> bool {
        self.sigma_fraction > 0.0 || self.sigma_newton > 0.0
    }

    /// The gust g(2n) at the truth's grid point t_n, NED m/s: held over [t_n, t_n + h/2).
    pub fn gust(&self) -> Vector3<f64> {
        Vector3::from(self.gust_start)
    }

    /// The gust g(2n + 1) of the step's second half [t_n + h/2, t_{n+1}), NED m/s.
    pub fn gust_mid(&self) -> Vector3<f64> {
        Vector3::new(
            self.gust[0].value(),
            self.gust[1].value(),
            self.gust[2].value(),
        )
    }

    /// t_n → t_{n+1}, two half steps: g ← a·g + σ√(1 − a²)·w with a = e^{−h/(2τ)}, to
    /// g(2n + 2) (the new grid point's) and g(2n + 3) (its step's second half); three normals
    /// per half step, north, east, down.
    pub fn step_gust(&mut self) {
        if self.gust_on {
            for g in &mut self.gust {
                g.step(&mut self.gust_rng);
            }
            self.gust_start = self.gust.each_ref().map(GaussMarkov::value);
            for g in &mut self.gust {
                g.step(&mut self.gust_rng);
            }
        }
    }

    /// New thrust errors for a control period starting with `codes`: e_i = σ_f·F_i·w₁ + σ_N·w₂
    /// per thruster (two normals each, whatever the σ).
    ///
    /// F_i as [`Thrusters::forces`] gives the six at once (the bits of [`Thrusters::force`]
    /// of each code, tested in `vehicle::thrusters`), kept for [`Self::tau`].
    pub fn draw_thrust(&mut self, thrusters: &Thrusters, codes: &[f64; 6]) {
        if !self.thrust_on() {
            return;
        }
        let f = thrusters.forces(codes);
        for (i, e) in self.thrust_error.iter_mut().enumerate() {
            let w1: f64 = standard_normal(&mut self.thrust_rng);
            let w2: f64 = standard_normal(&mut self.thrust_rng);
            *e = self.sigma_fraction * f[i].abs() * w1 + self.sigma_newton * w2;
        }
        self.drawn_forces = Some(DrawnForces {
            codes: codes.map(f64::to_bits),
            curve: thrusters.curve_key(),
            forces: f,
        });
    }

    /// The thruster force errors held now, N.
    pub fn thrust_error(&self) -> [f64; 6] {
        self.thrust_error
    }

    /// τ = T·(F(codes) + e), eqs. (4), (8)–(11) with the held errors.
    pub fn tau(&self, thrusters: &Thrusters, codes: &[f64; 6]) -> Vector6<f64> {
        let f = match &self.drawn_forces {
            // the forces `draw_thrust` evaluated for these codes on this curve
            Some(d) if d.is_for(codes, thrusters) => d.forces,
            _ => thrusters.forces(codes),
        };
        thrusters.unit_times(&std::array::from_fn(|i| f[i] + self.thrust_error[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disturbance::GustConfig;
    use crate::vehicle::Vehicle;

    /// The gust's sample variance and lag correlation match σ² and e^{−kh/τ} within their
    /// sampling error: T = 20 000 s of a τ = 2 s process holds T/τ = 10 000 correlation times,
    /// so the variance estimate's relative σ is ≈ √(τ/T) = 1 %, the lag-τ correlation's ≈ 1 %.
    #[test]
    fn gust_variance_and_correlation_time() {
        let (sigma, tau, h) = (0.05, 2.0, 0.01);
        let cfg = DisturbanceConfig {
            gust: GustConfig {
                sigma_horizontal: sigma,
                tau_horizontal: tau,
                sigma_vertical: 0.5 * sigma,
                tau_vertical: 0.5 * tau,
            },
            ..Default::default()
        };
        let mut n = TruthNoise::new(&cfg, h, 11);
        let steps = 2_000_000usize;
        let mut xs = [Vec::with_capacity(steps), Vec::with_capacity(steps)];
        for _ in 0..steps {
            let g = n.gust();
            xs[0].push(g.x);
            xs[1].push(g.z);
            n.step_gust();
        }
        for (k, (s, t)) in [(sigma, tau), (0.5 * sigma, 0.5 * tau)].iter().enumerate() {
            let lag = (t / h) as usize;
            let (var, rho) = sensors::gauss_markov::variance_and_lag_correlation(&xs[k], lag);
            let tol = 4.0 * (t / (steps as f64 * h)).sqrt() * 2f64.sqrt();
            eprintln!(
                "axis {k}: σ {:.5} (want {s}), ρ(τ) {rho:.4} (want {:.4})",
                var.sqrt(),
                (-1f64).exp()
            );
            assert!(
                (var / (s * s) - 1.0).abs() < tol,
                "variance {var} vs {}",
                s * s
            );
            assert!((rho - (-1f64).exp()).abs() < tol, "lag-τ correlation {rho}");
        }
        // north and east are independent processes
        let mut e = TruthNoise::new(&cfg, h, 11);
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for _ in 0..200_000 {
            let g = e.gust();
            sxy += g.x * g.y;
            sxx += g.x * g.x;
            e.step_gust();
        }
        assert!(
            (sxy / sxx).abs() < 0.1,
            "north–east correlation {}",
            sxy / sxx
        );
    }

    /// Thrust errors have σ² = σ_f²F² + σ_N² per thruster and are independent across thrusters.
    #[test]
    fn tau_from_the_drawn_forces_is_tau_evaluated_bit_for_bit() {
        // τ as it was before the cache: T·(F(codes) + e), F evaluated
        let fresh = |n: &TruthNoise, th: &Thrusters, codes: &[f64; 6]| {
            let f = th.forces(codes);
            th.unit_times(&std::array::from_fn(|i| f[i] + n.thrust_error()[i]))
        };
        let cfg: DisturbanceConfig =
            toml::from_str("[thrust]\nsigma_fraction = 0.05\nsigma_newton = 0.3\n").unwrap();
        let v = Vehicle::mmt300();
        let mut other = VehicleParams::default();
        other.top_speed *= 1.1;
        let w = Vehicle::new(other);
        assert_ne!(v.thrusters.curve_key(), w.thrusters.curve_key());
        let mut n = TruthNoise::new(&cfg, 0.02, 9);
        let bits = |t: Vector6<f64>| t.map(f64::to_bits);
        for k in 0..200 {
            let x = k as f64;
            let codes = [
                128.0 * (0.37 * x).sin(),
                -0.0,
                0.0,
                (x * 1.7) % 129.0 - 64.0,
                -128.0,
                31.5,
            ];
            n.draw_thrust(&v.thrusters, &codes);
            // each force the scalar curve's (draw_thrust takes the batch copy)
            let f = v.thrusters.forces(&codes);
            for (i, c) in codes.iter().enumerate() {
                assert_eq!(f[i].to_bits(), v.thrusters.force(*c).to_bits());
            }
            // the drawn codes: the cached forces; other codes, another curve: evaluated
            assert_eq!(
                bits(n.tau(&v.thrusters, &codes)),
                bits(fresh(&n, &v.thrusters, &codes))
            );
            let moved = codes.map(|c| c + 1.0);
            assert_eq!(
                bits(n.tau(&v.thrusters, &moved)),
                bits(fresh(&n, &v.thrusters, &moved))
            );
            assert_eq!(
                bits(n.tau(&w.thrusters, &codes)),
                bits(fresh(&n, &w.thrusters, &codes))
            );
            assert_ne!(
                bits(n.tau(&w.thrusters, &codes)),
                bits(n.tau(&v.thrusters, &codes))
            );
        }
        // a restored noise (no cache) gives the same τ
        let back: TruthNoise = postcard::from_bytes(&postcard::to_allocvec(&n).unwrap()).unwrap();
        let codes = [10.0, 20.0, 30.0, -40.0, 50.0, -60.0];
        n.draw_thrust(&v.thrusters, &codes);
        let mut b = back.clone();
        b.draw_thrust(&v.thrusters, &codes);
        assert_eq!(
            bits(n.tau(&v.thrusters, &codes)),
            bits(b.tau(&v.thrusters, &codes))
        );
        // restored after a draw: τ evaluated, the cached τ's bits
        let r: TruthNoise = postcard::from_bytes(&postcard::to_allocvec(&b).unwrap()).unwrap();
        assert!(r.drawn_forces.is_none() && b.drawn_forces.is_some());
        assert_eq!(
            bits(r.tau(&v.thrusters, &codes)),
            bits(b.tau(&v.thrusters, &codes))
        );
    }

    #[test]
    fn thrust_noise_statistics() {
        let cfg: DisturbanceConfig =
            toml::from_str("[thrust]\nsigma_fraction = 0.05\nsigma_newton = 0.3\n").unwrap();
        let v = Vehicle::mmt300();
        let mut n = TruthNoise::new(&cfg, 0.01, 5);
        let codes = [100.0, -60.0, 30.0, 0.0, 128.0, -128.0];
        let draws = 40_000;
        let mut sum2 = [0.0; 6];
        let mut cross = 0.0;
        for _ in 0..draws {
            n.draw_thrust(&v.thrusters, &codes);
            let e = n.thrust_error();
            for i in 0..6 {
                sum2[i] += e[i] * e[i];
            }
            cross += e[0] * e[1];
        }
        for i in 0..6 {
            let f = v.thrusters.force(codes[i]);
            let want = (0.05 * f).powi(2) + 0.09;
            let got = sum2[i] / draws as f64;
            assert!(
                (got / want - 1.0).abs() < 4.0 * (2.0 / draws as f64).sqrt(),
                "thruster {i}: {got} vs {want}"
            );
        }
        let s0 = (sum2[0] * sum2[1]).sqrt();
        assert!((cross / s0).abs() < 4.0 / (draws as f64).sqrt());
        // τ = T·(F + e)
        let tau = n.tau(&v.thrusters, &codes);
        let e = n.thrust_error();
        let f = Vector6::from_fn(|i, _| v.thrusters.force(codes[i]) + e[i]);
        assert!((tau - v.thrusters.unit * f).norm() < 1e-12);
    }

    /// Each factor lands where it says and nowhere else.
    #[test]
    fn mismatch_scales_only_its_own_terms() {
        let p = VehicleParams::default();
        assert_eq!(truth_params(&p, &ParameterMismatch::default()), p);
        let m = ParameterMismatch {
            mass: 1.1,
            added_mass: 1.2,
            damping: 0.8,
            thrust: 0.9,
            ..Default::default()
        };
        let (a, b) = (Vehicle::new(p.clone()), Vehicle::new(truth_params(&p, &m)));
        let rel = |x: f64, y: f64, k: f64| ((y / x) / k - 1.0).abs() < 1e-12;
        let ma = |v: &Vehicle| crate::vehicle::inertia::added_mass(&v.params);
        let mrb = |v: &Vehicle| crate::vehicle::inertia::rigid_body_mass(&v.params);
        assert!(rel(mrb(&a)[(0, 0)], mrb(&b)[(0, 0)], 1.1));
        assert!(rel(mrb(&a)[(4, 4)], mrb(&b)[(4, 4)], 1.1));
        assert!(rel(ma(&a)[(0, 0)], ma(&b)[(0, 0)], 1.1)); // X_u̇ = −0.1·m
        assert!(rel(ma(&a)[(1, 1)], ma(&b)[(1, 1)], 1.2));
        assert!(rel(ma(&a)[(5, 5)], ma(&b)[(5, 5)], 1.2));
        assert!(rel(a.damping.k_axial, b.damping.k_axial, 0.8));
        assert!(rel(a.damping.k_lateral, b.damping.k_lateral, 0.8));
        assert!(rel(a.damping.rot_linear.y, b.damping.rot_linear.y, 0.8));
        assert!(rel(a.damping.fin_lift, b.damping.fin_lift, 0.8));
        assert!(rel(a.thrusters.force(77.0), b.thrusters.force(77.0), 0.9));
        assert!(rel(a.thrusters.max_force, b.thrusters.max_force, 0.9));
        assert_eq!(a.thrusters.unit, b.thrusters.unit);
        // neutral buoyancy follows the mass
        assert!(rel(b.params.buoyancy_n(), b.params.weight(), 1.0));
    }
}
