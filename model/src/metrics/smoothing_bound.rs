//! The **smoothing PCRLB of the truth**: the lower bound on the mean-square error of any
//! estimator of the truth's state at time k that uses *every* measurement of the run (a
//! fixed-interval smoother's bound), beside the forward bound of [`super::pcrlb`], which uses
//! the measurements up to k only.
//!
//! # The recursion
//!
//! Šimandl, Královec & Tichavský (*Filtering, predictive, and smoothing Cramér–Rao bounds for
//! discrete-time nonlinear dynamic systems*, Automatica 37(11), 2001) write the bound of the
//! whole trajectory x₀…x_N as the inverse of its information matrix, block tridiagonal with
//! blocks E[Fᵀ Q⁻¹ F], −E[Fᵀ Q⁻¹], Q⁻¹ + E[Hᵀ R⁻¹ H]; the smoothing bound at k is the k-th
//! diagonal block of that inverse. With the expectations taken along the true trajectory (the
//! convention of [`super::pcrlb`]: one true trajectory per run, the bound averaged over the
//! runs), those blocks are the information matrix of a linear-Gaussian system with the
//! bound's own Φ_k, Q_k, H_k, R_k, and the diagonal blocks of its inverse are that system's
//! Rauch–Tung–Striebel covariances. So the smoothing bound is the RTS backward pass run on the
//! forward bound B_k = J_k⁻¹:
//!
//! ```text
//! B⁻_{k+1}  = Φ_k B_k Φ_kᵀ + Q_k                       (the forward prediction, recomputed bit for bit)
//! C_k       = B_k Φ_kᵀ (B⁻_{k+1})⁻¹
//! B^s_k     = B_k + C_k (B^s_{k+1} − B⁻_{k+1}) C_kᵀ,   B^s_N = B_N
//! ```
//!
//! over every prediction sub-step of the forward bound (a measurement update does not change
//! the smoothed bound of its instant; it enters through B_k). This covariance form needs
//! neither Q nor J invertible, only B⁻_{k+1} on the states that are random at all: a state the
//! truth knows exactly (a bias of σ = 0, a gust that is off) has zero rows in every B and is
//! left out of the inverse (its smoothed bound is 0, as its forward one). If B⁻ is singular on
//! the remaining states the step uses the pseudo-inverse (counted:
//! [`SmoothedBoundRun::pseudo_inverse_steps`]); if even that fails, the forward bound is kept
//! at that step (counted: [`SmoothedBoundRun::fallback_steps`]; there the figure is not a
//! valid smoothing bound, and the reports say so).
//!
//! Consequences, tested below: B^s_k ≤ B_k at every step (the smoother knows more), B^s_N =
//! B_N (at the last instant both have seen the same data), and on a linear-Gaussian model
//! the bound equals the closed-form RTS covariance.
//!
//! # Memory: a checkpointed forward pass
//!
//! The backward pass needs every sub-step's B_k and Φ_k, Q_k (≈ 7 kB a sub-step for two
//! buoys: 1.3 GB for the one-hour survey). Instead the forward pass keeps a copy of the truth
//! and of the bound every [`SEGMENT`] evaluation steps; the backward pass replays one segment
//! at a time from its checkpoint (the same seeded simulation, so bit for bit the same truth and
//! the same B_k: checked, [`SmoothedBoundRun::replay_mismatches`]), records it and runs the RTS
//! step back through it. Memory is O(run/SEGMENT + SEGMENT) instead of O(run); the cost is a
//! second forward pass.

use nalgebra::{DMatrix, DVector};

use super::pcrlb::{InformationRecursion, Pcrlb, PcrlbRun, Transition, TruthPoint};
use crate::measurement::Measurement;
use crate::scenario::Scenario;
use crate::sim::Simulation;

/// Evaluation steps between two checkpoints of the forward pass (10 s at 0.02 s).
pub const SEGMENT: usize = 500;

/// The forward bound's prediction sub-steps of one segment, recorded for the backward pass:
/// per sub-step B_k (upper triangle) and Φ_k, Q_k in the structured form of
/// [`InformationRecursion::predict_structured`], in one flat buffer reused segment after
/// segment.
#[derive(Debug, Clone)]
pub struct Recording {
    n: usize,
    k: usize,
    /// Coupling columns m and first column c0 (m = 0: none).
    m: usize,
    c0: usize,
    stride: usize,
    data: Vec<f64>,
    len: usize,
    /// Sub-steps whose shape did not match the declared one (not recorded).
    pub mismatched: u64,
}

