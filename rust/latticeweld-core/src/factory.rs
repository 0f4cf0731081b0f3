//! Envs from configs: the one place that knows both the env and the analytic policies, so
//! that neither depends on the other's user (the batch and the bindings build envs here).

use crate::control::Variant;
use crate::env::{ActionPrior, Env, EnvConfig, Residual};
use crate::error::Result;
use crate::mpc::{MpcPolicy, MpcSettings};
use crate::policy::AnalyticPolicy;

/// An env for a config, with the analytic prior attached when `residual` asks for one.
pub fn make_env(config: EnvConfig) -> Result<Env> {
    let env = Env::new(config.clone())?;
    let prior: Box<dyn ActionPrior> = match config.residual {
        Residual::None => return Ok(env),
        Residual::Paper => Box::new(AnalyticPolicy::new(Variant::Paper, &config)?),
        Residual::Tuned => Box::new(AnalyticPolicy::new(Variant::Tuned, &config)?),
        Residual::Mpc => Box::new(MpcPolicy::prior(MpcSettings::default(), &config)?),
    };
    Ok(env.with_prior(prior))
}
