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
//! Rauch–Tung–Striebel covariances, B^s_k = B_k + C_k (B^s_{k+1} − B⁻_{k+1}) C_kᵀ with
//! C_k = B_k Φ_kᵀ (B⁻_{k+1})⁻¹.
//!
//! # Why not that RTS form: the adjoint (modified Bryson–Frazier) form
//!
//! The RTS form inverts the predicted bound B⁻_{k+1}. On a truth whose vehicle has no process
//! noise (paper.toml) the bound on the vehicle's states collapses along the directions the
//! known, damped dynamics determine: along the paper truth (seed 2) the smallest eigenvalue of
//! the forward bound scaled to unit diagonal falls from 0.04 at 1 s to 5·10⁻⁴ at 4 s and
//! 2·10⁻⁹ at 7 s and reaches the rounding floor (±10⁻¹⁵, either sign) at ≈ 9.5 s. From there B⁻
//! is singular to working precision; its inverse (Cholesky, or a pseudo-inverse whose rank
//! decision is a coin toss at that level: 860–1 035 of the 1 500 sub-steps of a 30 s run,
//! varying with the perturbation) amplified a change of the truth of 10⁻¹⁵ relative into a
//! change of the smoothing bound of 2.5× (seed 2) and one of 10⁻¹² into 10⁴× (seed 1), the
//! smoothed bound 1 083× *above* the forward one at one step. The forward bound itself moved
//! by ≤ 4·10⁻¹³ relative under the same perturbations (≤ 3·10⁻¹² with gusts and thrust
//! noise): the fault was the backward step's inverse, not the forward recursion (measured with
//! the module's private `along_truth_jittered`; the test
//! `insensitive_to_a_rounding_level_change_of_the_truth` pins it).
//!
//! The backward pass therefore runs the same smoother in its adjoint form, which inverts
//! nothing (Bryson & Frazier 1963; Bierman, *Factorization Methods for Discrete Sequential
//! Estimation*, 1977, the "modified Bryson–Frazier" smoother): with the adjoint Λ, the
//! smoothed bound at any point of the forward pass is
//!
//! ```text
//! B^s = B − B Λ B,                                      Λ = 0 at the end of the run
//! back through a prediction B ← Φ B Φᵀ + Q:             Λ ← Φᵀ Λ Φ
//! back through a scalar update B ← B − (Bh)(Bh)ᵀ/s:     Λ ← AᵀΛA + h hᵀ/s,  A = I − (Bh/s) hᵀ
//! ```
//!
//! (substitute B⁻ − B⁻ΛB⁻ into the RTS step and the update's B⁺ = A B⁻: both sides agree
//! without any inverse). Λ only meets Φ, h and the scalar s = hᵀBh + r > 0, so a singular B
//! or Q, states known exactly (a bias of σ = 0: zero rows) and the noiseless vehicle need no
//! special case, and B Λ B ≥ 0 gives B^s ≤ B whatever the conditioning. A sample whose
//! smoothed variance still came out outside (0, B] would keep the forward bound there
//! (counted: [`SmoothedBoundRun::fallback_steps`], 0 in every run measured).
//!
//! Consequences, tested below: B^s_k ≤ B_k at every step (the smoother knows more), B^s_N =
//! B_N (at the last instant both have seen the same data), on a linear-Gaussian model the
//! bound equals the closed-form RTS covariance, and a change of the truth of 10⁻¹⁵–10⁻¹²
//! relative moves it by ≤ 1.4·10⁻¹⁰ relative (30 s, seeds 1–3, seven sizes, paper and paper
//! with gusts and thrust noise: 42 perturbed runs against their unperturbed ones).