impl Recording {
    /// For states of dimension `n`, a dense top block of size `k` and an optional coupling of
    /// `m` columns from column `c0`.
    pub fn new(n: usize, k: usize, coupling: Option<(usize, usize)>) -> Self {
        let (m, c0) = coupling.unwrap_or((0, 0));
        let stride = n * (n + 1) / 2 + k * k + 1 + k * m + 2 * n + 1 + k * k;
        Self {
            n,
            k,
            m,
            c0,
            stride,
            data: Vec::new(),
            len: 0,
            mismatched: 0,
        }
    }

    /// Bytes one recorded sub-step takes.
    pub fn bytes_per_step(&self) -> usize {
        self.stride * std::mem::size_of::<f64>()
    }

    /// Recorded sub-steps.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when nothing is recorded.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Forgets the sub-steps (keeps the buffer).
    pub fn clear(&mut self) {
        self.data.clear();
        self.len = 0;
    }

    /// Appends one sub-step; false (and nothing stored) when its shape is not the declared one.
    pub fn push(&mut self, tr: &Transition) -> bool {
        let (n, k, m) = (self.n, self.k, self.m);
        let coupling_ok = match tr.coupling {
            None => true,
            Some((c, c0)) => c.nrows() == k && c.ncols() == m && c0 == self.c0,
        };
        if tr.before.nrows() != n
            || tr.a.nrows() != k
            || tr.a.ncols() != k
            || tr.decay.len() != n
            || tr.q.len() != n
            || tr.q_top.is_some_and(|q| q.nrows() != k || q.ncols() != k)
            || !coupling_ok
        {
            self.mismatched += 1;
            return false;
        }
        let d = &mut self.data;
        for c in 0..n {
            for r in 0..=c {
                d.push(tr.before[(r, c)]);
            }
        }
        d.extend(tr.a.iter());
        match tr.coupling {
            Some((c, _)) => {
                d.push(1.0);
                d.extend(c.iter());
            }
            None => {
                d.push(0.0);
                d.extend(std::iter::repeat_n(0.0, k * m));
            }
        }
        d.extend(tr.decay.iter());
        d.extend(tr.q.iter());
        match tr.q_top {
            Some(q) => {
                d.push(1.0);
                d.extend(q.iter());
            }
            None => {
                d.push(0.0);
                d.extend(std::iter::repeat_n(0.0, k * k));
            }
        }
        self.len += 1;
        true
    }

    /// Sub-step `i` unpacked: B, A, the coupling, decay, q, q_top.
    fn get(&self, i: usize) -> Unpacked {
        let (n, k, m) = (self.n, self.k, self.m);
        let s = &self.data[i * self.stride..(i + 1) * self.stride];
        let mut b = DMatrix::zeros(n, n);
        let mut o = 0;
        for c in 0..n {
            for r in 0..=c {
                b[(r, c)] = s[o];
                b[(c, r)] = s[o];
                o += 1;
            }
        }
        let a = DMatrix::from_column_slice(k, k, &s[o..o + k * k]);
        o += k * k;
        let has_c = s[o] != 0.0;
        o += 1;
        let coupling = has_c.then(|| DMatrix::from_column_slice(k, m, &s[o..o + k * m]));
        o += k * m;
        let decay = DVector::from_column_slice(&s[o..o + n]);
        o += n;
        let q = DVector::from_column_slice(&s[o..o + n]);
        o += n;
        let has_q = s[o] != 0.0;
        o += 1;
        let q_top = has_q.then(|| DMatrix::from_column_slice(k, k, &s[o..o + k * k]));
        Unpacked {
            b,
            a,
            coupling,
            decay,
            q,
            q_top,
        }
    }

