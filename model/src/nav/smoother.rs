//! A fixed-interval Rauch–Tung–Striebel smoother over a recorded forward pass of the default
//! mode (post-processing of a survey: every estimate uses every measurement of the run).
//!
//! The forward filter records, before each prediction sub-step k, its posterior x̂_k|k, P_k|k
//! and the linearisation of the step (F, G of the process model, dt); the predicted mean
//! x̂_k+1|k comes with it. The backward pass (Rauch, Tung & Striebel 1965) is
//!
//! ```text
//! P_k+1|k = Φ_k P_k|k Φ_kᵀ + Q_k            (the forward prediction, recomputed)
//! C_k     = P_k|k Φ_kᵀ P_k+1|k⁻¹
//! x̂_k|N   = x̂_k|k + C_k (x̂_k+1|N − x̂_k+1|k)
//! P_k|N   = P_k|k + C_k (P_k+1|N − P_k+1|k) C_kᵀ
//! ```
//!
//! with Φ_k the filter's own transition over the sub-step (I + F·dt + F²·dt²/2 on the
//! navigation states and G·dt + F·G·dt²/2 for the horizontal current's coupling, the
//! second-order transition of [`heun_linearisation`](super::process::heun_linearisation)
//! built from the recorded F and G, the vertical current's (Φ_pc·A_z, as
//! [`tight::apply_vertical_current`] applies it) and the mismatch factors' likewise
//! ([`tight::apply_mismatch`]), the Gauss–Markov decays and the buoy drift,
//! as [`tight::apply_buoy_drift`] and [`predict_covariance`](super::process::predict_covariance)
//! apply it) and Q_k its process noise. Angle differences are wrapped.
//!
//! Memory is linear in the run: one [`Step`] per prediction sub-step, 7 096 B with N = 37,
//! the stabilizer remainder's noise vector ([`tight::filter_fin_remainder`], 48 B; 7 048 B before)
//! and the mismatch factors' four columns of G (5 656 B with N = 33 before them, 1.32 GB for the
//! one-hour survey's 187 133 sub-steps with them; the figures below are of before), and
//! the step's process noise on ν (5 608 B before it was recorded: 84.1 MB for the paper
//! mission's 15 001 sub-steps, 1.05 GB for the one-hour survey's 187 133, sub-steps counted
//! by `cargo xtask demo --smooth`; now 48 B more per step; 5 280 B with N = 32 before the
//! vertical-current state, 4 488 B with the 29 states before the gyro-bias states, where the
//! storage below cut it from 5 328 B):
//! P is stored as its upper triangle, inline (no heap block per step); of F only the
//! hydrodynamic rows' non-zero columns (∂ν̇/∂(φ, θ, ψ, ν), 6 × 9) are stored, the kinematic
//! rows being recomputed from the recorded x̂ ([`kinematics_jacobian`], the function the
//! forward pass called: bit for bit the same F) and ∂η̇/∂(x, y, z), ∂ν̇/∂(x, y, z) and the
//! kinematic rows of G being zero by the model's structure. [`Recorder::push`] checks that
//! structure on every step and counts a step it would not reproduce exactly (`inexact`; the
//! recording is then not [`complete`](Recorder::complete)). The [`Recorder`] is preallocated
//! for a number of steps in one block and never allocates while recording (a step beyond its
//! capacity is counted, not stored, and the recording is then incomplete); [`Smoother::run`]
//! allocates its output once and the backward pass works on fixed-size matrices.

use nalgebra::{SMatrix, SVector};

use super::config::NavConfig;
use super::process::kinematics_jacobian;
use super::tight::{self, Coupling, CovN, StateN, COUPLED, N};
use crate::angle::wrap_pi;
use crate::state::{self, Cov12, State12};

/// Entries of a packed upper triangle of an N × N matrix.
pub const PACKED: usize = N * (N + 1) / 2;

