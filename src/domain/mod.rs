//! The pure, synchronous core of weldpath: layout, plan, geometry, simulator,
//! optimizer and robustness. Nothing here does I/O or uses an async runtime;
//! randomness is always passed in as a seeded generator.

pub mod boundary;
pub mod broad_phase;
pub mod checkpoint;
pub mod comparison;
#[cfg(test)]
pub(crate) mod examples;
pub mod export;
pub mod finite;
pub mod geometry;
pub mod integral;
pub mod interlock;
pub mod layout;
pub mod motion;
pub mod naive;
pub mod optimizer;
pub mod plan;
pub mod robust;
pub mod simulator;
pub mod start_queue;
pub mod start_state;
pub mod trace;
pub mod validation;
