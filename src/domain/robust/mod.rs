//! Robust scheduling: measures of how well a schedule tolerates timing
//! drift, and the multi-objective GA that trades speed for robustness.

pub mod monte_carlo;
pub mod pareto;
pub mod report;
pub mod slack;
pub mod solver;