/// One recorded prediction sub-step of the forward pass (module docs: what is stored).
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Time of the posterior, s (the sub-step runs from `t` to `t + dt`).
    pub t: f64,
    /// Sub-step length, s (0 for the final posterior).
    pub dt: f64,
    /// Posterior x̂_k|k.
    pub x: StateN,
    /// Posterior P_k|k, upper triangle packed column by column.
    p: [f64; PACKED],
    /// ∂ν̇/∂(φ, θ, ψ, ν): F's hydrodynamic rows 6..12, columns 3..12.
    f_dyn: SMatrix<f64, 6, 9>,
    /// ∂ν̇/∂(current north, east, down; the mismatch factors): G's rows 6..12.
    g_dyn: SMatrix<f64, 6, COUPLED>,
    /// Predicted mean x̂_k+1|k.
    pub x_pred: StateN,
    /// The white process-noise PSD on [u v w p q r] the forward pass used over the
    /// sub-step (from the commanded thrust, `nav::process_noise`: not a function of the
    /// configuration alone).
    pub q_nu: [f64; 6],
    /// The stabilizers' linearisation remainder's noise vector g of the sub-step
    /// ([`tight::filter_fin_remainder`]: the forward pass added g·gᵀ·dt to P's ν block; zero
    /// without it).
    pub fin: [f64; 6],
}

impl Step {
    /// P_k|k.
    pub fn covariance(&self) -> CovN {
        unpack(&self.p)
    }

    /// F of the navigation states over the sub-step, as the forward pass used it.
    pub fn f(&self) -> SMatrix<f64, 12, 12> {
        let mut f = SMatrix::<f64, 12, 12>::zeros();
        let x: crate::state::State12 = self.x.fixed_rows::<12>(0).into_owned();
        f.fixed_view_mut::<6, 12>(0, 0)
            .copy_from(&kinematics_jacobian(&x));
        f.fixed_view_mut::<6, 9>(6, 3).copy_from(&self.f_dyn);
        f
    }

    /// G = ∂ẋ/∂(current north, east, down; k_T, k_D, k_A, k_m), the current's and the
    /// mismatch factors' coupling (the down column zero while the vertical-current state is
    /// off, the factors' while they are off).
    pub fn g(&self) -> Coupling {
        let mut g = Coupling::zeros();
        g.fixed_view_mut::<6, COUPLED>(6, 0).copy_from(&self.g_dyn);
        g
    }
}

fn pack(p: &CovN, out: &mut [f64]) {
    let mut k = 0;
    for c in 0..N {
        for r in 0..=c {
            out[k] = p[(r, c)];
            k += 1;
        }
    }
}

fn unpack(packed: &[f64]) -> CovN {
    let mut p = CovN::zeros();
    let mut k = 0;
    for c in 0..N {
        for r in 0..=c {
            p[(r, c)] = packed[k];
            p[(c, r)] = packed[k];
            k += 1;
        }
    }
    p
}

/// The forward pass, recorded into preallocated storage.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    steps: Vec<Step>,
    used: usize,
    /// Steps that did not fit.
    pub dropped: u64,
    /// Steps whose F or G the compact form would not reproduce exactly (module docs).
    pub inexact: u64,
}

impl Recorder {
    /// Storage for `capacity` sub-steps (the run length over the prediction step, plus the
    /// final posterior), allocated here and only here.
    pub fn with_capacity(capacity: usize) -> Self {
        let blank = Step {
            t: 0.0,
            dt: 0.0,
            x: StateN::zeros(),
            p: [0.0; PACKED],
            f_dyn: SMatrix::zeros(),
            g_dyn: SMatrix::zeros(),
            x_pred: StateN::zeros(),
            q_nu: [0.0; 6],
            fin: [0.0; 6],
        };
        Self {
            steps: vec![blank; capacity],
            used: 0,
            dropped: 0,
            inexact: 0,
        }
    }

    /// Records one sub-step (no allocation: it is copied into the next preallocated slot).
    /// `f`'s kinematic rows must be [`kinematics_jacobian`] of `x` and the structural zeros
    /// zero (a sub-step with `dt` > 0 that breaks this is counted in `inexact`).
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        t: f64,
        x: &StateN,
        p: &CovN,
        f: &SMatrix<f64, 12, 12>,
        g: &Coupling,
        dt: f64,
        x_pred: &StateN,
        q_nu: &[f64; 6],
        fin: &[f64; 6],
    ) {
        let Some(s) = self.steps.get_mut(self.used) else {
            self.dropped += 1;
            return;
        };
        s.t = t;
        s.dt = dt;
        s.x = *x;
        pack(p, &mut s.p);
        s.f_dyn.copy_from(&f.fixed_view::<6, 9>(6, 3));
        s.g_dyn.copy_from(&g.fixed_view::<6, COUPLED>(6, 0));
        s.x_pred = *x_pred;
        s.q_nu = *q_nu;
        s.fin = *fin;
        self.used += 1;
        if dt > 0.0 && (s.f() != *f || s.g() != *g) {
            self.inexact += 1;
        }
    }

    /// The steps recorded so far.
    pub fn steps(&self) -> &[Step] {
        &self.steps[..self.used]
    }

    /// Bytes one recorded sub-step takes (its preallocated slot; nothing on the heap).
    pub fn bytes_per_step(&self) -> usize {
        std::mem::size_of::<Step>()
    }

    /// Preallocated sub-steps.
    pub fn capacity(&self) -> usize {
        self.steps.len()
    }

    /// True when every sub-step fitted and is reproduced exactly.
    pub fn complete(&self) -> bool {
        self.dropped == 0 && self.inexact == 0
    }
}

