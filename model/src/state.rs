//! The 12-element vehicle state x = [η; ν] of eqs. (1)–(2) and (6), and index names into it.

use nalgebra::{SMatrix, SVector};

/// x = [x y z φ θ ψ u v w p q r]ᵀ: NED position (m), Euler angles (rad), body linear
/// velocity (m/s) and body angular rate (rad/s).
pub type State12 = SVector<f64, 12>;
/// A 12×12 covariance over [`State12`].
pub type Cov12 = SMatrix<f64, 12, 12>;

/// Index of north position x in [`State12`].
pub const X: usize = 0;
/// Index of east position y.
pub const Y: usize = 1;
/// Index of depth z (positive down).
pub const Z: usize = 2;
/// Index of roll φ.
pub const PHI: usize = 3;
/// Index of pitch θ.
pub const THETA: usize = 4;
/// Index of yaw ψ.
pub const PSI: usize = 5;
/// Index of surge u.
pub const U: usize = 6;
/// Index of sway v.
pub const V: usize = 7;
/// Index of heave w.
pub const W: usize = 8;
/// Index of roll rate p.
pub const P: usize = 9;
/// Index of pitch rate q.
pub const Q: usize = 10;
/// Index of yaw rate r.
pub const R: usize = 11;

/// Names of the state components, in order, as used in tables, CSV headers and FMU variables.
pub const NAMES: [&str; 12] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
];
