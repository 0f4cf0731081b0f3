//! The sizes of observations and actions: what each task version observes (a prefix of
//! `observation::CHANNELS`) and the action's width. A leaf, so that the tasks and the
//! observation both read it.

/// Channels of the v0 observation (sensors and encoders).
pub const BASE_OBS_DIM: usize = 10;
/// CornerTurn-v1's observation: the base channels, odometry and clock.
pub const ODOMETRY_OBS_DIM: usize = 13;
/// LatticeCell's: v1's, plus the robot's own supervisor state (corner counter, turning).
pub const CELL_OBS_DIM: usize = 15;
/// CornerTurn-v3's: LatticeCell's channels (the supervisor channels read 0 in CornerTurn),
/// plus the job's turning offset.
pub const JOB_OBS_DIM: usize = 16;
/// The largest observation over all tasks; buffers are this long, envs use `obs_dim()`.
pub const MAX_OBS_DIM: usize = 16;
pub const ACT_DIM: usize = 3;
