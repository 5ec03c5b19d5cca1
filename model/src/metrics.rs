//! Quality metrics (Table 7: MSE, MAE, RMSE of η and ν), NEES/NIS and the posterior
//! Cramér–Rao lower bound.
