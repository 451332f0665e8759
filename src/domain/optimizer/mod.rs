//! The optimizer: a genetic algorithm over the simulator, with heuristic
//! seeding and memetic local search on an interference-free proxy.

pub mod adaptive;
pub mod bound;
pub mod breeding;
pub mod engine;
pub mod focus;
pub mod local_search;
pub mod operators;
pub mod params;
pub mod progress;
pub mod proxy;
pub mod recordings;
pub mod report;
pub mod ruin;
pub mod seeding;
pub mod solver;
