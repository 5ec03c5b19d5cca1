//! Waypoint controller (heading, depth, surge) turning a target point into thruster codes, so
//! the "moves to a predetermined point" mission of section 4 can be flown.
//!
//! CONTRACT: [`ControllerConfig`] (scenario `[controller]`, serde default + deny_unknown_fields),
//! [`WaypointController::new`], [`WaypointController::codes`].
//!
//! Structure: the controller computes desired body forces and moments τ_d = [X, Y, Z, M, N]
//! and allocates them to the six thrusters with the least-norm inverse of the eq. (8)–(10)
//! allocation matrix restricted to those five rows (roll is not controllable: every
//! thruster's roll moment is −0.03 m × its sway force, Table 4). In effect:
//! - surge X: the four aft thrusters together;
//! - yaw N: aft 2 against aft 4 plus the bow tunnel thruster 5, mixed so the sway forces cancel;
//! - heave Z and pitch M: aft 1 against aft 3 plus the vertical thruster 6.
//!
//! Pitch and yaw have priority over surge, and surge over heave and sway, when the
//! thrusters saturate. Forces are
//! turned into codes through the inverse of the (signed, scaled) eq. (11) curve.

use nalgebra::{Matrix5, SMatrix, Vector3};
use serde::{Deserialize, Serialize};

use crate::angle::wrap_pi;
use crate::state::State12;
use crate::validate::ConfigError;
use crate::vehicle::kinematics::EulerTrig;
use crate::vehicle::thrusters::Thrusters;
use crate::vehicle::{Vehicle, VehicleParams};

/// Gains and limits of the waypoint controller (scenario `[controller]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// Surge speed in transit, m/s (the MMT-300 tops out at 2.0).
    pub cruise_speed: f64,
    /// Horizontal distance below which the commanded speed falls linearly to zero, m.
    pub slow_down_radius: f64,
    /// Horizontal distance at which the controller switches to station keeping, m (it
    /// returns to transit beyond twice this distance).
    pub arrival_radius: f64,
    /// Surge speed loop: proportional gain, N/(m/s) (on top of the eq. (20) drag feedforward).
    pub surge_kp: f64,
    /// Heading loop: proportional gain, N·m/rad.
    pub heading_kp: f64,
    /// Heading loop: yaw-rate damping, N·m·s/rad.
    pub heading_kd: f64,
    /// Depth loop: proportional gain on the depth error, N/m (heave force).
    pub depth_kp: f64,
    /// Depth loop: damping on the depth rate, N·s/m.
    pub depth_kd: f64,
    /// Depth loop: integral gain, N/(m·s) (trims out buoyancy errors).
    pub depth_ki: f64,
    /// Bound on the depth loop's heave force, N: large depth changes are made mostly by
    /// pitching while moving, leaving thrust for heading and surge.
    pub max_heave_force: f64,
    /// Pitch set-point per metre of depth error, rad/m (nose down to dive while moving).
    pub pitch_per_depth_error: f64,
    /// Largest pitch set-point magnitude, rad.
    pub max_pitch: f64,
    /// Pitch loop: proportional gain, N·m/rad.
    pub pitch_kp: f64,
    /// Pitch loop: pitch-rate damping, N·m·s/rad.
    pub pitch_kd: f64,
    /// Station keeping: proportional gain on the horizontal position error, N/m.
    pub station_kp: f64,
    /// Station keeping: damping on the body velocity, N·s/m.
    pub station_kd: f64,
    /// Station keeping: integral gain on the horizontal position error, N/(m·s).
    pub station_ki: f64,
    /// Bound on every integrator's output, N.
    pub integral_limit: f64,
    /// Acceptance radius of a mission waypoint, m (horizontal): within it the next waypoint
    /// becomes the target. Waypoints are passed at cruise speed (no slow-down, no station
    /// keeping); the mission's final target is approached and held as before.
    pub waypoint_radius: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            cruise_speed: 1.5,
            slow_down_radius: 15.0,
            arrival_radius: 2.0,
            surge_kp: 60.0,
            heading_kp: 40.0,
            heading_kd: 120.0,
            depth_kp: 20.0,
            depth_kd: 150.0,
            depth_ki: 0.5,
            max_heave_force: 15.0,
            pitch_per_depth_error: 0.05,
            max_pitch: 0.15,
            pitch_kp: 150.0,
            pitch_kd: 200.0,
            station_kp: 10.0,
            station_kd: 80.0,
            station_ki: 0.2,
            integral_limit: 15.0,
            waypoint_radius: 5.0,
        }
    }
}

