//! latticeweld-core: a pure-Rust model of the two-wheeled lattice-welding mobile robot of
//! Jeon, Kim & Park, "Modeling and Motion Control of Mobile Robot for Lattice Type
//! Welding", KSME Int. J. 16(1):83–93, 2002.
//!
//! Layers, each importing only those above it:
//! - [`error`], [`codec`], [`names`], [`rng`], [`params`]: the error type, the exact binary
//!   encoding of snapshots, closed sets of names, the seeded RNG, Table 1 parameters.
//! - [`plant`]: the constrained Lagrange dynamics and torch slider, integrated by RK4.
//! - [`geometry`], [`sensors`]: the lattice cell, torch tip, seam error, weld speed, sensors.
//! - [`control`]: the paper's controllers and a tuned analytic baseline.
//! - [`paper`]: the §4 simulations.
//! - [`env`]: tasks, options, observation, reward, outcome, metrics: one env instance.
//! - [`policy`]: the controllers as policies on observations, and residual envs.
//! - [`mpc`]: the nonlinear model-predictive controller (PANOC) and its state estimator.
//! - [`pool`], [`batch`]: the worker pool and N envs stepped in one call.

pub mod batch;
#[cfg(feature = "bench")]
pub mod bench;
pub mod codec;
pub mod control;
pub mod env;
pub mod error;
pub mod factory;
pub mod geometry;
pub mod mpc;
pub mod names;
pub mod paper;
pub mod params;
pub mod plant;
pub mod policy;
pub mod pool;
pub mod rng;
pub mod sensors;
pub mod supervisor;

pub use error::{Error, Result};
pub use factory::make_env;
pub use params::RobotParams;
pub use plant::{Plant, State, STATE_DIM};
