//! The name-valued options: what an action means, which analytic controller a residual
//! agent adds to, and where the env samples its metrics and checks.

/// How the action in [-1, 1]^3 is interpreted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionMode {
    /// [τ_r, τ_l, τ_s] = a ⊙ [τ_wheel_max, τ_wheel_max, τ_slider_max].
    Torque,
    /// The paper's computed-torque input (eq 25): wheel accelerations u_p = a[0..2] u_p_max,
    /// turned into torques with the nominal model and the measured wheel speeds; τ_s = a[2] τ_slider_max.
    ComputedTorque,
}

impl ActionMode {
    pub const NAMES: [&'static str; 2] = ["torque", "computed_torque"];
}

/// Which analytic controller the env adds to the policy's action (residual learning).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Residual {
    None,
    Paper,
    Tuned,
}

impl Residual {
    pub const NAMES: [&'static str; 3] = ["none", "paper", "tuned"];
}

/// Where the env samples the seam metrics, the reward's sums and the episode-end checks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// After every physics substep (the default; what every recorded result used).
    Substep,
    /// Once per control step, after its last substep: the substeps in between only
    /// integrate the plant and its energy. Faster; an episode can end up to one control
    /// period later than under `Substep`, and the metrics are sampled 10× less densely at
    /// the default periods (docs/envs.md, "Sampling").
    ControlStep,
}

impl Sampling {
    pub const NAMES: [&'static str; 2] = ["substep", "control_step"];
}