    /// The RTS step back through sub-step `i`: B^s_i from B^s_{i+1} (module docs).
    pub fn backward(&self, i: usize, next: &DMatrix<f64>) -> Backward {
        let u = self.get(i);
        let (n, k) = (self.n, self.k);
        // B⁻ exactly as the forward pass computed it
        let mut pred = InformationRecursion::new(u.b.clone());
        pred.predict_structured(
            &u.a,
            u.coupling.as_ref().map(|c| (c, self.c0)),
            &u.decay,
            &u.q,
            u.q_top.as_ref(),
        );
        let bp = pred.bound();
        // dense Φ: [[A, 0, C at c0], [0, diag(decay)]]
        let mut phi = DMatrix::zeros(n, n);
        phi.view_mut((0, 0), (k, k)).copy_from(&u.a);
        if let Some(c) = &u.coupling {
            phi.view_mut((0, self.c0), (k, self.m)).copy_from(c);
        }
        for j in k..n {
            phi[(j, j)] = u.decay[j];
        }
        // the states that are random at all
        let active: Vec<usize> = (0..n).filter(|&j| bp[(j, j)] > 0.0).collect();
        let sel = |mat: &DMatrix<f64>| {
            DMatrix::from_fn(active.len(), active.len(), |r, c| {
                mat[(active[r], active[c])]
            })
        };
        let (b, p, f, s) = (sel(&u.b), sel(bp), sel(&phi), sel(next));
        let fb = &f * &b;
        let (ct, how) = match p.clone().cholesky() {
            Some(ch) => (Some(ch.solve(&fb)), How::Cholesky),
            None => (
                p.clone()
                    .pseudo_inverse(1e-12 * p.amax())
                    .ok()
                    .map(|pi| pi * &fb),
                How::PseudoInverse,
            ),
        };
        let smoothed = ct.and_then(|ct| {
            let c = ct.transpose();
            let mut bs = &b + &c * (&s - &p) * &ct;
            for r in 0..bs.nrows() {
                for q in (r + 1)..bs.ncols() {
                    let v = 0.5 * (bs[(r, q)] + bs[(q, r)]);
                    bs[(r, q)] = v;
                    bs[(q, r)] = v;
                }
            }
            bs.iter().all(|v| v.is_finite()).then_some(bs)
        });
        match smoothed {
            Some(bs) => {
                let mut out = DMatrix::zeros(n, n);
                for (r, &i) in active.iter().enumerate() {
                    for (c, &j) in active.iter().enumerate() {
                        out[(i, j)] = bs[(r, c)];
                    }
                }
                Backward { bound: out, how }
            }
            None => Backward {
                bound: u.b,
                how: How::Fallback,
            },
        }
    }
}

struct Unpacked {
    b: DMatrix<f64>,
    a: DMatrix<f64>,
    coupling: Option<DMatrix<f64>>,
    decay: DVector<f64>,
    q: DVector<f64>,
    q_top: Option<DMatrix<f64>>,
}

/// How a backward step inverted B⁻.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum How {
    /// Positive definite: Cholesky.
    Cholesky,
    /// Singular on the random states: the pseudo-inverse.
    PseudoInverse,
    /// Neither worked: the forward bound kept.
    Fallback,
}

/// One backward step's result.
#[derive(Debug, Clone)]
pub struct Backward {
    /// B^s_i.
    pub bound: DMatrix<f64>,
    /// How it was computed.
    pub how: How,
}

/// The forward and the smoothing bound of one run on the evaluation grid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SmoothedBoundRun {
    /// The forward PCRLB (equal to [`super::pcrlb::along_truth`]'s).
    pub forward: PcrlbRun,
    /// The smoothing PCRLB on the same grid.
    pub smoothed: PcrlbRun,
    /// Prediction sub-steps of the run.
    pub sub_steps: u64,
    /// Backward steps that needed the pseudo-inverse.
    pub pseudo_inverse_steps: u64,
    /// Backward steps that kept the forward bound (not a valid smoothing bound there).
    pub fallback_steps: u64,
    /// Samples whose replayed forward bound differed from the first pass (0 when the
    /// checkpoints replay the run exactly) plus sub-steps not recorded.
    pub replay_mismatches: u64,
    /// Bytes one recorded sub-step takes.
    pub bytes_per_sub_step: usize,
}

/// The truth, its sensors and the forward bound, advanced one evaluation step at a time (the
/// loop of [`super::pcrlb::along_truth`]).
#[derive(Clone)]
struct Walker {
    sim: Simulation,
    bound: Pcrlb,
    start: TruthPoint,
    k: u64,
    buf: Vec<Measurement>,
}