/// A smoothed estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smoothed {
    /// Time, s.
    pub t: f64,
    /// x̂_k|N of the navigation states.
    pub state: State12,
    /// P_k|N of the navigation states.
    pub covariance: Cov12,
}

/// The transition Φ of one sub-step of the default mode, dense (what the forward pass applies
/// in structured form).
pub fn transition(f: &SMatrix<f64, 12, 12>, g: &Coupling, dt: f64, decay: &StateN) -> CovN {
    let mut phi = CovN::identity();
    // the navigation block and the horizontal current's coupling to the Heun step's order,
    // as the forward pass (`process::heun_linearisation`)
    let (f, gc) =
        super::process::heun_linearisation(f, &g.fixed_view::<12, 2>(0, 0).into_owned(), dt);
    for c in 0..12 {
        for r in 0..12 {
            phi[(r, c)] += f[(r, c)] * dt;
        }
    }
    for k in 0..2 {
        for r in 0..12 {
            phi[(r, tight::CURRENT + k)] = gc[(r, k)] * dt;
        }
    }
    for i in 12..N {
        phi[(i, i)] = decay[i];
    }
    // Φ = Φ_pc·A_z, A_z = I + dt·g_D e_Dᵀ on the ν rows (the vertical current,
    // `tight::apply_vertical_current`): column c_D gains dt·Σ_r g_D,r × column ν_r of Φ_pc
    // (zero while the state is off: G's down column is zero)
    for k in 0..6 {
        let a = g[(6 + k, 2)] * dt;
        for r in 0..12 {
            phi[(r, tight::VERTICAL_CURRENT)] += a * phi[(r, 6 + k)];
        }
    }
    // the same for the mismatch factors (`tight::apply_mismatch`): column k gains
    // dt·Σ_r J_rk × column ν_r of Φ_pc (zero while they are off)
    for m in 0..super::mismatch::FACTORS {
        for k in 0..6 {
            let a = g[(6 + k, 3 + m)] * dt;
            if a != 0.0 {
                for r in 0..12 {
                    phi[(r, tight::MISMATCH + m)] += a * phi[(r, 6 + k)];
                }
            }
        }
    }
    // Φ = Φ_pc·A, A = I + dt·E (buoy drift): column v_s gains dt × column b of Φ_pc, which
    // is the unit vector of b (decay 1)
    for i in 0..tight::BUOY_STATES {
        for a in 0..2 {
            phi[(tight::BUOY + 3 * i + a, tight::SURFACE + a)] += dt;
        }
    }
    phi
}

/// One backward step of the RTS smoother for any linear(ised) model: from the filtered
/// x̂_k|k, P_k|k, the transition Φ_k and predicted P_k+1|k, x̂_k+1|k, and the smoothed
/// x̂_k+1|N, P_k+1|N, returns x̂_k|N, P_k|N (exactly symmetric). `None` when P_k+1|k is not
/// positive definite. `wrap` lists angle components whose differences are wrapped to (−π, π].
#[allow(clippy::too_many_arguments)]
pub fn rts_step<const M: usize>(
    x: &SVector<f64, M>,
    p: &SMatrix<f64, M, M>,
    phi: &SMatrix<f64, M, M>,
    p_pred: &SMatrix<f64, M, M>,
    x_pred: &SVector<f64, M>,
    x_next: &SVector<f64, M>,
    p_next: &SMatrix<f64, M, M>,
    wrap: &[usize],
) -> Option<(SVector<f64, M>, SMatrix<f64, M, M>)> {
    let chol = p_pred.cholesky()?;
    // C = P Φᵀ P_pred⁻¹  ⇔  Cᵀ = P_pred⁻¹ (Φ P)
    let ct = chol.solve(&(phi * p));
    let c = ct.transpose();
    let mut dx = x_next - x_pred;
    for &i in wrap {
        dx[i] = wrap_pi(dx[i]);
    }
    let mut xs = x + c * dx;
    for &i in wrap {
        xs[i] = wrap_pi(xs[i]);
    }
    let mut ps = p + c * (p_next - p_pred) * ct;
    super::update::symmetrise(&mut ps);
    (xs.iter().all(|v| v.is_finite()) && ps.iter().all(|v| v.is_finite())).then_some((xs, ps))
}