//! # Memory: a checkpointed forward pass
//!
//! The backward pass needs every sub-step's Φ_k and every update's h, Bh and s, and B's first
//! columns at each evaluation instant: 6.1–7.4 kB per prediction sub-step for two buoys, the
//! updates dominating ([`SmoothedBoundRun::bytes_per_sub_step`], seed 1: paper 6 200 B,
//! paper-disturbed 6 056 B, field 6 197 B, survey 7 351 B with its four current-variation
//! states; test `recording_bytes_per_sub_step`). A sub-step ends at every measurement time as
//! well as every 0.02 s, so there are more than 50 a second (22 056–22 402 in the 300 s
//! scenarios, 207 727 in the one-hour survey): recorded whole, the survey would take 1.5 GB. Instead the forward pass keeps a copy of the
//! truth and of the bound every [`SEGMENT`] evaluation steps; the backward pass replays one
//! segment at a time from its checkpoint (the same seeded simulation, so bit for bit the same
//! truth and the same B_k: checked, [`SmoothedBoundRun::replay_mismatches`]), records it and
//! runs the adjoint back through it. Memory is O(run/SEGMENT + SEGMENT) instead of O(run); the
//! cost is a second forward pass.

use nalgebra::{DMatrix, DVector};

use super::pcrlb::{Event, Pcrlb, PcrlbRun, TruthPoint};
use crate::measurement::Measurement;
use crate::scenario::Scenario;
use crate::sim::Simulation;

/// Evaluation steps between two checkpoints of the forward pass (10 s at 0.02 s).
pub const SEGMENT: usize = 500;

/// What one recorded operation of the forward pass is, and where its numbers start in
/// [`Recording`]'s buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    /// A prediction sub-step: A (k × k), a flag and C (k × m), decay (n), then `shear`
    /// (i, j, v) triples.
    Predict { at: usize, shear: usize },
    /// A scalar update: `nnz` (index, value) pairs of h, then B h (n) and s.
    Update { at: usize, nnz: usize },
    /// An evaluation instant: the first `cols` columns of B there (cols · n).
    Sample { at: usize },
}

/// The forward bound's operations over one segment, recorded for the backward pass: per
/// prediction sub-step Φ in the structured form of
/// [`super::pcrlb::InformationRecursion::predict_structured`] (Q is not needed backward), per scalar update
/// its row h, B h and s = hᵀBh + r, per evaluation instant the first columns of B; one flat
/// buffer reused segment after segment.
#[derive(Debug, Clone)]
pub struct Recording {
    n: usize,
    k: usize,
    /// Coupling columns m and first column c0 (m = 0: none).
    m: usize,
    c0: usize,
    /// Columns of B kept per sample (the smoothed block returned is cols × cols).
    cols: usize,
    data: Vec<f64>,
    ops: Vec<Op>,
    predictions: usize,
    samples: usize,
    /// Operations whose shape did not match the declared one (not recorded).
    pub mismatched: u64,
}

impl Recording {
    /// For states of dimension `n`, a dense top block of size `k`, an optional coupling of
    /// `m` columns from column `c0`, and the smoothed block of the first `cols` states at each
    /// sample.
    pub fn new(n: usize, k: usize, coupling: Option<(usize, usize)>, cols: usize) -> Self {
        let (m, c0) = coupling.unwrap_or((0, 0));
        Self {
            n,
            k,
            m,
            c0,
            cols: cols.min(n),
            data: Vec::new(),
            ops: Vec::new(),
            predictions: 0,
            samples: 0,
            mismatched: 0,
        }
    }

    /// Bytes of one recorded prediction sub-step (the updates and samples between two
    /// sub-steps come on top: [`Self::bytes`]).
    pub fn bytes_per_step(&self) -> usize {
        (self.k * self.k + 1 + self.k * self.m + self.n) * std::mem::size_of::<f64>()
    }

