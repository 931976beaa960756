//! boomcuf: refined (Carrera Unified Formulation) beam models of spinning tape-spring booms.
//!
//! In data-flow order (`ARCHITECTURE.md` has each module's invariant):
//!
//! * [`solver`]: the physics, a pure library: no I/O, no serde, no HTTP.
//! * [`analysis`]: the request/result schema shared by the command line and the HTTP API,
//!   validation, and the driver that runs an analysis on the solver.
//! * [`export`]: what a result becomes for people and other tools: Campbell SVG/CSV, VTK mode
//!   shapes, CalculiX decks (and `ccx_run`, the one module here that starts a process).
//! * [`trade`]: trade studies: a base request and parameter values, one analysis per point,
//!   a table of chosen outputs (`POST /v1/studies`, `boomcuf study`).
//! * [`studies`]: the paper's study whose report and README tables are committed in `docs/`.
//! * [`service`]: the HTTP service (`boomcuf serve`): jobs, queue, store, API, dashboard.
//! * [`heap`]: the process' allocator setting (freed memory kept for the next solve).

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