/// The fixed-interval smoother of the default mode.
pub struct Smoother;

impl Smoother {
    /// Smooths a recorded forward pass: one [`Smoothed`] per recorded step, in time order
    /// (its last is the final posterior, unchanged). `config` is the forward pass's tuning (Q
    /// and the decays are recomputed from it). A step whose backward update is not defined
    /// (a predicted covariance that is not positive definite) keeps its filtered estimate
    /// and restarts the recursion there.
    pub fn run(steps: &[Step], config: &NavConfig) -> Vec<Smoothed> {
        let mut out = Vec::with_capacity(steps.len());
        let Some(last) = steps.last() else {
            return out;
        };
        let nav = |x: &StateN, p: &CovN, t: f64| Smoothed {
            t,
            state: x.fixed_rows::<12>(0).into_owned(),
            covariance: p.fixed_view::<12, 12>(0, 0).into_owned(),
        };
        let mut xs = last.x;
        let mut ps = last.covariance();
        out.push(nav(&xs, &ps, last.t));
        for k in (0..steps.len() - 1).rev() {
            let s = &steps[k];
            let p = s.covariance();
            let d = tight::decay(config, s.dt);
            let phi = transition(&s.f(), &s.g(), s.dt, &d);
            let mut p_pred = phi * p * phi.transpose();
            let q = tight::process_noise_for(config, s.dt, &d, &s.q_nu);
            for i in 0..N {
                p_pred[(i, i)] += q[i];
            }
            // the forward pass's stabilizer remainder, g·gᵀ·dt on the ν block
            for i in 0..6 {
                for j in 0..6 {
                    p_pred[(state::U + i, state::U + j)] += s.fin[i] * s.fin[j] * s.dt;
                }
            }
            super::update::symmetrise(&mut p_pred);
            match rts_step(&s.x, &p, &phi, &p_pred, &s.x_pred, &xs, &ps, &[3, 5]) {
                Some((x, pk)) => {
                    xs = x;
                    ps = pk;
                }
                None => {
                    xs = s.x;
                    ps = p;
                }
            }
            out.push(nav(&xs, &ps, s.t));
        }
        out.reverse();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// A linear-Gaussian constant-velocity track (position measured, white acceleration):
    /// the RTS smoother's estimates equal the batch least-squares solution of the whole run
    /// (prior, every process step and every measurement stacked), and its covariances equal
    /// the inverse of that problem's information matrix, block by block.
    #[test]
    fn rts_equals_batch_least_squares_on_a_linear_gaussian_track() {
        let n = 40;
        let dt: f64 = 0.5;
        let phi = Matrix2::new(1.0, dt, 0.0, 1.0);
        let qa = 0.04;
        let q = Matrix2::new(
            qa * dt.powi(3) / 3.0,
            qa * dt * dt / 2.0,
            qa * dt * dt / 2.0,
            qa * dt,
        );
        let r: f64 = 0.25;
        let x0 = Vector2::new(1.0, 0.3);
        let p0 = Matrix2::new(4.0, 0.0, 0.0, 1.0);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let noise = Normal::new(0.0, r.sqrt()).unwrap();
        let mut truth = Vector2::new(0.0, 0.5);
        let z: Vec<f64> = (0..n)
            .map(|k| {
                if k > 0 {
                    truth = phi * truth + Vector2::new(0.01 * k as f64, -0.02);
                }
                truth.x + noise.sample(&mut rng)
            })
            .collect();
        // forward Kalman filter, recording (x_k|k, P_k|k, x_k+1|k, P_k+1|k)
        let h = nalgebra::RowVector2::new(1.0, 0.0);
        let (mut x, mut p) = (x0, p0);
        let mut filt = Vec::new();
        for k in 0..n {
            if k > 0 {
                x = phi * x;
                p = phi * p * phi.transpose() + q;
            }
            let s = (h * p * h.transpose())[(0, 0)] + r;
            let kg = p * h.transpose() / s;
            x += kg * (z[k] - (h * x)[(0, 0)]);
            p = (Matrix2::identity() - kg * h) * p;
            p = (p + p.transpose()) * 0.5;
            filt.push((x, p));
        }
        // backward RTS
        let mut sm = vec![(Vector2::zeros(), Matrix2::zeros()); n];
        sm[n - 1] = filt[n - 1];
        for k in (0..n - 1).rev() {
            let (xf, pf) = filt[k];
            let xp = phi * xf;
            let pp = phi * pf * phi.transpose() + q;
            sm[k] = rts_step(&xf, &pf, &phi, &pp, &xp, &sm[k + 1].0, &sm[k + 1].1, &[]).unwrap();
        }
        // batch least squares over the stacked states X = [x_0 … x_n−1]: minimise
        // ‖x_0 − x̄0‖²_P0⁻¹ + Σ ‖x_k − Φ x_k−1‖²_Q⁻¹ + Σ (z_k − H x_k)²/r
        let m = 2 * n;
        let mut info = DMatrix::<f64>::zeros(m, m);
        let mut rhs = DVector::<f64>::zeros(m);
        let add = |info: &mut DMatrix<f64>, i: usize, j: usize, b: &Matrix2<f64>| {
            for a in 0..2 {
                for c in 0..2 {
                    info[(2 * i + a, 2 * j + c)] += b[(a, c)];
                }
            }
        };
        let p0i = p0.try_inverse().unwrap();
        add(&mut info, 0, 0, &p0i);
        let b0 = p0i * x0;
        rhs[0] += b0.x;
        rhs[1] += b0.y;
        let qi = q.try_inverse().unwrap();
        for k in 1..n {
            add(&mut info, k, k, &qi);
            add(&mut info, k - 1, k - 1, &(phi.transpose() * qi * phi));
            add(&mut info, k, k - 1, &(-qi * phi));
            add(&mut info, k - 1, k, &(-phi.transpose() * qi));
        }
        for k in 0..n {
            info[(2 * k, 2 * k)] += 1.0 / r;
            rhs[2 * k] += z[k] / r;
        }
        let cov = info.clone().try_inverse().unwrap();
        let sol = &cov * &rhs;
        for k in 0..n {
            for a in 0..2 {
                assert!(
                    (sm[k].0[a] - sol[2 * k + a]).abs() < 1e-9,
                    "step {k} component {a}: RTS {} vs batch {}",
                    sm[k].0[a],
                    sol[2 * k + a]
                );
                for c in 0..2 {
                    assert!((sm[k].1[(a, c)] - cov[(2 * k + a, 2 * k + c)]).abs() < 1e-9);
                }
            }
            // and the smoother is at least as certain as the filter
            assert!(sm[k].1[(0, 0)] <= filt[k].1[(0, 0)] + 1e-12);
        }
    }

    /// A random linearisation with the model's structure: the kinematic rows of F from x,
    /// random hydrodynamic rows with zero x, y, z columns, G zero on the kinematic rows.
    fn structured(seed: u64) -> (StateN, CovN, SMatrix<f64, 12, 12>, Coupling) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = Normal::new(0.0, 1.0).unwrap();
        let x = StateN::from_fn(|_, _| n.sample(&mut rng));
        let l = CovN::from_fn(|_, _| n.sample(&mut rng));
        let p = l * l.transpose();
        let mut f = SMatrix::<f64, 12, 12>::zeros();
        let x12: crate::state::State12 = x.fixed_rows::<12>(0).into_owned();
        f.fixed_view_mut::<6, 12>(0, 0)
            .copy_from(&kinematics_jacobian(&x12));
        for r in 6..12 {
            for c in 3..12 {
                f[(r, c)] = n.sample(&mut rng);
            }
        }
        let mut g = Coupling::zeros();
        for r in 6..12 {
            for c in 0..COUPLED {
                g[(r, c)] = n.sample(&mut rng);
            }
        }
        (x, p, f, g)
    }