    /// Bytes recorded now (numbers and operations).
    pub fn bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<f64>() + self.ops.len() * std::mem::size_of::<Op>()
    }

    /// Recorded prediction sub-steps.
    pub fn len(&self) -> usize {
        self.predictions
    }

    /// Recorded samples.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// True when nothing is recorded.
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Forgets the operations (keeps the buffers).
    pub fn clear(&mut self) {
        self.data.clear();
        self.ops.clear();
        self.predictions = 0;
        self.samples = 0;
    }

    /// Appends one operation of the forward pass; false (and nothing stored) when its shape is
    /// not the declared one.
    pub fn push(&mut self, e: &Event) -> bool {
        let (n, k, m) = (self.n, self.k, self.m);
        let at = self.data.len();
        match *e {
            Event::Predict(tr) => {
                let coupling_ok = match tr.coupling {
                    None => true,
                    Some((c, c0)) => c.nrows() == k && c.ncols() == m && c0 == self.c0,
                };
                if tr.a.nrows() != k
                    || tr.a.ncols() != k
                    || tr.decay.len() != n
                    || !coupling_ok
                    || tr.shear.iter().any(|&(i, j, _)| i >= n || j >= n || i < k)
                {
                    self.mismatched += 1;
                    return false;
                }
                let d = &mut self.data;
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
                for &(i, j, v) in tr.shear {
                    d.extend([i as f64, j as f64, v]);
                }
                self.ops.push(Op::Predict {
                    at,
                    shear: tr.shear.len(),
                });
                self.predictions += 1;
            }
            Event::Update { h, bh, s } => {
                if bh.len() != n || h.iter().any(|&(j, _)| j >= n) {
                    self.mismatched += 1;
                    return false;
                }
                let d = &mut self.data;
                for &(j, v) in h {
                    d.extend([j as f64, v]);
                }
                d.extend(bh.iter());
                d.push(s);
                self.ops.push(Op::Update { at, nnz: h.len() });
            }
        }
        true
    }

    /// Records an evaluation instant with the forward bound `b` there.
    pub fn sample(&mut self, b: &DMatrix<f64>) -> bool {
        if b.nrows() != self.n || b.ncols() != self.n {
            self.mismatched += 1;
            return false;
        }
        let at = self.data.len();
        self.data
            .extend_from_slice(&b.as_slice()[..self.cols * self.n]);
        self.ops.push(Op::Sample { at });
        self.samples += 1;
        true
    }

    /// The backward pass over the recording, from the adjoint `lambda` at its end (0 at the
    /// end of the run) to its start, where `lambda` is left: at each sample, newest first,
    /// `visit(ordinal, smoothed)` with the sample's ordinal in the recording and the smoothed
    /// bound's leading cols × cols block, B − B Λ B (module docs).
    pub fn backward(&self, lambda: &mut DMatrix<f64>, mut visit: impl FnMut(usize, &DMatrix<f64>)) {
        let (n, k, m, cols) = (self.n, self.k, self.m, self.cols);
        let mut u = DVector::zeros(n);
        let mut sample = self.samples;
        let mut block = DMatrix::zeros(cols, cols);
        for op in self.ops.iter().rev() {
            match *op {
                Op::Sample { at } => {
                    sample -= 1;
                    let p = DMatrix::from_column_slice(n, cols, &self.data[at..at + cols * n]);
                    let lp = &*lambda * &p;
                    for j in 0..cols {
                        for i in 0..cols {
                            block[(i, j)] = p[(i, j)] - p.column(i).dot(&lp.column(j));
                        }
                    }
                    visit(sample, &block);
                }
                Op::Update { at, nnz } => {
                    // Λ ← AᵀΛA + hhᵀ/s, A = I − k hᵀ, k = Bh/s:
                    // = Λ − h uᵀ − u hᵀ + (kᵀu + 1/s) h hᵀ with u = Λ k
                    let d = &self.data[at..];
                    let h: Vec<(usize, f64)> = (0..nnz)
                        .map(|i| (d[2 * i] as usize, d[2 * i + 1]))
                        .collect();
                    let bh = &d[2 * nnz..2 * nnz + n];
                    let s = d[2 * nnz + n];
                    let bh = nalgebra::DVectorView::from_slice(bh, n);
                    u.gemv(1.0 / s, lambda, &bh, 0.0);
                    let alpha = u.dot(&bh) / s + 1.0 / s;
                    for &(j, v) in &h {
                        for i in 0..n {
                            lambda[(j, i)] -= v * u[i];
                        }
                        for i in 0..n {
                            lambda[(i, j)] -= v * u[i];
                        }
                    }
                    for &(i, vi) in &h {
                        for &(j, vj) in &h {
                            lambda[(i, j)] += alpha * vi * vj;
                        }
                    }
                    symmetrise(lambda);
                }
                Op::Predict { at, shear } => {
                    let d = &self.data[at..];
                    let a = DMatrix::from_column_slice(k, k, &d[..k * k]);
                    let mut o = k * k;
                    let has_c = d[o] != 0.0;
                    o += 1;
                    let c = has_c.then(|| DMatrix::from_column_slice(k, m, &d[o..o + k * m]));
                    o += k * m;
                    let decay = &d[o..o + n];
                    o += n;
                    // Φ = (I + E) Φ₁: Λ ← Φ₁ᵀ (I + E)ᵀ Λ (I + E) Φ₁
                    for e in 0..shear {
                        let t = &d[o + 3 * e..o + 3 * e + 3];
                        let (i, j, v) = (t[0] as usize, t[1] as usize, t[2]);
                        for r in 0..n {
                            let x = lambda[(r, i)];
                            lambda[(r, j)] += v * x;
                        }
                        for r in 0..n {
                            let x = lambda[(i, r)];
                            lambda[(j, r)] += v * x;
                        }
                    }
                    transpose_congruence(lambda, &a, c.as_ref().map(|c| (c, self.c0)), decay);
                }
            }
        }
    }
}

