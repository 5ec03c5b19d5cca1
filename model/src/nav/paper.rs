//! Paper mode, eqs. (32)–(37), made discrete-time and multi-rate: the 12-state EKF over
//! [η; ν] with the shared process model, measurement = [slant-range fix x, y; depth;
//! attitude; MRC velocity; rates] with C = I, P0 = `paper_p0`·I, Q = 0, R of eq. (37).
//! Each sensor is fused when it arrives, through the rows of C = I that it provides; a
//! held (zero-order-hold) value is never fused twice. No innovation gate (the paper has none);
//! NIS is still computed and reported.
//!
//! MRC (eq. 36) needs the IMU and DVL velocities of the same instant: the first of the two to
//! arrive is held until its partner with the same timestamp arrives, or until time moves on,
//! when it is fused alone with its own channel.
//!
//! Where the state lives: the filter's x̂ and P are the navigator's
//! [`Estimate`](super::Estimate)'s `state` and `covariance` themselves, borrowed for each
//! operation through a [`PaperView`]; [`PaperFilter`] keeps only what the estimate does not
//! (the held velocity). Why: with its own copy, the navigator copied P (1152 bytes) into the
//! estimate after every measurement, ≈ 6 % of the paper-mode cycle (PERFORMANCE.md).
//!
//! P is a [`Covariance`]: beside the matrix it keeps whether P met its variance caps at its
//! last conditioning, which the fusions then skip (the default mode's same skip, the same
//! type). The verdict lives with P, not with [`PaperFilter`]: the estimate's P has writers
//! beyond this module (the navigator's default-mode copy into the same field, tests), and
//! a flag beside it would have had to be cleared by each of them.

use nalgebra::{SVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::config::NavConfig;
use super::covariance::Covariance;
use super::mrc::combine_velocity;
use super::process::{predict_covariance, Process};
use super::update::{update, Batch, Row, UpdateResult};
use crate::angle::wrap_pi;
use crate::measurement::MeasurementKind;
use crate::state::{self, Cov12, State12};

/// A velocity sample waiting for its MRC partner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PendingVelocity {
    /// Sample time, s.
    pub t: f64,
    /// IMU velocity, if that channel sampled at `t`.
    pub imu: Option<[f64; 3]>,
    /// DVL velocity components, if that channel sampled at `t`.
    pub dvl: Option<[Option<f64>; 3]>,
}

/// The paper-mode filter's state besides x̂ and P (which the navigator's estimate holds,
/// module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PaperFilter {
    /// Velocity held for MRC pairing.
    pub pending: Option<PendingVelocity>,
}

impl PaperFilter {
    /// The filter `pending` over x̂ = `x`, P = `p`, for one operation. P's caps' verdict is
    /// P's own ([`Covariance`]): whoever writes P outside the view's operations forgets it
    /// by writing (`Covariance::write`), so any pair can be viewed.
    pub fn view<'a>(&'a mut self, x: &'a mut State12, p: &'a mut Covariance<12>) -> PaperView<'a> {
        PaperView {
            x,
            p,
            pending: &mut self.pending,
        }
    }
}

/// P0 = `paper_p0`·I (eq. 37), the covariance x̂0 starts with.
pub fn initial_covariance(cfg: &NavConfig) -> Cov12 {
    Cov12::identity() * cfg.paper_p0
}

/// The paper-mode filter: x̂ and P where they are kept (the navigator's estimate, or any
/// pair a caller owns) and the held velocity.
#[derive(Debug)]
pub struct PaperView<'a> {
    /// [η; ν] estimate.
    pub x: &'a mut State12,
    /// Its covariance, with its caps' verdict: the prediction reaches it
    /// ([`Covariance::condition`]), the fusions keep it ([`Covariance::tracked`]: while P
    /// met its caps they skip the caps' check).
    pub p: &'a mut Covariance<12>,
    /// Velocity held for MRC pairing.
    pub pending: &'a mut Option<PendingVelocity>,
}

/// The caps beyond the navigation states' (`condition`'s `bias_caps`): paper mode has no
/// states beyond them. A constant, not `SVector::zeros()` at the call: the fusions that skip
/// the caps' check then do not build the vector they do not read (≈ 5 instructions a fusion).
const NO_BIAS_CAPS: SVector<f64, 12> =
    SVector::from_array_storage(nalgebra::ArrayStorage([[0.0; 12]]));

/// Timestamps closer than this are "the same instant" for MRC pairing, s.
pub const SAME_INSTANT: f64 = 1e-9;

