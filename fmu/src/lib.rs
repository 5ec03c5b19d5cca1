//! FMI 2.0 Co-Simulation FMUs: `AuvNavMission` and `AuvNavFilter`.
#![warn(missing_docs)]