impl Walker {
    fn new(scenario: &Scenario, seed: u64, prior_variance: f64) -> Self {
        let sim = Simulation::new(scenario, seed);
        let bound = Pcrlb::new(scenario, prior_variance, sim.time());
        let start = TruthPoint::of(sim.truth(), sim.sensors().range_biases().1);
        Self {
            sim,
            bound,
            start,
            k: 0,
            buf: Vec::with_capacity(64),
        }
    }

    /// One evaluation step; each prediction sub-step goes to `visit`. The bound's position
    /// variance at the step end.
    fn step(&mut self, step: f64, visit: &mut impl FnMut(&Transition)) -> (f64, [f64; 3]) {
        self.k += 1;
        let t = self.k as f64 * step;
        self.buf.clear();
        self.sim.advance(t, &mut self.buf);
        let end = TruthPoint::of(self.sim.truth(), self.sim.sensors().range_biases().1);
        for m in &self.buf {
            self.bound.predict_with(&self.start, m.t, &mut *visit);
            self.bound.measure(&end, &m.kind);
        }
        self.bound.predict_with(&self.start, t, &mut *visit);
        self.start = end;
        (t, self.bound.position_variance())
    }
}

/// The forward and smoothing bounds of `scenario`'s truth (seed `seed`), sampled every
/// `step` seconds like [`super::pcrlb::along_truth`], checkpointed every [`SEGMENT`] steps.
pub fn along_truth(
    scenario: &Scenario,
    seed: u64,
    prior_variance: f64,
    step: f64,
) -> SmoothedBoundRun {
    along_truth_segmented(scenario, seed, prior_variance, step, SEGMENT)
}

