//! Action → torques: the residual prior added and clipped, then torque or computed-torque
//! mode (25) with the limits of the actuators.

use super::observation::{ch, ACT_DIM, CHANNELS};
use super::{ActionMode, Env};

impl Env {
    /// The action the plant receives: the policy's, plus the prior's when residual, clipped.
    pub(super) fn applied_action(&mut self, action: &[f32]) -> [f64; 3] {
        // The policy's action is clipped to [-1, 1] first, residual or not.
        let mut a =
            [action[0] as f64, action[1] as f64, action[2] as f64].map(|v| v.clamp(-1.0, 1.0));
        if let Some(prior) = self.prior.as_mut() {
            let base = prior.act(&self.last_obs[..self.config.obs_dim()]);
            let k = self.config.residual_scale;
            for i in 0..ACT_DIM {
                a[i] = (base[i] as f64 + k * a[i]).clamp(-1.0, 1.0);
            }
            prior.applied(&a.map(|v| v as f32));
        }
        a
    }

    /// Torques the actuators apply for a clipped action. The computed-torque action uses the
    /// wheel speeds the robot measured at the start of the step (in the last observation).
    pub(super) fn torques(&self, a: [f64; 3]) -> [f64; 3] {
        let c = &self.config;
        let tau_s = a[2] * c.tau_slider_max;
        let (tr, tl) = match c.action_mode {
            ActionMode::Torque => (a[0] * c.tau_wheel_max, a[1] * c.tau_wheel_max),
            ActionMode::ComputedTorque => {
                let measured = |i: usize| self.last_obs[i] as f64 * (CHANNELS[i].scale)(c);
                let m_eta = [measured(ch::DTHETA_R), measured(ch::DTHETA_L)];
                let t = self.nominal_plant.computed_torque(
                    0.0,
                    m_eta,
                    [a[0] * c.u_p_max, a[1] * c.u_p_max],
                );
                (t[0], t[1])
            }
        };
        let lim = c.tau_wheel_max;
        [tr.clamp(-lim, lim), tl.clamp(-lim, lim), tau_s]
    }
}