/// Λ ← Φᵀ Λ Φ for Φ = [[A, C at columns c0.., 0], [0, diag(decay)]] (the structured form of
/// [`super::pcrlb::InformationRecursion::predict_structured`]), in O(n·k·(k + m)).
fn transpose_congruence(
    lambda: &mut DMatrix<f64>,
    a: &DMatrix<f64>,
    coupling: Option<(&DMatrix<f64>, usize)>,
    decay: &[f64],
) {
    let n = lambda.nrows();
    let k = a.nrows();
    // W = Λ Φ: columns j ≥ k scaled by decay_j, then the top block's columns
    let top = lambda.columns(0, k).into_owned();
    for j in k..n {
        lambda.column_mut(j).scale_mut(decay[j]);
    }
    lambda.columns_mut(0, k).copy_from(&(&top * a));
    if let Some((c, c0)) = coupling {
        let add = &top * c;
        let mut v = lambda.columns_mut(c0, c.ncols());
        v += add;
    }
    // Λ' = Φᵀ W: rows likewise
    let top = lambda.rows(0, k).into_owned();
    for i in k..n {
        lambda.row_mut(i).scale_mut(decay[i]);
    }
    lambda.rows_mut(0, k).copy_from(&(a.transpose() * &top));
    if let Some((c, c0)) = coupling {
        let add = c.transpose() * &top;
        let mut v = lambda.rows_mut(c0, c.ncols());
        v += add;
    }
    symmetrise(lambda);
}