/// [`along_truth`] with checkpoints every `segment` evaluation steps.
pub fn along_truth_segmented(
    scenario: &Scenario,
    seed: u64,
    prior_variance: f64,
    step: f64,
    segment: usize,
) -> SmoothedBoundRun {
    let segment = segment.max(1);
    let mut w = Walker::new(scenario, seed, prior_variance);
    let layout = w.bound.layout();
    let mut out = SmoothedBoundRun::default();
    let mut checkpoints: Vec<(usize, Walker)> = Vec::new();
    let mut samples = 0usize;
    let mut sub_steps = 0u64;
    while !w.sim.finished() {
        if samples.is_multiple_of(segment) {
            checkpoints.push((samples, w.clone()));
        }
        let (t, v) = w.step(step, &mut |_: &Transition| sub_steps += 1);
        out.forward.t.push(t);
        out.forward.position_variance.push(v);
        samples += 1;
    }
    out.forward.noiseless_vehicle = w.bound.noiseless_vehicle();
    out.sub_steps = sub_steps;
    out.smoothed = out.forward.clone();
    let mut rec = Recording::new(layout.dim(), 12, Some((3, layout.gust())));
    out.bytes_per_sub_step = rec.bytes_per_step();
    // B^s at the end of the run is the forward bound there
    let mut next = w.bound.bound().clone();
    let mut end = samples;
    let mut at: Vec<(usize, usize)> = Vec::with_capacity(segment.min(samples));
    for (first, cp) in checkpoints.iter().rev() {
        let mut cw = cp.clone();
        rec.clear();
        at.clear();
        for g in *first..end {
            let (_, v) = cw.step(step, &mut |tr: &Transition| {
                rec.push(tr);
            });
            if v != out.forward.position_variance[g] {
                out.replay_mismatches += 1;
            }
            // the sample at this step end is where the next sub-step starts
            at.push((g, rec.len()));
        }
        out.replay_mismatches += std::mem::take(&mut rec.mismatched);
        let mut j = at.len();
        let mut i = rec.len();
        loop {
            while j > 0 && at[j - 1].1 == i {
                j -= 1;
                let g = at[j].0;
                out.smoothed.position_variance[g] = [next[(0, 0)], next[(1, 1)], next[(2, 2)]];
            }
            if i == 0 {
                break;
            }
            i -= 1;
            let b = rec.backward(i, &next);
            match b.how {
                How::Cholesky => {}
                How::PseudoInverse => out.pseudo_inverse_steps += 1,
                How::Fallback => out.fallback_steps += 1,
            }
            next = b.bound;
        }
        end = *first;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::pcrlb;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    /// A linear-Gaussian model in the bound's structured form — n = 7 states, a dense top
    /// block of 4 (two constant-velocity axes), a coupling of the top block to states 5–6,
    /// Gauss–Markov states 4–6 with their decays, state 4 known exactly (σ = 0: zero rows),
    /// rank-one measurements on mixed rows — recorded through [`Recording`] and smoothed: the
    /// result equals the closed-form RTS covariance of the dense textbook Kalman filter and
    /// smoother with the same Φ, Q, H, R, to 1e-10; it is ≤ the forward bound at every step and
    /// equal to it at the last.
    #[test]
    fn equals_the_closed_form_rts_covariance_on_a_linear_gaussian_model() {
        let (n, k, dt): (usize, usize, f64) = (7, 4, 0.5);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut z = move || -> f64 { StandardNormal.sample(&mut rng) };
        let mut a = DMatrix::identity(k, k);
        a[(0, 2)] = dt;
        a[(1, 3)] = dt;
        let c = DMatrix::from_fn(k, 2, |_, _| 0.3 * z());
        let decay = DVector::from_column_slice(&[1.0, 1.0, 1.0, 1.0, 0.8, 0.9, 0.95]);
        let q = DVector::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.02]);
        let mut q_top = DMatrix::zeros(k, k);
        for ax in 0..2 {
            q_top[(ax, ax)] = 0.2 * dt.powi(3) / 3.0;
            q_top[(ax, ax + 2)] = 0.2 * dt * dt / 2.0;
            q_top[(ax + 2, ax)] = 0.2 * dt * dt / 2.0;
            q_top[(ax + 2, ax + 2)] = 0.2 * dt;
        }
        let mut b0 = DMatrix::from_diagonal(&DVector::from_column_slice(&[
            4.0, 4.0, 1.0, 1.0, 0.0, 0.3, 0.1,
        ]));
        b0[(0, 1)] = 0.5;
        b0[(1, 0)] = 0.5;
        // dense Φ, Q for the textbook filter
        let mut phi = DMatrix::zeros(n, n);
        phi.view_mut((0, 0), (k, k)).copy_from(&a);
        phi.view_mut((0, 5), (k, 2)).copy_from(&c);
        for j in k..n {
            phi[(j, j)] = decay[j];
        }
        let mut qd = DMatrix::from_diagonal(&q);
        qd.view_mut((0, 0), (k, k)).copy_from(&q_top);
        let rows: [(Vec<(usize, f64)>, f64); 3] = [
            (vec![(0, 1.0), (5, 1.0)], 0.4),
            (vec![(1, 1.0), (2, 0.3)], 0.9),
            (vec![(6, 1.0), (3, 0.5)], 0.2),
        ];
        let steps = 30;
        // the bound's recursion, recorded
        let mut bound = InformationRecursion::new(b0.clone());
        let mut rec = Recording::new(n, k, Some((2, 5)));
        let mut forward = Vec::new();
        for s in 0..steps {
            assert!(rec.push(&Transition {
                before: bound.bound(),
                a: &a,
                coupling: Some((&c, 5)),
                decay: &decay,
                q: &q,
                q_top: Some(&q_top),
            }));
            bound.predict_structured(&a, Some((&c, 5)), &decay, &q, Some(&q_top));
            for (h, r) in &rows[..1 + s % 3] {
                bound.measure(h, *r);
            }
            forward.push(bound.bound().clone());
        }
        // the textbook filter and RTS smoother (dense)
        let mut p = b0.clone();
        let mut filt = vec![p.clone()];
        let mut preds = Vec::new();
        for s in 0..steps {
            p = &phi * &p * phi.transpose() + &qd;
            preds.push(p.clone());
            for (h, r) in &rows[..1 + s % 3] {
                let hv = DVector::from_fn(n, |i, _| {
                    h.iter().filter(|(j, _)| *j == i).map(|(_, v)| *v).sum()
                });
                let ph = &p * &hv;
                let sv = hv.dot(&ph) + r;
                p -= &ph * ph.transpose() / sv;
            }
            filt.push(p.clone());
        }
        let mut smooth = vec![DMatrix::zeros(n, n); steps + 1];
        smooth[steps] = filt[steps].clone();
        for s in (0..steps).rev() {
            // restricted to the random states (state 4 is known exactly)
            let act: Vec<usize> = (0..n).filter(|&j| j != 4).collect();
            let sel = |m: &DMatrix<f64>| {
                DMatrix::from_fn(act.len(), act.len(), |r, c| m[(act[r], act[c])])
            };
            let (pf, pp, ps, f) = (
                sel(&filt[s]),
                sel(&preds[s]),
                sel(&smooth[s + 1]),
                sel(&phi),
            );
            let g = &pf * f.transpose() * pp.clone().try_inverse().unwrap();
            let r = &pf + &g * (&ps - &pp) * g.transpose();
            for (i, &ai) in act.iter().enumerate() {
                for (j, &bj) in act.iter().enumerate() {
                    smooth[s][(ai, bj)] = r[(i, j)];
                }
            }
        }
        // the recorded backward pass
        let mut next = bound.bound().clone();
        assert!((forward[steps - 1].clone() - &filt[steps]).abs().max() < 1e-12);
        for s in (0..steps).rev() {
            let b = rec.backward(s, &next);
            assert_eq!(b.how, How::Cholesky);
            next = b.bound;
            let err = (&next - &smooth[s]).abs().max();
            assert!(err < 1e-10, "step {s}: {err}\n{next}\n{}", smooth[s]);
            for j in 0..n {
                assert!(next[(j, j)] <= filt[s][(j, j)] * (1.0 + 1e-12) + 1e-15);
            }
            assert_eq!(next[(4, 4)], 0.0);
        }
        // smoothing helps somewhere in the middle
        assert!(smooth[steps / 2][(0, 0)] < 0.9 * filt[steps / 2][(0, 0)]);
    }

    /// Along the truth of the paper scenario (noiseless vehicle) and of the paper scenario with
    /// gusts and thrust noise (the coupling block and Q on ν in use), 30 s: the forward part
    /// equals [`pcrlb::along_truth`] exactly; the smoothing bound is ≤ the forward bound at
    /// every step, equal at the last, clearly below it on average; the checkpoints replay
    /// exactly; and short segments give the same bound as one segment for the whole run.
    #[test]
    fn along_the_truth_below_the_forward_bound_and_equal_at_the_end() {
        let mut disturbed = Scenario::paper();
        disturbed.disturbance.gust.sigma_horizontal = 0.03;
        disturbed.disturbance.gust.tau_horizontal = 30.0;
        disturbed.disturbance.thrust.sigma_newton = 0.5;
        for mut s in [Scenario::paper(), disturbed] {
            s.duration = 30.0;
            let run = along_truth_segmented(&s, 2, 0.05, 0.02, 7);
            assert_eq!(run.forward, pcrlb::along_truth(&s, 2, 0.05, 0.02));
            assert_eq!(run.replay_mismatches, 0);
            assert_eq!(run.fallback_steps, 0);
            assert!(run.sub_steps >= 1500, "{}", run.sub_steps);
            let (f, sm) = (
                &run.forward.position_variance,
                &run.smoothed.position_variance,
            );
            assert_eq!(f.len(), 1500);
            assert_eq!(f.last(), sm.last());
            let mut ratio = [0.0; 3];
            for (a, b) in f.iter().zip(sm) {
                for k in 0..3 {
                    assert!(b[k] > 0.0 && b[k] <= a[k] * (1.0 + 1e-9), "{b:?} vs {a:?}");
                    ratio[k] += b[k] / a[k] / f.len() as f64;
                }
            }
            eprintln!(
                "{}: mean smoothing/forward variance ratio {ratio:?}; {} B/sub-step",
                s.name, run.bytes_per_sub_step
            );
            assert!(ratio[0] < 0.9 && ratio[1] < 0.9, "{ratio:?}");
            let whole = along_truth_segmented(&s, 2, 0.05, 0.02, usize::MAX);
            for (a, b) in whole.smoothed.position_variance.iter().zip(sm) {
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() <= 1e-12 * a[k], "{a:?} vs {b:?}");
                }
            }
        }
    }
}
