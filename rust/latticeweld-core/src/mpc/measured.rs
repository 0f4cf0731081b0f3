//! The measured variant's step: the job read from the observation, the state from the
//! robot's observer ([`super::observer`]), then the plan.

use std::sync::Arc;

use super::{MpcPolicy, MpcVariant, Situation};
use crate::env::observation::{ch, CHANNELS};
use crate::env::{EnvConfig, Layout, ACT_DIM};
use crate::error::{Error, Result};

/// At an episode's first observation: where the task observes the job's turning offset
/// (CornerTurn-v3), the config and the layout follow it, as they follow v_ref's channel.
/// True when they changed.
pub(super) fn adopt_observed_job(
    config: &mut EnvConfig,
    layout: &mut Arc<Layout>,
    obs: &[f32],
) -> bool {
    if obs.len() <= ch::TURN_OFFSET || !config.task.kind.has_turning_point() {
        return false;
    }
    let x0 = obs[ch::TURN_OFFSET] as f64 * (CHANNELS[ch::TURN_OFFSET].scale)(config);
    if (x0 - config.turn_offset).abs() <= 1e-6 {
        return false;
    }
    config.turn_offset = x0;
    *layout = Arc::new((config.task.layout)(config));
    true
}

impl MpcPolicy {
    /// The action for an observation (the measured variant).
    pub fn act(&mut self, obs: &[f32]) -> Result<[f32; ACT_DIM]> {
        if self.variant != MpcVariant::Measured {
            return Err(Error::InvalidState(
                "mpc_oracle acts on the env's true state: use act_true(env)".into(),
            ));
        }
        if !self.observer.started() && adopt_observed_job(&mut self.config, &mut self.layout, obs) {
            self.tuned.controller.gains.x0 = self.config.turn_offset;
        }
        let tuned = self.tuned.act(obs);
        let seen =
            self.observer
                .observe(&self.config, &self.nominal, &self.model, &self.layout, obs);
        // Where the robot starts is its turning point (it is placed there).
        let tp = *self
            .turning_point
            .get_or_insert([seen.z_measured[0], seen.z_measured[1]]);
        let layout = Arc::clone(&self.layout);
        let action = self.decide(
            &Situation {
                z: seen.z,
                eta: seen.eta,
                layout: &layout,
                v_ref: seen.measured.v_ref,
                turning_point: Some(tp),
            },
            tuned,
        );
        let block = self.current_block();
        self.observer.record(&self.config, block);
        Ok(action)
    }
}
