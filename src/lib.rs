//! weldpath plans the welding paths of a multi-robot welding cell.
//!
//! The [`domain`] module holds the pure core: the layout model, plans, the
//! exact event-driven interference simulator and the optimizer.

pub mod cli;
pub mod domain;
pub mod db;
pub mod jobs;
