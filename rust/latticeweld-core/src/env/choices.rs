//! The name-valued options: what an action means, which analytic controller a residual
//! agent adds to, and where the env samples its metrics and checks. The options table stores
//! each as its index in `NAMES`.

crate::closed_set! {
    /// How the action in [-1, 1]^3 is interpreted.
    pub enum ActionMode ("action_mode") {
        /// [τ_r, τ_l, τ_s] = a ⊙ [τ_wheel_max, τ_wheel_max, τ_slider_max].
        Torque = "torque",
        /// The paper's computed-torque input (eq 25): wheel accelerations u_p = a[0..2] u_p_max,
        /// turned into torques with the nominal model and the measured wheel speeds; τ_s = a[2] τ_slider_max.
        ComputedTorque = "computed_torque",
    }
}

crate::closed_set! {
    /// Which analytic controller the env adds to the policy's action (residual learning).
    pub enum Residual ("residual") {
        None = "none",
        Paper = "paper",
        Tuned = "tuned",
        /// The measured MPC (`crate::mpc`, default settings), on the env's observations.
        Mpc = "mpc",
    }
}

crate::closed_set! {
    /// Where the env samples the seam metrics, the reward's sums and the episode-end checks.
    pub enum Sampling ("sampling") {
        /// After every physics substep (the default; what every recorded result used).
        Substep = "substep",
        /// Once per control step, after its last substep: the substeps in between only
        /// integrate the plant and its energy. Faster; an episode can end up to one control
        /// period later than under `Substep`, and the metrics are sampled 10× less densely at
        /// the default periods (docs/envs.md, "Sampling").
        ControlStep = "control_step",
    }
}
