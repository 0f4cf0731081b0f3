//! Envs from configs: the one place that knows both the env and the analytic policies, so
//! that neither depends on the other's user (the batch and the bindings build envs here).

use crate::control::Variant;
use crate::env::{Env, EnvConfig, Residual};
use crate::error::Result;
use crate::policy::AnalyticPolicy;

/// An env for a config, with the analytic prior attached when `residual` asks for one.
pub fn make_env(config: EnvConfig) -> Result<Env> {
    let variant = match config.residual {
        Residual::None => None,
        Residual::Paper => Some(Variant::Paper),
        Residual::Tuned => Some(Variant::Tuned),
    };
    let env = Env::new(config.clone())?;
    Ok(match variant {
        Some(v) => env.with_prior(Box::new(AnalyticPolicy::new(v, &config)?)),
        None => env,
    })
}