impl ControllerConfig {
    /// Checks the gains and limits; the error names the dotted scenario key (e.g.
    /// `controller.cruise_speed`), the value and what is allowed.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |key: &str, v: f64, why: &str| {
            Err(ConfigError::new(format!("controller.{key}"), v, why))
        };
        let nonneg = [
            ("surge_kp", self.surge_kp),
            ("heading_kp", self.heading_kp),
            ("heading_kd", self.heading_kd),
            ("depth_kp", self.depth_kp),
            ("depth_kd", self.depth_kd),
            ("depth_ki", self.depth_ki),
            ("max_heave_force", self.max_heave_force),
            ("pitch_per_depth_error", self.pitch_per_depth_error),
            ("pitch_kp", self.pitch_kp),
            ("pitch_kd", self.pitch_kd),
            ("station_kp", self.station_kp),
            ("station_kd", self.station_kd),
            ("station_ki", self.station_ki),
            ("integral_limit", self.integral_limit),
            ("max_pitch", self.max_pitch),
        ];
        for (key, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return bad(key, v, "must be finite and >= 0");
            }
        }
        let positive = [
            ("cruise_speed", self.cruise_speed),
            ("slow_down_radius", self.slow_down_radius),
            ("arrival_radius", self.arrival_radius),
            ("waypoint_radius", self.waypoint_radius),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(key, v, "must be finite and > 0");
            }
        }
        if self.max_pitch >= 1.0 {
            return bad("max_pitch", self.max_pitch, "must be < 1 rad");
        }
        Ok(())
    }
}

/// A heading/depth/surge controller with its integrator state.
///
/// Serialises as its configuration, the vehicle it allocates for and its integrator state;
/// the allocation matrix is rebuilt on deserialisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ControllerSnapshot", into = "ControllerSnapshot")]
pub struct WaypointController {
    /// Its configuration.
    pub config: ControllerConfig,
    vehicle: VehicleParams,
    state: ControllerState,
    thrusters: Thrusters,
    k_axial: f64,
    /// Least-norm allocation: thruster forces (N) = alloc · [X, Y, Z, M, N].
    alloc: SMatrix<f64, 6, 5>,
}

/// The controller's memory between calls.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerState {
    /// Depth integrator output, N.
    pub depth_integral: f64,
    /// Station-keeping integrators (body x, y), N.
    pub station_integral: [f64; 2],
    /// Heading held while station keeping, rad (None: in transit).
    pub hold_heading: Option<f64>,
}

#[derive(Serialize, Deserialize)]
struct ControllerSnapshot {
    config: ControllerConfig,
    vehicle: VehicleParams,
    state: ControllerState,
}

impl From<ControllerSnapshot> for WaypointController {
    fn from(s: ControllerSnapshot) -> Self {
        let mut c = Self::for_vehicle(s.config, &s.vehicle);
        c.state = s.state;
        c
    }
}

impl From<WaypointController> for ControllerSnapshot {
    fn from(c: WaypointController) -> Self {
        Self {
            config: c.config,
            vehicle: c.vehicle,
            state: c.state,
        }
    }
}

/// Sines and cosines of x's Euler angles.
fn trig(x: &State12) -> EulerTrig {
    EulerTrig::new(x[3], x[4], x[5])
}