    /// The compact step gives back P, F and G bit for bit; a step beyond the capacity is
    /// counted, not stored; recording never reallocates (the storage stays where
    /// `with_capacity` put it); an F without the model's structure is counted as inexact.
    #[test]
    fn recorder_never_grows_reproduces_exactly_and_counts_what_did_not_fit() {
        let mut r = Recorder::with_capacity(2);
        let before = (r.steps.as_ptr(), r.steps.capacity());
        let cases: Vec<_> = (0..3).map(structured).collect();
        for (k, (x, p, f, g)) in cases.iter().enumerate() {
            r.push(k as f64, x, p, f, g, 0.02, x, &[0.0; 6], &[0.0; 6]);
        }
        assert_eq!((r.steps.as_ptr(), r.steps.capacity()), before);
        assert_eq!(r.steps().len(), 2);
        assert_eq!(r.dropped, 1);
        assert_eq!(r.inexact, 0);
        assert!(!r.complete());
        for (s, (_, p, f, g)) in r.steps().iter().zip(&cases) {
            assert_eq!(s.covariance(), *p);
            assert_eq!(s.f(), *f);
            assert_eq!(s.g(), *g);
        }
        assert_eq!(r.bytes_per_step(), 7096);
        let mut r = Recorder::with_capacity(2);
        let (x, p, mut f, g) = structured(9);
        f[(6, 0)] = 1.0;
        r.push(0.0, &x, &p, &f, &g, 0.02, &x, &[0.0; 6], &[0.0; 6]);
        assert_eq!((r.dropped, r.inexact), (0, 1));
        assert!(!r.complete());
    }

