//! weldpath plans the welding paths of a multi-robot welding cell.
//!
//! The [`domain`] module holds the pure core: the layout model, plans, the
//! exact event-driven interference simulator and the optimizer. The service
//! adds [`db`] (the SQLite job store), [`jobs`] (the worker pool) and
//! [`http`] (the API), assembled by [`service`].

pub mod cli;
pub mod db;
pub mod domain;
pub mod http;
pub mod jobs;
pub mod service;