/// Largest α ∈ [0, 1] with |base_i + α·add_i| ≤ fmax for every thruster.
///
/// When every thruster stays within its limit at α = 1 — fmax − base_i ≥ add_i for each
/// add_i > 10⁻¹², −fmax − base_i ≤ add_i for each add_i < −10⁻¹², the differences rounded as
/// below — every quotient below is ≥ 1 exactly, so rounds to ≥ 1, and α is 1: returned
/// without the divisions (the same value; the controller is rarely saturated).
#[inline]
fn fit(base: &nalgebra::Vector6<f64>, add: &nalgebra::Vector6<f64>, fmax: f64) -> f64 {
    fit_inline(base, add, fmax)
}

/// The body of [`fit`], always inlined (into the AVX copy of the controller).
#[inline(always)]
fn fit_inline(base: &nalgebra::Vector6<f64>, add: &nalgebra::Vector6<f64>, fmax: f64) -> f64 {
    let mut within = true;
    for i in 0..6 {
        let s = add[i];
        // (each side true where its branch below does not divide)
        within &= (s <= 1e-12 || fmax - base[i] >= s) && (s >= -1e-12 || -fmax - base[i] <= s);
    }
    if within {
        return 1.0;
    }
    fit_divided(base, add, fmax)
}

/// [`fit`] by its quotients (the reference its shortcut is tested against).
fn fit_divided(base: &nalgebra::Vector6<f64>, add: &nalgebra::Vector6<f64>, fmax: f64) -> f64 {
    let mut alpha: f64 = 1.0;
    for i in 0..6 {
        let s = add[i];
        if s > 1e-12 {
            alpha = alpha.min((fmax - base[i]) / s);
        } else if s < -1e-12 {
            alpha = alpha.min((-fmax - base[i]) / s);
        }
    }
    alpha.clamp(0.0, 1.0)
}

impl WaypointController {
    /// A controller with zeroed internal state for the MMT-300 of Table 3.
    pub fn new(config: ControllerConfig) -> Self {
        Self::for_vehicle(config, &VehicleParams::default())
    }

    /// A controller with zeroed internal state allocating for the given vehicle (thruster
    /// geometry, thrust scale and drag feedforward come from it).
    pub fn for_vehicle(config: ControllerConfig, params: &VehicleParams) -> Self {
        let v = Vehicle::new(params.clone());
        // Rows X, Y, Z, M, N of the unit-force allocation matrix (roll row dropped).
        let mut b = SMatrix::<f64, 5, 6>::zeros();
        for (row, src) in [0usize, 1, 2, 4, 5].iter().enumerate() {
            b.set_row(row, &v.thrusters.unit.row(*src));
        }
        let bbt: Matrix5<f64> = b * b.transpose();
        let alloc = b.transpose() * bbt.try_inverse().unwrap_or_else(Matrix5::zeros);
        Self {
            config,
            vehicle: params.clone(),
            state: ControllerState::default(),
            k_axial: v.damping.k_axial,
            thrusters: v.thrusters,
            alloc,
        }
    }

    /// The integrator and mode state (for logging and tests).
    pub fn state(&self) -> &ControllerState {
        &self.state
    }

    /// Thruster codes in [-128, 128] for the six thrusters of Table 4 that steer the vehicle at
    /// true (or estimated) state `x` toward `target` (NED, m); `dt` is the time since the last call.
    pub fn codes(&mut self, x: &State12, target: &Vector3<f64>, dt: f64) -> [f64; 6] {
        self.steer(x, &trig(x), target, dt, false)
    }

    /// Like [`WaypointController::codes`] for a waypoint the vehicle flies *through*: cruise
    /// speed (reduced only while turning toward it), no slow-down and no station keeping.
    pub fn codes_passing(&mut self, x: &State12, target: &Vector3<f64>, dt: f64) -> [f64; 6] {
        self.steer(x, &trig(x), target, dt, true)
    }