    /// The smoother's Φ is the forward pass's, the vertical current's column included: one
    /// [`tight::TightFilter::predict`] (state on, paper-disturbed tuning, a pitched vehicle
    /// at speed, a correlated P) equals [`transition`]·P·Φᵀ + Q_d, the dense form, to
    /// rounding (relative to |Φ||P||Φ|ᵀ); without Φ's c_D column the two differ.
    #[test]
    fn transition_is_the_forward_prediction_with_the_vertical_current() {
        let s = crate::scenario::Scenario::paper_disturbed();
        let cfg = NavConfig::tuned_for(&s);
        assert!(tight::vertical_current_on(&cfg));
        let vehicle = crate::vehicle::Vehicle::new(s.vehicle.clone());
        let mut process =
            super::super::process::Process::new(vehicle, cfg.process, cfg.jacobian_period);
        let x12 = State12::from_column_slice(&[
            1.0, 2.0, 5.0, 0.05, 0.2, 0.4, 1.2, 0.05, 0.1, 0.01, 0.02, -0.03,
        ]);
        let mut filter = tight::TightFilter::new(&x12, &cfg);
        filter.x[tight::VERTICAL_CURRENT] = 0.01;
        filter.x[tight::CURRENT] = 0.1;
        // a correlated P with the filter's initial variances (within every cap)
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let n = Normal::new(0.0, 1.0).unwrap();
        let l = CovN::from_fn(|_, _| n.sample(&mut rng));
        let c = l * l.transpose() + CovN::identity() * (N as f64);
        let sd = tight::initial_covariance(&cfg).diagonal().map(f64::sqrt);
        let p0 = CovN::from_fn(|i, j| c[(i, j)] / (c[(i, i)] * c[(j, j)]).sqrt() * sd[i] * sd[j]);
        filter.p = tight::Covariance::new(p0);
        let tau = process.thrust(&[60.0, 60.0, -40.0, -40.0, 10.0, 10.0]);
        let dt = 0.02;
        let (f, g) = filter.predict(&mut process, &tau, dt, &cfg);
        assert!(g.fixed_view::<6, 1>(6, 2).abs().max() > 1e-3, "{g}");
        let d = tight::decay(&cfg, dt);
        // the step's own PSD on ν (the constant one plus the drag's remainder,
        // nav::process_noise::drag_remainder_psd)
        let q_nu = process.noise().last();
        let mut q = CovN::from_diagonal(&tight::process_noise_for(&cfg, dt, &d, &q_nu));
        // the stabilizers' remainder (tight::filter_fin_remainder), g·gᵀ·dt on the ν block
        let fin = process.fin_remainder();
        assert!(fin.abs().max() > 0.0, "the remainder must be exercised");
        for i in 0..6 {
            for j in 0..6 {
                q[(state::U + i, state::U + j)] += fin[i] * fin[j] * dt;
            }
        }
        let dense = |phi: &CovN| phi * p0 * phi.transpose() + q;
        let phi = transition(&f, &g, dt, &d);
        let want = dense(&phi);
        let tol = (phi.abs() * p0.abs() * phi.abs().transpose() + q.abs()) * (64.0 * f64::EPSILON);
        let got = filter.covariance();
        let mut worst = 0.0f64;
        for c in 0..N {
            for r in 0..N {
                let e = (got[(r, c)] - want[(r, c)]).abs();
                assert!(
                    e <= tol[(r, c)],
                    "({r}, {c}): {} vs {}",
                    got[(r, c)],
                    want[(r, c)]
                );
                worst = worst.max(e / tol[(r, c)]);
            }
        }
        let mut g2 = g;
        g2.fixed_view_mut::<12, 1>(0, 2).fill(0.0);
        let without = dense(&transition(&f, &g2, dt, &d));
        let off = (0..N)
            .flat_map(|c| (0..N).map(move |r| (r, c)))
            .any(|(r, c)| (got[(r, c)] - without[(r, c)]).abs() > 10.0 * tol[(r, c)]);
        assert!(off, "the c_D column makes no difference (worst {worst})");
        // and the mismatch factors' columns (on in paper-disturbed's tuning)
        assert!(tight::mismatch_on(&cfg));
        let mut g3 = g;
        g3.fixed_view_mut::<12, 4>(0, 3).fill(0.0);
        let without = dense(&transition(&f, &g3, dt, &d));
        let off = (0..N)
            .flat_map(|c| (0..N).map(move |r| (r, c)))
            .any(|(r, c)| (got[(r, c)] - without[(r, c)]).abs() > 10.0 * tol[(r, c)]);
        assert!(off, "the mismatch columns make no difference");
    }