fn symmetrise(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    for j in 0..n {
        for i in (j + 1)..n {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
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
    /// Samples whose smoothed variance came out outside (0, forward] and kept the forward
    /// bound (not a valid smoothing bound there; module docs).
    pub fallback_steps: u64,
    /// Samples whose replayed forward bound differed from the first pass (0 when the
    /// checkpoints replay the run exactly) plus sub-steps not recorded.
    pub replay_mismatches: u64,
    /// Bytes the recording takes per prediction sub-step (its largest segment's bytes over
    /// that segment's sub-steps: Φ, the updates between and the samples).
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
    /// Relative size of the perturbation of the truth point ([`jitter`]); 0: none.
    jitter: f64,
}

/// Perturbs the vehicle state and the buoy positions of `p` by `size`·(1 + |v|)·w per
/// component, w ∈ [−1, 1) a fixed pseudo-random function of the step `k` and the component (so
/// a checkpoint replays it bit for bit). The truth the bound sees then differs from the
/// simulator's by about `size` relative — the size of a change of the simulator's
/// floating-point arithmetic (a tabulated sin/cos moved the truth by ≤ 1e-14 m), which no
/// bound may be sensitive to.
fn jitter(p: &mut TruthPoint, k: u64, size: f64) {
    if size == 0.0 {
        return;
    }
    let w = |i: u64| {
        // splitmix64 of (k, i)
        let mut z = k
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(i.wrapping_mul(0xBF58_476D_1CE4_E5B9));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    for i in 0..12 {
        p.x[i] += size * (1.0 + p.x[i].abs()) * w(i as u64);
    }
    for (b, buoy) in p.buoys.iter_mut().enumerate() {
        for c in 0..3 {
            let i = 12 + 3 * b as u64 + c as u64;
            buoy[c] += size * (1.0 + buoy[c].abs()) * w(i);
        }
    }
}

impl Walker {
    fn new(scenario: &Scenario, seed: u64, prior_variance: f64, size: f64) -> Self {
        let sim = Simulation::new(scenario, seed);
        let bound = Pcrlb::new(scenario, seed, prior_variance, sim.time());
        let mut start = TruthPoint::of(sim.truth(), sim.sensors().range_biases().1);
        jitter(&mut start, 0, size);
        Self {
            sim,
            bound,
            start,
            k: 0,
            buf: Vec::with_capacity(64),
            jitter: size,
        }
    }

    /// One evaluation step; each prediction sub-step goes to `visit`. The bound's position
    /// variance at the step end.
    fn step(&mut self, step: f64, visit: &mut impl FnMut(Event)) -> (f64, [f64; 3]) {
        self.k += 1;
        let t = self.k as f64 * step;
        self.buf.clear();
        self.sim.advance(t, &mut self.buf);
        let mut end = TruthPoint::of(self.sim.truth(), self.sim.sensors().range_biases().1);
        jitter(&mut end, self.k, self.jitter);
        for m in &self.buf {
            self.bound.predict_with(&self.start, m.t, &mut *visit);
            self.bound.measure_with(&end, &m.kind, &mut *visit);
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
    along_truth_jittered(scenario, seed, prior_variance, step, segment, 0.0)
}

/// [`along_truth_segmented`] along a truth perturbed by `size` relative ([`jitter`]): the
/// bound's sensitivity to rounding-level changes of the simulator. Private: only this
/// module's test `insensitive_to_a_rounding_level_change_of_the_truth` perturbs the truth;
/// everything else runs it with `size` = 0 through [`along_truth_segmented`].
fn along_truth_jittered(
    scenario: &Scenario,
    seed: u64,
    prior_variance: f64,
    step: f64,
    segment: usize,
    size: f64,
) -> SmoothedBoundRun {
    let segment = segment.max(1);
    let mut w = Walker::new(scenario, seed, prior_variance, size);
    let layout = w.bound.layout();
    let mut out = SmoothedBoundRun::default();
    let mut checkpoints: Vec<(usize, Walker)> = Vec::new();
    let mut samples = 0usize;
    let mut sub_steps = 0u64;
    while !w.sim.finished() {
        if samples.is_multiple_of(segment) {
            checkpoints.push((samples, w.clone()));
        }
        let (t, v) = w.step(step, &mut |e: Event| {
            if matches!(e, Event::Predict(_)) {
                sub_steps += 1;
            }
        });
        out.forward.t.push(t);
        out.forward.position_variance.push(v);
        samples += 1;
    }
    out.forward.noiseless_vehicle = w.bound.noiseless_vehicle();
    out.sub_steps = sub_steps;
    out.smoothed = out.forward.clone();
    let n = layout.dim();
    let mut rec = Recording::new(n, 12, Some(layout.coupling()), 3);
    // Λ = 0 at the end of the run: there the smoothing bound is the forward bound
    let mut lambda = DMatrix::zeros(n, n);
    let mut end = samples;
    for (first, cp) in checkpoints.iter().rev() {
        let first = *first;
        let mut cw = cp.clone();
        rec.clear();
        for g in first..end {
            let (_, v) = cw.step(step, &mut |e: Event| {
                rec.push(&e);
            });
            rec.sample(cw.bound.bound());
            if v != out.forward.position_variance[g] {
                out.replay_mismatches += 1;
            }
        }
        out.replay_mismatches += std::mem::take(&mut rec.mismatched);
        out.bytes_per_sub_step = out.bytes_per_sub_step.max(rec.bytes() / rec.len().max(1));
        let (forward, smoothed) = (
            &out.forward.position_variance,
            &mut out.smoothed.position_variance,
        );
        let mut invalid = 0;
        rec.backward(&mut lambda, |i, block| {
            let g = first + i;
            let v = [block[(0, 0)], block[(1, 1)], block[(2, 2)]];
            if v.iter().zip(&forward[g]).all(|(s, f)| *s > 0.0 && s <= f) {
                smoothed[g] = v;
            } else {
                invalid += 1;
            }
        });
        out.fallback_steps += invalid;
        end = first;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::pcrlb::{self, InformationRecursion, Transition};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    /// A linear-Gaussian model in the bound's structured form — n = 9 states, a dense top
    /// block of 4 (two constant-velocity axes), a coupling of the top block to states 5–6,
    /// Gauss–Markov states 4–6 with their decays, state 4 known exactly (σ = 0: zero rows), a
    /// random constant 7 driving a random walk 8 through the shear (as the surface current
    /// drives a buoy), rank-one measurements on mixed rows — recorded through [`Recording`] and smoothed: the
    /// result equals the closed-form RTS covariance of the dense textbook Kalman filter and
    /// smoother with the same Φ, Q, H, R, to 1e-10; it is ≤ the forward bound at every step and
    /// equal to it at the last.
    #[test]
    fn equals_the_closed_form_rts_covariance_on_a_linear_gaussian_model() {
        let (n, k, dt): (usize, usize, f64) = (9, 4, 0.5);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut z = move || -> f64 { StandardNormal.sample(&mut rng) };
        let mut a = DMatrix::identity(k, k);
        a[(0, 2)] = dt;
        a[(1, 3)] = dt;
        let c = DMatrix::from_fn(k, 2, |_, _| 0.3 * z());
        let decay = DVector::from_column_slice(&[1.0, 1.0, 1.0, 1.0, 0.8, 0.9, 0.95, 1.0, 1.0]);
        let q = DVector::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.02, 0.0, 0.01]);
        let shear = [(8, 7, 0.7)];
        let mut q_top = DMatrix::zeros(k, k);
        for ax in 0..2 {
            q_top[(ax, ax)] = 0.2 * dt.powi(3) / 3.0;
            q_top[(ax, ax + 2)] = 0.2 * dt * dt / 2.0;
            q_top[(ax + 2, ax)] = 0.2 * dt * dt / 2.0;
            q_top[(ax + 2, ax + 2)] = 0.2 * dt;
        }
        let mut b0 = DMatrix::from_diagonal(&DVector::from_column_slice(&[
            4.0, 4.0, 1.0, 1.0, 0.0, 0.3, 0.1, 0.5, 2.0,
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
        phi[(8, 7)] = 0.7;
        let mut qd = DMatrix::from_diagonal(&q);
        qd.view_mut((0, 0), (k, k)).copy_from(&q_top);
        let rows: [(Vec<(usize, f64)>, f64); 3] = [
            (vec![(0, 1.0), (5, 1.0)], 0.4),
            (vec![(1, 1.0), (2, 0.3)], 0.9),
            (vec![(6, 1.0), (3, 0.5), (8, 1.0)], 0.2),
        ];
        let steps = 30;
        // the bound's recursion, recorded (every column of B at each sample: the whole
        // smoothed matrix comes back)
        let mut bound = InformationRecursion::new(b0.clone());
        let mut rec = Recording::new(n, k, Some((2, 5)), n);
        let mut forward = Vec::new();
        assert!(rec.sample(bound.bound()));
        for s in 0..steps {
            assert!(rec.push(&Event::Predict(&Transition {
                before: bound.bound(),
                a: &a,
                coupling: Some((&c, 5)),
                decay: &decay,
                q: &q,
                q_top: Some(&q_top),
                shear: &shear,
            })));
            bound.predict_structured(&a, Some((&c, 5)), &decay, &q, Some(&q_top));
            bound.shear(&shear);
            for (h, r) in &rows[..1 + s % 3] {
                bound.measure_with(h, *r, |e| assert!(rec.push(&e)));
            }
            forward.push(bound.bound().clone());
            assert!(rec.sample(bound.bound()));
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
        // the recorded backward pass: no inverse anywhere
        assert!((forward[steps - 1].clone() - &filt[steps]).abs().max() < 1e-12);
        let mut lambda = DMatrix::zeros(n, n);
        let mut seen = 0;
        rec.backward(&mut lambda, |s, got| {
            seen += 1;
            let err = (got - &smooth[s]).abs().max();
            assert!(err < 1e-10, "step {s}: {err}\n{got}\n{}", smooth[s]);
            for j in 0..n {
                assert!(got[(j, j)] <= filt[s][(j, j)] * (1.0 + 1e-12) + 1e-15);
            }
            assert_eq!(got[(4, 4)], 0.0);
            if s == steps {
                // Λ = 0 at the end: exactly the forward bound
                assert_eq!(got, &forward[steps - 1]);
            }
        });
        assert_eq!(seen, steps + 1);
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

    /// The smoothing bound is a property of the truth, not of the simulator's rounding: a
    /// change of the truth of 10⁻¹⁵–10⁻¹² relative (`along_truth_jittered`, the size of a
    /// tabulated sin/cos in the simulator) moves the forward bound by ≤ 4·10⁻¹³ relative and
    /// must move the smoothing bound by no more than 10⁻⁸ relative, keeping it ≤ the forward
    /// bound. The RTS form that inverted the predicted bound failed this on the noiseless
    /// paper vehicle (module docs: the smoothing bound moved 2.5× for a 10⁻¹⁵ change, seed 2,
    /// and rose 1 083× above the forward bound for a 10⁻¹² one, seed 1).
    #[test]
    fn insensitive_to_a_rounding_level_change_of_the_truth() {
        let mut s = Scenario::paper();
        s.duration = 30.0;
        for seed in [1, 2, 3] {
            let base = along_truth_segmented(&s, seed, 0.05, 0.02, 7);
            for size in [1e-15, 1e-14, 1e-12] {
                let run = along_truth_jittered(&s, seed, 0.05, 0.02, 7, size);
                assert_eq!(run.fallback_steps, 0);
                assert_eq!(run.replay_mismatches, 0);
                let rel = |a: &PcrlbRun, b: &PcrlbRun| {
                    let mut worst = 0.0f64;
                    for (x, y) in a.position_variance.iter().zip(&b.position_variance) {
                        for k in 0..3 {
                            worst = worst.max(((x[k] - y[k]) / y[k]).abs());
                        }
                    }
                    worst
                };
                let (f, sm) = (
                    rel(&run.forward, &base.forward),
                    rel(&run.smoothed, &base.smoothed),
                );
                assert!(
                    f > 0.0 && f < 1e-12,
                    "seed {seed}, {size:e}: forward moved {f:e}"
                );
                assert!(
                    sm < 1e-8,
                    "seed {seed}, {size:e}: smoothing bound moved {sm:e}"
                );
                for (a, b) in run
                    .forward
                    .position_variance
                    .iter()
                    .zip(&run.smoothed.position_variance)
                {
                    for k in 0..3 {
                        assert!(
                            b[k] > 0.0 && b[k] <= a[k],
                            "seed {seed}, {size:e}: {b:?} vs {a:?}"
                        );
                    }
                }
            }
        }
    }

    /// The recording's size per prediction sub-step and the sub-step count of a whole run,
    /// seed 1, every shipped scenario (the module docs' "Memory" figures; the survey's hour
    /// takes ≈ 20 s in release). Prints them; asserts only that they are what a recording of
    /// Φ (12² + 1 + 12·m + n numbers, m the coupling's columns: 5, or 7 with a Gauss–Markov
    /// current variation), the updates and the samples can be.
    #[test]
    #[ignore = "measurement: cargo test --release -p auvnav-model --lib recording_bytes_per_sub_step -- --ignored --nocapture"]
    fn recording_bytes_per_sub_step() {
        for s in [
            Scenario::paper(),
            Scenario::paper_disturbed(),
            Scenario::field(),
            Scenario::survey(),
        ] {
            let r = along_truth(&s, 1, 0.05, 0.02);
            println!(
                "{}: {} B per sub-step, {} sub-steps in {} s",
                s.name, r.bytes_per_sub_step, r.sub_steps, s.duration
            );
            let l = Pcrlb::new(&s, 0, 0.05, 0.0).layout();
            let phi = (12 * 12 + 1 + 12 * l.coupling().0 + l.dim()) * std::mem::size_of::<f64>();
            assert!(r.bytes_per_sub_step > phi, "{}", r.bytes_per_sub_step);
            assert!(r.sub_steps as f64 >= s.duration / 0.02);
            assert_eq!(r.fallback_steps, 0);
        }
    }
}