    /// [`WaypointController::codes`] (`passing` false) or
    /// [`WaypointController::codes_passing`] (true) with the sines and cosines of x's Euler
    /// angles given (`t` must be `EulerTrig::new(x[3], x[4], x[5])`): the simulator computes
    /// them once for the controller and the RK4 step from the same state. The same numbers.
    #[inline(always)]
    pub(crate) fn steer(
        &mut self,
        x: &State12,
        t: &EulerTrig,
        target: &Vector3<f64>,
        dt: f64,
        passing: bool,
    ) -> [f64; 6] {
        crate::simd::with_avx(Steer {
            c: self,
            x,
            t,
            target,
            dt,
            passing,
        })
    }
}

/// The body of [`WaypointController::steer`], compiled twice by [`crate::simd::with_avx`]:
/// the AVX copy (no FMA: the same operations, the same bits) inlines `fit` into it, the
/// baseline copy leaves it to the compiler (as before).
struct Steer<'a> {
    c: &'a mut WaypointController,
    x: &'a State12,
    t: &'a EulerTrig,
    target: &'a Vector3<f64>,
    dt: f64,
    passing: bool,
}

impl crate::simd::Kernel for Steer<'_> {
    type Out = [f64; 6];

    #[inline(always)]
    fn run<const AVX: bool>(self) -> [f64; 6] {
        let Self {
            c,
            x,
            t,
            target,
            dt,
            passing,
        } = self;
        let fit = |base: &nalgebra::Vector6<f64>, add: &nalgebra::Vector6<f64>, fmax: f64| {
            if AVX {
                fit_inline(base, add, fmax)
            } else {
                fit(base, add, fmax)
            }
        };
        if !(crate::state::all_finite(x.as_slice()) && crate::state::all_finite(target.as_slice()))
        {
            return [0.0; 6];
        }
        let dt = if dt.is_finite() && dt > 0.0 { dt } else { 0.0 };
        let cfg = &c.config;
        let (theta, psi) = (x[4], x[5]);
        let (u, v) = (x[6], x[7]);
        let (q, r) = (x[10], x[11]);
        let (sp, cp) = t.psi;
        let (ex, ey, ez) = (target.x - x[0], target.y - x[1], target.z - x[2]);
        let dist = ex.hypot(ey);

        // Mode: transit toward the target, or hold station at it (with hysteresis).
        match c.state.hold_heading {
            _ if passing => {
                c.state.hold_heading = None;
                c.state.station_integral = [0.0; 2];
            }
            None if dist < cfg.arrival_radius => c.state.hold_heading = Some(psi),
            Some(_) if dist > 2.0 * cfg.arrival_radius => {
                c.state.hold_heading = None;
                c.state.station_integral = [0.0; 2];
            }
            _ => {}
        }
        // Body-frame horizontal error.
        let (bx, by) = (cp * ex + sp * ey, -sp * ex + cp * ey);
        let (fx, fy, psi_d);
        let mut station_active = false;
        if let Some(h) = c.state.hold_heading {
            psi_d = h;
            fx = cfg.station_kp * bx - cfg.station_kd * u + c.state.station_integral[0];
            fy = cfg.station_kp * by - cfg.station_kd * v + c.state.station_integral[1];
            station_active = true;
        } else {
            psi_d = ey.atan2(ex);
            let align = wrap_pi(psi_d - psi).cos().max(0.0);
            let approach = if passing {
                1.0
            } else {
                (dist / cfg.slow_down_radius).min(1.0)
            };
            let u_d = cfg.cruise_speed * approach * align * align;
            fx = c.k_axial * u_d * u_d.abs() + cfg.surge_kp * (u_d - u);
            fy = 0.0;
        }
        let e_psi = wrap_pi(psi_d - psi);
        let n = cfg.heading_kp * e_psi - cfg.heading_kd * r;

        // Depth: heave force PID on the NED depth, plus a nose-down pitch set-point.
        let ((sf, cf), (st, ct)) = (t.phi, t.theta);
        let z_dot = -st * x[6] + ct * (sf * x[7] + cf * x[8]);
        let fz = (cfg.depth_kp * ez - cfg.depth_kd * z_dot + c.state.depth_integral)
            .clamp(-cfg.max_heave_force, cfg.max_heave_force);
        let theta_d = -(cfg.pitch_per_depth_error * ez).clamp(-cfg.max_pitch, cfg.max_pitch);
        let m = cfg.pitch_kp * (theta_d - theta) - cfg.pitch_kd * q;

        // Allocation with priority, each stage getting what the previous ones left:
        // pitch and yaw moments, then surge, then heave and sway.
        // alloc · [X, Y, Z, M, N] by the columns of the non-zero entries only: the same sums
        // without the zero products (which could only change the sign of a zero force, and a
        // zero force is code 0 either way)
        let fmax = c.thrusters.max_force;
        let a = &c.alloc;
        let mut f = a.column(3) * m + a.column(4) * n;
        let att_peak = f.amax();
        let att_saturated = att_peak > fmax;
        if att_saturated {
            f *= fmax / att_peak;
        }
        let f_surge = a.column(0) * fx;
        let alpha = fit(&f, &f_surge, fmax);
        f += f_surge * alpha;
        let f_lin = a.column(1) * fy + a.column(2) * fz;
        let beta = fit(&f, &f_lin, fmax);
        f += f_lin * beta;
        let saturated = att_saturated || alpha < 1.0 || beta < 1.0;

        // Integrators (conditional: frozen while saturated, and bounded).
        let lim = cfg.integral_limit;
        if !saturated {
            c.state.depth_integral =
                (c.state.depth_integral + cfg.depth_ki * ez * dt).clamp(-lim, lim);
        }
        if station_active && !saturated {
            for (k, e) in [bx, by].iter().enumerate() {
                c.state.station_integral[k] =
                    (c.state.station_integral[k] + cfg.station_ki * e * dt).clamp(-lim, lim);
            }
        }
        let forces: [f64; 6] = f.into();
        c.thrusters.codes_for_forces(&forces)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::Vehicle;
    use nalgebra::Vector5;

    /// The AVX copy of `steer` (`fit` inlined) is the baseline copy bit for bit: two
    /// controllers driven through 100 000 seeded calls — targets from 0.5 m to 10 km away
    /// (station keeping, transit, passing, saturated and not), states up to ±10³ with a NaN
    /// or ±∞ now and then, steps of 0 to 1 s — give the same codes and end in the same state
    /// (postcard bytes).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn steer_avx_copy_is_the_baseline_bit_for_bit() {
        use crate::simd::Kernel;
        use rand::{Rng, SeedableRng};
        if !crate::simd::available() {
            eprintln!("no AVX on this CPU: the copy is never called");
            return;
        }
        let mut a = WaypointController::new(ControllerConfig::default());
        let mut b = a.clone();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(59);
        let odd = [f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0, -0.0];
        let mut saturated = 0;
        for k in 0..100_000u32 {
            let scale = [0.1, 1.0, 1e3][(k % 3) as usize];
            let mut x = State12::from_fn(|_, _| scale * rng.gen_range(-1.0..1.0));
            let reach = [0.5, 3.0, 20.0, 1e4][(k % 4) as usize];
            let target = Vector3::new(
                x[0] + reach * rng.gen_range(-1.0..1.0),
                x[1] + reach * rng.gen_range(-1.0..1.0),
                x[2] + reach * rng.gen_range(-0.1..0.1),
            );
            if k % 13 == 0 {
                x[rng.gen_range(0..12)] = odd[rng.gen_range(0..odd.len())];
            }
            let t = trig(&x);
            let dt = rng.gen_range(0.0..1.0);
            let passing = k % 5 == 0;
            let kernel = |c| Steer {
                c,
                x: &x,
                t: &t,
                target: &target,
                dt,
                passing,
            };
            let ca = kernel(&mut a).run::<false>();
            let cb = crate::simd::avx_copy(kernel(&mut b)).expect("AVX (checked at the top)");
            assert_eq!(ca.map(f64::to_bits), cb.map(f64::to_bits), "call {k}");
            saturated += usize::from(ca.iter().any(|c| c.abs() == 128.0));
        }
        assert!(saturated > 1_000, "{saturated} saturated calls");
        crate::simd::assert_same_bytes(&a, &b);
    }

    const DT: f64 = 0.01;

    /// Flies the section 4 mission: from rest at the origin to a point 100 m away at 15 m
    /// depth, controller at 10 Hz, vehicle RK4 at 0.01 s. Returns (arrival time, worst
    /// 3-D error after arrival, final state).
    fn fly(
        target: Vector3<f64>,
        current: Vector3<f64>,
        seconds: f64,
    ) -> (Option<f64>, f64, State12) {
        let v = Vehicle::mmt300();
        let mut c = WaypointController::new(ControllerConfig::default());
        let mut x = State12::zeros();
        let mut codes = [0.0; 6];
        let mut arrived = None;
        let mut worst_after = 0.0f64;
        let steps = (seconds / DT).round() as usize;
        for k in 0..steps {
            let t = k as f64 * DT;
            if k % 10 == 0 {
                codes = c.codes(&x, &target, 0.1);
                assert!(codes.iter().all(|c| c.is_finite() && c.abs() <= 128.0));
            }
            x = v.rk4_step(&x, &v.thrust(&codes), &current, DT);
            let err = (Vector3::new(x[0], x[1], x[2]) - target).norm();
            match arrived {
                None if err < 2.0 => arrived = Some(t),
                Some(_) => worst_after = worst_after.max(err),
                _ => {}
            }
        }
        (arrived, worst_after, x)
    }

    #[test]
    fn reaches_and_holds_the_paper_mission_target() {
        let target = Vector3::new(80.0, 60.0, 15.0); // 100 m horizontally, 15 m deep
        let (arrived, worst, x) = fly(target, Vector3::zeros(), 300.0);
        eprintln!(
            "arrived at {arrived:?}, worst after {worst}, final {}",
            x.transpose()
        );
        let t = arrived.expect("never came within 2 m of the target");
        assert!(t < 150.0, "arrived only at {t} s");
        assert!(
            worst < 3.0,
            "drifted {worst} m from the target after arriving"
        );
        assert!(
            x[3].abs() < 0.1 && x[4].abs() < 0.1,
            "attitude {} {}",
            x[3],
            x[4]
        );
    }

    #[test]
    fn holds_station_against_a_current() {
        let target = Vector3::new(-60.0, 80.0, 12.0);
        let (arrived, worst, _) = fly(target, Vector3::new(0.15, -0.1, 0.0), 300.0);
        eprintln!("arrived at {arrived:?}, worst after {worst}");
        assert!(arrived.is_some());
        assert!(worst < 4.0, "{worst}");
    }

    #[test]
    fn allocation_reproduces_the_requested_forces() {
        let c = WaypointController::new(ControllerConfig::default());
        let v = Vehicle::mmt300();
        let want = Vector5::new(20.0, 3.0, -8.0, 4.0, -6.0);
        let f = c.alloc * want;
        let tau = v.thrusters.unit * f;
        let got = Vector5::new(tau[0], tau[1], tau[2], tau[4], tau[5]);
        assert!((got - want).norm() < 1e-9);
        // Pure yaw uses 2, 4 (opposed) and 5; pure heave/pitch use 1, 3 and 6.
        let yaw = c.alloc * Vector5::new(0.0, 0.0, 0.0, 0.0, 1.0);
        assert!(yaw[1] < 0.0 && yaw[3] > 0.0 && yaw[4] > 0.0);
        assert!(yaw[0].abs() < 1e-12 && yaw[2].abs() < 1e-12 && yaw[5].abs() < 1e-12);
        let pitch = c.alloc * Vector5::new(0.0, 0.0, 0.0, 1.0, 0.0);
        assert!(pitch[0] > 0.0 && pitch[2] < 0.0 && pitch[5] > 0.0);
    }

    #[test]
    fn config_validation_names_the_key_and_toml_rejects_unknown() {
        assert_eq!(ControllerConfig::default().validate(), Ok(()));
        let c = ControllerConfig {
            cruise_speed: f64::NAN,
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "controller.cruise_speed");
        let c = ControllerConfig {
            depth_kp: -1.0,
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "controller.depth_kp");
        assert!(toml::from_str::<ControllerConfig>("cruise_sped = 1.0").is_err());
        let c: ControllerConfig = toml::from_str("cruise_speed = 1.2").unwrap();
        assert_eq!(c.cruise_speed, 1.2);
    }

    #[test]
    fn snapshot_round_trip_keeps_integrators() {
        let mut c = WaypointController::new(ControllerConfig::default());
        let x = State12::zeros();
        for _ in 0..20 {
            c.codes(&x, &Vector3::new(0.5, 0.2, 0.3), 0.1);
        }
        assert!(c.state().depth_integral != 0.0 && c.state().station_integral[0] != 0.0);
        let text = toml::to_string(&c).unwrap();
        let back: WaypointController = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn non_finite_input_gives_zero_codes() {
        let mut c = WaypointController::new(ControllerConfig::default());
        let mut x = State12::zeros();
        x[4] = f64::NAN;
        assert_eq!(c.codes(&x, &Vector3::new(10.0, 0.0, 5.0), 0.1), [0.0; 6]);
    }
}

