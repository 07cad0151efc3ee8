//! The energy-optimal control problem (Sec 5.3).

pub mod plant;
