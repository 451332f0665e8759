//! The optimizer: a genetic algorithm over the simulator, with heuristic
//! seeding and memetic local search on an interference-free proxy.

pub mod params;
pub mod proxy;