#[cfg(test)]
mod proptests {
    use super::*;
    use proptest::prelude::*;

    /// A thruster's force: mostly within the limit, sometimes beyond it, sometimes at a
    /// boundary value exactly (where a shortcut could differ by a rounding), NaN now and then.
    fn force() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -60.0f64..60.0,
            2 => -200.0f64..200.0,
            1 => prop::sample::select(vec![0.0, -0.0, 1e-12, -1e-12, 1e-13, 50.0, -50.0, 100.0, f64::NAN]),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4096, ..ProptestConfig::default() })]

        /// `fit`'s shortcut (α = 1 without dividing when every thruster fits) returns the
        /// bits of the quotients' minimum, `fit_divided`, whatever the forces.
        #[test]
        fn fit_shortcut_is_the_quotients_minimum(
            base in prop::array::uniform6(force()),
            add in prop::array::uniform6(force()),
            fmax in prop_oneof![Just(50.0), Just(100.0), 1.0f64..150.0],
        ) {
            let (b, a) = (nalgebra::Vector6::from(base), nalgebra::Vector6::from(add));
            prop_assert_eq!(fit(&b, &a, fmax).to_bits(), fit_divided(&b, &a, fmax).to_bits());
            // the boundary itself: add_i = fmax − base_i exactly
            let edge = nalgebra::Vector6::from_fn(|i, _| if i % 2 == 0 { fmax - base[i] } else { -fmax - base[i] });
            prop_assert_eq!(fit(&b, &edge, fmax).to_bits(), fit_divided(&b, &edge, fmax).to_bits());
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

        /// Any finite state and target gives finite codes inside [−128, 128].
        #[test]
        fn codes_are_finite_and_in_range(
            x in proptest::collection::vec(-1e4f64..1e4, 12),
            target in proptest::array::uniform3(-1e4f64..1e4),
            dt in 0.0f64..1.0,
        ) {
            let mut c = WaypointController::new(ControllerConfig::default());
            let x = State12::from_column_slice(&x);
            for _ in 0..3 {
                let codes = c.codes(&x, &Vector3::from(target), dt);
                prop_assert!(codes.iter().all(|k| k.is_finite() && k.abs() <= 128.0), "{codes:?}");
            }
        }
    }
}
