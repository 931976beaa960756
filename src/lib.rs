//! boomcuf: refined (Carrera Unified Formulation) beam models of spinning tape-spring booms.
//!
//! * [`solver`]: the physics, a pure library (see `ARCHITECTURE.md`).
//! * [`analysis`]: the request/result schema shared by the command line and the HTTP API,
//!   validation, and the driver that runs an analysis on the solver.

pub mod solver;
pub mod analysis;
