//! Quality metrics (Table 7: MSE, MAE, RMSE of η and ν), NEES/NIS verdicts, the posterior
//! Cramér–Rao bound of the truth and the filter-model bound.
//!
//! - [`table`]: per-run and pooled MSE, MAE, RMSE laid out like Table 7, consistent by
//!   construction (RMSE = √MSE — the paper's table is not).
//! - [`consistency`]: NEES and NIS per channel averaged over runs at each time step, judged by
//!   the fraction of steps inside their two-sided 95 % χ² bounds.
//! - [`pcrlb`]: the posterior Cramér–Rao bound of the truth (its own noise, biases, buoy
//!   motion), independent of the filter's tuning: the lower bound accuracy is judged against.
//! - [`smoothing_bound`]: the smoothing PCRLB of the truth (every measurement of the run), the
//!   bound of the fixed-interval smoother.
//! - [`filter_model_bound`]: the same recursion with the filter's own tuned model (a
//!   self-consistency figure, not a lower bound).
//! - [`stats`]: χ² bounds of Monte Carlo averages (the quantiles live with the filter, in
//!   [`nav::chi2`](crate::nav::chi2)).

// NaN-aware comparisons are deliberate: a NaN must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod consistency;
pub mod filter_model_bound;
pub mod pcrlb;
pub mod smoothing_bound;
pub mod stats;
pub mod table;

pub use consistency::{ChannelNis, Consistency, NeesSeries, NisAccumulator, StepSeries};
pub use filter_model_bound::FilterModelBound;
pub use pcrlb::Pcrlb;
pub use table::{ErrorAccumulator, Table7};