    /// Along a recorded default-mode run (paper-disturbed tuning: the vertical current on)
    /// fed only its thruster codes, every recorded step is a prediction and the next
    /// recorded posterior is the forward pass's P_k+1|k: the smoother's recomputed
    /// Φ_k P_k|k Φ_kᵀ + Q_k, from the recorded linearisation, step and process noise,
    /// equals it to rounding (relative to |Φ||P||Φ|ᵀ + Q) on every step, through the dive
    /// and the hold: the backward pass runs on the forward pass's own model.
    #[test]
    fn the_smoothers_prediction_is_the_forward_one_along_a_run() {
        use crate::measurement::MeasurementKind;
        let mut s = crate::scenario::Scenario::paper_disturbed();
        s.duration = 40.0;
        let cfg = NavConfig::tuned_for(&s);
        assert!(tight::vertical_current_on(&cfg));
        let mut sim = crate::sim::Simulation::new(&s, 1);
        let mut nav = crate::stepper::navigator(&s, &cfg, &s.initial_state(), 0.0);
        assert!(nav.start_recording(2100));
        let mut out = Vec::with_capacity(64);
        for k in 1..=2000u64 {
            out.clear();
            sim.advance(k as f64 * 0.02, &mut out);
            for m in out
                .iter()
                .filter(|m| matches!(m.kind, MeasurementKind::ThrusterCodes(_)))
            {
                let _ = nav.push(m);
            }
        }
        let rec = nav.finish_recording().unwrap();
        assert!(rec.complete());
        let steps = rec.steps();
        assert!(steps.len() > 1900, "{}", steps.len());
        let (mut coupled, mut factors) = (0, 0);
        for w in steps.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let d = tight::decay(&cfg, a.dt);
            let phi = transition(&a.f(), &a.g(), a.dt, &d);
            let p = a.covariance();
            let mut q = CovN::from_diagonal(&tight::process_noise_for(&cfg, a.dt, &d, &a.q_nu));
            for i in 0..6 {
                for j in 0..6 {
                    q[(state::U + i, state::U + j)] += a.fin[i] * a.fin[j] * a.dt;
                }
            }
            let want = phi * p * phi.transpose() + q;
            // |Q|: the remainder's off-diagonal products can be negative
            let tol =
                (phi.abs() * p.abs() * phi.abs().transpose() + q.abs()) * (64.0 * f64::EPSILON);
            let got = b.covariance();
            for c in 0..N {
                for r in 0..=c {
                    let e = (got[(r, c)] - want[(r, c)]).abs();
                    assert!(
                        e <= tol[(r, c)],
                        "t {} ({r}, {c}): {} vs {}",
                        a.t,
                        got[(r, c)],
                        want[(r, c)]
                    );
                }
            }
            coupled += usize::from(a.g().fixed_view::<6, 1>(6, 2).abs().max() > 0.0);
            factors += usize::from(a.g().fixed_view::<6, 4>(6, 3).abs().max() > 0.0);
        }
        assert!(coupled > 1900, "{coupled} steps with the c_D column");
        assert!(factors > 1900, "{factors} steps with the mismatch columns");
    }

    /// The RTS smoother over recorded paper missions (seeds 3–8, 120 s each, pooled after
    /// 20 s): below the forward filter's RMSE on every position axis (both against the truth
    /// at the same instants), and its covariance never above the filter's. Pooled because a
    /// single run can lose on an axis by chance: with the measured Q floors seed 3 alone has
    /// x smoothed 0.0025 m against 0.0019 m forward (measured seeds 1–8: seeds 3, 7 lose on
    /// x, 8 on z; pooled the smoother wins on every axis).
    #[test]
    fn smoother_beats_the_forward_filter_on_the_paper_mission() {
        let s = crate::scenario::Scenario::paper();
        let secs = 120.0;
        let steps = (secs / 0.02f64).round() as u64;
        let (mut se_f, mut se_s, mut n) = ([0.0; 3], [0.0; 3], 0.0);
        for seed in 3..=8u64 {
            let mut sim = crate::sim::Simulation::new(&s, seed);
            let cfg = NavConfig::tuned_for(&s);
            let guess = crate::mission::initial_guess(&s.initial_state(), cfg.init_variance, seed);
            let mut nav = crate::stepper::navigator(&s, &cfg, &guess, 0.0);
            assert!(nav.start_recording(steps as usize + 10));
            let mut truth: Vec<(f64, [f64; 3])> = Vec::with_capacity(steps as usize);
            let mut filtered: Vec<([f64; 3], [f64; 3])> = Vec::with_capacity(steps as usize);
            let mut out = Vec::with_capacity(64);
            for k in 1..=steps {
                out.clear();
                sim.advance(k as f64 * 0.02, &mut out);
                for m in &out {
                    let _ = nav.push(m);
                }
                let (tr, e) = (sim.truth().vehicle, nav.estimate());
                truth.push((e.t, [tr[0], tr[1], tr[2]]));
                let var = [0, 1, 2].map(|i| e.covariance[(i, i)]);
                filtered.push(([e.state[0], e.state[1], e.state[2]], var));
            }
            let rec = nav.finish_recording().unwrap();
            assert!(rec.complete(), "dropped {}", rec.dropped);
            let smoothed = Smoother::run(rec.steps(), nav.config());
            assert_eq!(smoothed.len(), rec.steps().len());
            // the smoothed estimate at each evaluation instant (the recorded steps are the
            // filter's prediction sub-steps: the same 0.02 s grid here)
            let mut j = 0;
            for ((t, x), (xf, pf)) in truth.iter().zip(&filtered) {
                while j + 1 < smoothed.len() && smoothed[j].t < t - 1e-9 {
                    j += 1;
                }
                let sm = &smoothed[j];
                if (sm.t - t).abs() > 1e-9 || *t < 20.0 {
                    continue;
                }
                for a in 0..3 {
                    se_f[a] += (xf[a] - x[a]).powi(2);
                    se_s[a] += (sm.state[a] - x[a]).powi(2);
                    assert!(
                        sm.covariance[(a, a)] <= pf[a] * (1.0 + 1e-9),
                        "seed {seed} t {t} axis {a}"
                    );
                }
                n += 1.0;
            }
        }
        assert!(n > 6.0 * 4000.0, "{n} matched instants");
        let rmse = |se: [f64; 3]| se.map(|v| (v / n).sqrt());
        let (f, sm) = (rmse(se_f), rmse(se_s));
        eprintln!("paper missions after 20 s: forward RMSE {f:?}, smoothed {sm:?}");
        for a in 0..3 {
            assert!(
                sm[a] < f[a],
                "axis {a}: smoothed {} vs forward {}",
                sm[a],
                f[a]
            );
        }
    }
}
