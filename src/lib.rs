//! boomcuf: refined (Carrera Unified Formulation) beam models of spinning tape-spring booms.
//!
//! * [`solver`]: the physics, a pure library (see `ARCHITECTURE.md`).
//! * [`analysis`]: the request/result schema shared by the command line and the HTTP API,
//!   validation, and the driver that runs an analysis on the solver.
//! * [`service`]: the HTTP service (`boomcuf serve`): jobs, queue, store, API.
//! * [`heap`]: the process' allocator setting (freed memory kept for the next solve).
//! * [`trade`]: trade studies: a base request and parameter values, one analysis per point,
//!   a table of chosen outputs (`POST /v1/studies`, `boomcuf study`).

// Index loops mirror the equations of docs/theory.md (K[(i,tau,a),(j,s,b)] ...); iterator
// chains would hide them.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod export;
pub mod heap;
pub mod service;
pub mod solver;
pub mod studies;
pub mod trade;
