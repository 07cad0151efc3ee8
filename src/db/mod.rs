//! The trajectory database: grid, file format, build and look-up.

pub mod grid;
