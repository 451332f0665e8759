//! The optimizer: a genetic algorithm over the simulator, with heuristic
//! seeding and memetic local search on an interference-free proxy.

pub mod params;
pub mod proxy;
pub mod local_search;
pub mod operators;
pub mod bound;
pub mod seeding;
pub mod solver;
pub mod report;
