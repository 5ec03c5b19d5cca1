//! Sensor models (section 2.5, eqs. 24–28, Table 6): white noise plus 1st-order Gauss–Markov
//! biases, each channel sampled by a zero-order hold at its own rate.
