//! A mission = a [`Simulation`](crate::sim::Simulation) feeding a
//! [`Navigator`](crate::nav::Navigator), with metrics accumulated against truth. Used by the
//! demo, the FMU and the bridge's `simulate`.
