//! The measured MPC as the action prior of a residual env (`residual = "mpc"`): the env adds
//! `residual_scale` × the policy's action to the MPC's, and the MPC's observer records the
//! sum actually applied, as it records a DAgger learner's actions.

use serde::{Deserialize, Serialize};

use super::observer::Observer;
use super::{MpcPolicy, MpcVariant, A_DIM};
use crate::codec;
use crate::env::{ActionMode, ActionPrior, EnvConfig, ACT_DIM};
use crate::error::{Error, Result};
use crate::geometry::Vec2;

impl MpcPolicy {
    /// The measured MPC at `settings` as the prior of an env of `config`: computed-torque
    /// actions only (the observer records an applied action as its input block).
    pub fn prior(settings: super::MpcSettings, config: &EnvConfig) -> Result<Self> {
        if config.action_mode != ActionMode::ComputedTorque {
            return Err(Error::invalid(
                "residual",
                "'mpc' with action_mode 'torque'",
                "'mpc' with action_mode 'computed_torque' (the MPC's observer records the applied \
                 action as its input block)",
            ));
        }
        MpcPolicy::new(MpcVariant::Measured, settings, config)
    }
}

/// What the MPC prior changes while it runs (its config and layout are the episode's, set
/// by `reset`).
#[derive(Serialize, Deserialize)]
struct MpcPriorState {
    tuned: Vec<u8>,
    plan: Vec<f64>,
    have_plan: bool,
    since_solve: u64,
    turning_point: Option<Vec2>,
    observer: Observer,
    last_action: Option<[f32; ACT_DIM]>,
    applied_block: Option<[f64; A_DIM]>,
}

impl ActionPrior for MpcPolicy {
    fn reset(&mut self, episode: &EnvConfig) {
        // The episode's config: its job settings (v_ref, turning offset) and the robot's own
        // delay, lag and encoders, as the benchmark's MPC is built from a scenario's options;
        // always the nominal model. The counts restart, so an env's memory stays bounded.
        match MpcPolicy::new(self.variant, self.settings.clone(), episode) {
            Ok(fresh) => *self = fresh,
            Err(_) => MpcPolicy::reset(self), // same task and settings: unreachable
        }
        // The tuned fallback takes the episode's turning offset as given, not as measured.
        ActionPrior::reset(&mut self.tuned, episode);
    }

    fn act(&mut self, obs: &[f32]) -> [f32; ACT_DIM] {
        // A measured MPC always acts on an observation; zeros if it ever could not.
        MpcPolicy::act(self, obs).unwrap_or([0.0; ACT_DIM])
    }

    fn applied(&mut self, action: &[f32; ACT_DIM]) {
        // Refused only before a first observation or in torque mode, neither of which a
        // prior's env reaches (act runs first; `prior` refuses torque mode).
        let _ = self.record_applied(action);
    }

    fn box_clone(&self) -> Box<dyn ActionPrior> {
        Box::new(self.clone())
    }

    fn state_bytes(&self) -> Vec<u8> {
        codec::encode(&MpcPriorState {
            tuned: self.tuned.state_bytes(),
            plan: self.plan.clone(),
            have_plan: self.have_plan,
            since_solve: self.since_solve as u64,
            turning_point: self.turning_point,
            observer: self.observer.clone(),
            last_action: self.last_action,
            applied_block: self.applied_block,
        })
    }

    fn set_state_bytes(&mut self, bytes: &[u8]) -> Result<()> {
        let s: MpcPriorState = codec::decode("prior state", bytes)?;
        if s.plan.len() != self.plan.len() {
            return Err(Error::shape(
                "prior state plan",
                self.plan.len(),
                s.plan.len(),
            ));
        }
        let mut tuned = self.tuned.clone();
        tuned.set_state_bytes(&s.tuned)?;
        self.tuned = tuned;
        self.plan = s.plan;
        self.have_plan = s.have_plan;
        self.since_solve = s.since_solve as usize;
        self.turning_point = s.turning_point;
        self.observer = s.observer;
        self.last_action = s.last_action;
        self.applied_block = s.applied_block;
        Ok(())
    }
}
