//! The measured variant's step: the job read from the observation, the state from the
//! robot's observer ([`super::observer`]), then the plan.

use std::sync::Arc;

use super::observer::Observer;
use super::{MpcPolicy, MpcVariant, Situation};
use crate::env::observation::{ch, CHANNELS};
use crate::env::{ActionMode, EnvConfig, Layout, ACT_DIM};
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
        self.last_action = Some(action);
        self.applied_block = None;
        Ok(action)
    }

    /// Records the action actually applied to the last observation, when it was not this
    /// policy's (another controller acted, as a DAgger learner does): the observer's filter
    /// and delay prediction and the plan's input-change term then follow the robot's real
    /// commands. Computed-torque action mode only (the block is the action rescaled).
    pub fn record_applied(&mut self, action: &[f32]) -> Result<()> {
        if self.variant != MpcVariant::Measured {
            return Err(Error::InvalidState(
                "mpc_oracle reads the true state: it has no observer to record into".into(),
            ));
        }
        if self.config.action_mode != ActionMode::ComputedTorque {
            return Err(Error::invalid(
                "action_mode",
                "'torque'",
                "'computed_torque' (an applied action is recorded as its input block)",
            ));
        }
        let block = Observer::block_of_action(&self.config, &self.model, action)?;
        let Some(own) = self.last_action else {
            return Err(Error::InvalidState(
                "no observation yet: call act before recording the applied action".into(),
            ));
        };
        if action == own {
            return Ok(()); // its own action: already recorded, exactly
        }
        self.observer.replace_last(&self.config, block);
        if self.have_plan {
            // The next solve's input-change term starts from what was applied. The plan's
            // block stays what the MPC applies for the rest of its block (at a control period
            // shorter than the block, writing the applied one into the plan would add another
            // controller's share to the MPC's own at every remaining step).
            self.applied_block = Some(block);
        }
        Ok(())
    }
}
