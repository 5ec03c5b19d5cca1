//! Quality metrics (Table 7: MSE, MAE, RMSE of η and ν), NEES/NIS and the posterior
//! Cramér–Rao lower bound.

// NaN-aware comparisons are deliberate: a NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod stats;
