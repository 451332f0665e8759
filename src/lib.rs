//! weldpath plans the welding paths of a multi-robot welding cell.
//!
//! The [`domain`] module holds the pure core: the layout model, plans, the
//! exact event-driven interference simulator and the optimizer. The service
//! adds [`db`] (the SQLite job store), [`jobs`] (the worker pool) and
//! [`http`] (the API), assembled by [`service`].

//!
//! The service half ([`http`], [`service`] and the [`cli`] that starts it)
//! needs the default feature `openapi`; without it the library is the domain,
//! the job store and the worker pool, and builds without utoipa.

#[cfg(feature = "openapi")]
pub mod cli;
pub mod db;
pub mod domain;
#[cfg(feature = "openapi")]
pub mod http;
pub mod jobs;
#[cfg(feature = "openapi")]
pub mod service;