impl PaperView<'_> {
    /// One prediction step with Q = 0.
    pub fn predict(&mut self, process: &mut Process, tau: &Vector6<f64>, dt: f64) {
        // the paper's model has no current: f_e = 0
        let (f, next) = process.linearise_and_propagate(self.x, tau, &Vector3::zeros(), dt);
        if next.iter().all(|v| v.is_finite()) {
            *self.x = next;
        }
        predict_covariance(
            self.p.write(),
            f,
            None,
            dt,
            &SVector::<f64, 12>::from_element(1.0),
            &SVector::<f64, 12>::zeros(), // Q = 0, eq. (37)
        );
        self.p.condition(self.x, &NO_BIAS_CAPS);
    }

    /// Fuses rows `first..first+n` of C = I with values `z` (angles wrapped for φ θ ψ).
    pub fn fuse_rows(
        &mut self,
        first: usize,
        z: &[Option<f64>],
        cfg: &NavConfig,
    ) -> Option<UpdateResult> {
        self.fuse_at(first, z, cfg)
    }

    /// [`Self::fuse_rows`], inlined where it is called with its rows known (this module's
    /// fusions: `first` and the length of `z` constants): the batch is then assembled from
    /// constant rows without the index's bounds checks and the angle test per row (out of
    /// line, ≈ 190 instructions a fusion besides the update).
    #[inline(always)]
    fn fuse_at(
        &mut self,
        first: usize,
        z: &[Option<f64>],
        cfg: &NavConfig,
    ) -> Option<UpdateResult> {
        let mut b = Batch::default();
        for (k, zk) in z.iter().enumerate() {
            if let Some(zk) = zk {
                let i = first + k;
                let mut y = zk - self.x[i];
                if (state::PHI..=state::PSI).contains(&i) {
                    y = wrap_pi(y);
                }
                b.push(Row::unit(i), y, cfg.paper_r[i]);
            }
        }
        if b.m == 0 {
            return None;
        }
        // an applied update lowers every variance or leaves it and a refused one leaves P
        // (`Covariance::tracked`): while P met its caps, the angles' wrap and clamp alone
        // then (`keep_in_chart`), the same bits as `condition`
        let res = self.p.tracked(self.x, &NO_BIAS_CAPS, |x, p| {
            update(x, p, &b, f64::INFINITY)
        });
        Some(res)
    }

    /// Fuses the held velocity through MRC (eq. 36), rows u, v, w of C = I.
    pub fn flush(&mut self, cfg: &NavConfig) -> Option<UpdateResult> {
        let pv = self.pending.take()?;
        let c = combine_velocity(
            pv.imu,
            cfg.sigma_imu_velocity.powi(2),
            pv.dvl,
            cfg.sigma_dvl.powi(2),
        );
        let z = [
            c[0].map(|c| c.value),
            c[1].map(|c| c.value),
            c[2].map(|c| c.value),
        ];
        self.fuse_at(state::U, &z, cfg)
    }

    /// Holds a velocity sample; returns the result of a fusion if this sample completed a
    /// pair (IMU + DVL at the same instant) or pushed out an incomplete one.
    pub fn hold_velocity(
        &mut self,
        t: f64,
        kind: &MeasurementKind,
        cfg: &NavConfig,
    ) -> Option<UpdateResult> {
        let mut out = None;
        let fits = |p: &PendingVelocity| {
            (p.t - t).abs() <= SAME_INSTANT
                && match kind {
                    MeasurementKind::ImuVelocity(_) => p.imu.is_none(),
                    _ => p.dvl.is_none(),
                }
        };
        if let Some(p) = &*self.pending {
            if !fits(p) {
                out = self.flush(cfg);
            }
        }
        let p = self.pending.get_or_insert(PendingVelocity {
            t,
            imu: None,
            dvl: None,
        });
        match kind {
            MeasurementKind::ImuVelocity(v) => p.imu = Some([v.x, v.y, v.z]),
            MeasurementKind::Dvl { u, v, w } => p.dvl = Some([Some(*u), Some(*v), *w]),
            _ => {}
        }
        if p.imu.is_some() && p.dvl.is_some() {
            out = self.flush(cfg);
        }
        out
    }

    /// Fuses a two-circle fix [x, y] (rows x, y of C = I).
    pub fn fuse_fix(
        &mut self,
        xy: &nalgebra::Vector2<f64>,
        cfg: &NavConfig,
    ) -> Option<UpdateResult> {
        self.fuse_at(state::X, &[Some(xy.x), Some(xy.y)], cfg)
    }

    /// Fuses depth, attitude or rates (the rows they provide).
    pub fn fuse_direct(&mut self, kind: &MeasurementKind, cfg: &NavConfig) -> Option<UpdateResult> {
        let v3 = |v: &Vector3<f64>| [Some(v.x), Some(v.y), Some(v.z)];
        match kind {
            MeasurementKind::Depth(z) => self.fuse_at(state::Z, &[Some(*z)], cfg),
            MeasurementKind::Attitude(a) => self.fuse_at(state::PHI, &v3(a), cfg),
            MeasurementKind::AngularRate(w) => self.fuse_at(state::P, &v3(w), cfg),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::Vehicle;
    use nalgebra::Vector3;

    /// The bits of x̂ and P.
    fn bits(x: &State12, p: &Cov12) -> Vec<u64> {
        x.iter().chain(p.iter()).map(|v| v.to_bits()).collect()
    }

    /// The updates that skip the caps check (the verdict kept with P) give what the
    /// checked ones give, bit for bit: a filter and a twin whose verdict is dropped before
    /// every operation run 20 s of 50 Hz paper-mode sensors (the first prediction starting
    /// from a P0 above the angles' and rates' caps, so that `condition` rescales once and the
    /// verdict starts false), compared after every operation; most updates take the skip.
    #[test]
    fn the_updates_that_skip_the_caps_check_are_the_checked_ones_bit_for_bit() {
        let cfg = NavConfig {
            paper_p0: 400.0,
            ..NavConfig::default()
        };
        let mut process = Process::new(Vehicle::mmt300(), cfg.process, cfg.jacobian_period);
        let tau = process.command(&[60.0, 60.0, 60.0, 60.0, 0.0, 0.0]);
        let mut x = State12::zeros();
        x[state::Z] = 15.0;
        x[state::PSI] = 3.1;
        x[state::U] = 1.0;
        let mut p = Covariance::new(initial_covariance(&cfg));
        let (mut f, mut twin) = (PaperFilter::default(), PaperFilter::default());
        let (mut xt, mut pt) = (x, p);
        let mut process_t = process.clone();
        let (mut skipped, mut checked) = (0, 0);
        for k in 1..=1000 {
            let t = f64::from(k) * 0.02;
            let s = (0.3 * t).sin();
            // ψ near ±π: the wrap is exercised
            let kinds = [
                MeasurementKind::Attitude(Vector3::new(0.01 * s, 0.02, 3.1 + 0.1 * s)),
                MeasurementKind::AngularRate(Vector3::new(0.0, 0.0, 0.03 * s)),
                MeasurementKind::Depth(15.0 + s),
            ];
            pt.forget();
            f.view(&mut x, &mut p).predict(&mut process, &tau, 0.02);
            twin.view(&mut xt, &mut pt)
                .predict(&mut process_t, &tau, 0.02);
            assert_eq!(bits(&x, &p), bits(&xt, &pt), "prediction {k}");
            for kind in &kinds {
                if p.caps_met() {
                    skipped += 1;
                } else {
                    checked += 1;
                }
                pt.forget();
                let r = f.view(&mut x, &mut p).fuse_direct(kind, &cfg);
                let rt = twin.view(&mut xt, &mut pt).fuse_direct(kind, &cfg);
                assert_eq!(r, rt, "{kind:?} at {k}");
                assert!(matches!(r, Some(UpdateResult::Applied { .. })), "{r:?}");
                assert_eq!(bits(&x, &p), bits(&xt, &pt), "{kind:?} at {k}");
            }
            let vel = MeasurementKind::ImuVelocity(Vector3::new(1.0 + 0.1 * s, 0.01, 0.0));
            pt.forget();
            let r = f.view(&mut x, &mut p).hold_velocity(t, &vel, &cfg);
            let rt = twin.view(&mut xt, &mut pt).hold_velocity(t, &vel, &cfg);
            assert_eq!(r, rt);
            assert_eq!(bits(&x, &p), bits(&xt, &pt), "velocity at {k}");
        }
        assert!(
            checked >= 1,
            "the first prediction's rescale is checked: {checked}"
        );
        assert!(skipped > 2900, "skipped {skipped}, checked {checked}");
    }

    /// A P rescaled by the prediction (above its caps) is not said to meet them: the next
    /// update checks it, and its verdict is kept.
    #[test]
    fn a_rescaled_prediction_leaves_the_verdict_false() {
        let cfg = NavConfig {
            paper_p0: 400.0,
            ..NavConfig::default()
        };
        let mut process = Process::new(Vehicle::mmt300(), cfg.process, cfg.jacobian_period);
        let mut x = State12::zeros();
        let mut p = Covariance::new(initial_covariance(&cfg));
        let mut f = PaperFilter::default();
        assert!(!p.caps_met());
        f.view(&mut x, &mut p)
            .predict(&mut process, &Vector6::zeros(), 0.02);
        assert!(!p.caps_met(), "P0 = 400 I is above the angles' cap of 10");
        // the angles' and rates' variances brought well below their caps (the rescale can
        // leave one an ulp above)
        for kind in [
            MeasurementKind::Attitude(Vector3::zeros()),
            MeasurementKind::AngularRate(Vector3::zeros()),
        ] {
            let r = f.view(&mut x, &mut p).fuse_direct(&kind, &cfg);
            assert!(matches!(r, Some(UpdateResult::Applied { .. })));
        }
        assert!(p.caps_met(), "{:?}", p.diagonal());
        // a write outside the view's operations forgets it
        p.write()[(0, 0)] = 0.5;
        assert!(!p.caps_met());
    }
}
