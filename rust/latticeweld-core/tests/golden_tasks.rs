//! Behaviour lock for the tasks and options beyond `golden.rs`'s v0 rollouts:
//! CornerTurn-v2 (with the start-state curriculum, the magnet, a residual agent) and
//! LatticeCell-v0. Each digest covers every observation channel, the step info, the episode
//! metrics and the per-section metrics, so any change of a trajectory in any bit shows.

mod common;

use common::{batch_rollout, config, single_rollout, Record};
use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::{CORNER_TURN_V2, LATTICE_CELL_V0};
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, EpisodeMetrics, StepInfo};
use sha2::{Digest, Sha256};

/// (config, analytic controllers to run on it).
fn option_sets() -> Vec<(EnvConfig, &'static [Variant])> {
    use ConfigValue::{Num, Range, Str};
    let both: &[Variant] = &[Variant::Paper, Variant::Tuned];
    vec![
        (config(&CORNER_TURN_V2, &[]), both),
        (
            config(&CORNER_TURN_V2, &[("start_rotation", Num(0.6))]),
            &[],
        ),
        (
            config(
                &CORNER_TURN_V2,
                &[
                    ("start_rotation_range", Range(0.0, 1.4)),
                    ("noise", Num(1.0)),
                ],
            ),
            &[],
        ),
        (
            config(
                &CORNER_TURN_V2,
                &[("magnet_hold", Num(20.0)), ("mismatch", Num(0.2))],
            ),
            both,
        ),
        (
            config(
                &CORNER_TURN_V2,
                &[
                    ("residual", Str("tuned".into())),
                    ("action_mode", Str("computed_torque".into())),
                ],
            ),
            &[],
        ),
        (config(&LATTICE_CELL_V0, &[]), &[Variant::Tuned]),
        (
            config(
                &LATTICE_CELL_V0,
                &[("noise", Num(1.0)), ("cell_width_range", Range(0.8, 1.2))],
            ),
            &[Variant::Tuned],
        ),
    ]
}

/// This lock's record: every observation channel, the reward, flags and all of the step info
/// of every step; every episode metric and the per-section metrics at every episode's end.
struct TaskDigest(Sha256);

impl Record for TaskDigest {
    fn step(&mut self, obs: &[f32], reward: f64, term: bool, trunc: bool, info: &StepInfo) {
        let h = &mut self.0;
        for v in obs {
            h.update(v.to_le_bytes());
        }
        h.update(reward.to_le_bytes());
        h.update([term as u8, trunc as u8, info.phase as u8]);
        let words = [
            info.seam_error_mm,
            info.weld_speed_mm_s,
            info.tip[0],
            info.tip[1],
            info.progress,
            info.p0_drift_mm,
        ];
        for v in words.iter().chain(&info.torque) {
            h.update(v.to_le_bytes());
        }
    }

    fn end(&mut self, m: &EpisodeMetrics, env: &Env) {
        let h = &mut self.0;
        h.update([m.completed as u8, m.outcome as u8]);
        h.update(m.steps.to_le_bytes());
        h.update(m.corners_done.to_le_bytes());
        for v in [
            m.seam_rms_mm,
            m.seam_max_mm,
            m.speed_rmse_mm_s,
            m.speed_max_err_mm_s,
            m.duration_s,
            m.energy_j,
            m.constraint_violation,
            m.p0_drift_max_mm,
            m.closure_gap_mm,
            m.straight_seam_rms_mm,
            m.apex_seam_max_mm,
            m.episode_return,
        ] {
            h.update(v.to_le_bytes());
        }
        for s in env.section_metrics() {
            for v in [
                s.seam_rms_mm,
                s.seam_max_mm,
                s.speed_rmse_mm_s,
                s.time_s,
                s.p0_drift_max_mm,
                s.energy_j,
            ] {
                h.update(v.to_le_bytes());
            }
        }
    }
}

fn single_digest(
    cfg: &EnvConfig,
    analytic: Option<Variant>,
    seed: u64,
    max_steps: usize,
) -> String {
    let mut rec = TaskDigest(Sha256::new());
    single_rollout(&mut rec, cfg, analytic, seed, max_steps);
    format!("{:x}", rec.0.finalize())
}

fn batch_digest(cfg: &EnvConfig, n: usize, steps: usize, seed: u64) -> String {
    let mut rec = TaskDigest(Sha256::new());
    batch_rollout(&mut rec, cfg, n, steps, seed);
    format!("{:x}", rec.0.finalize())
}

fn all_digests() -> Vec<String> {
    let mut out = Vec::new();
    for (k, (cfg, variants)) in option_sets().iter().enumerate() {
        let seed = 200 + k as u64;
        out.push(single_digest(cfg, None, seed, 300));
        for &v in *variants {
            out.push(single_digest(
                cfg,
                Some(v),
                seed,
                cfg.max_episode_steps as usize,
            ));
        }
        out.push(batch_digest(cfg, 8, 150, seed));
    }
    out
}

const GOLDEN: &[&str] = &[
    "ec141975ce7541c1a83e08f25680056a77cb4993e80636815b24e47fc715f7b7",
    "d46383a9b7a4e36fa227002cedc3c25614d099d9a82fc5a7a2adcd1a4935606d",
    "6f1adb7d58d3bc14dedac9610e96dd7f5927728639c316931331d3cc54fd14b3",
    "8a7d724ed21f8bccb4ce72eaa556f4a1c9efce4137fbbb3a50582c02f43cfb8b",
    "e8a55b98c813572bbf733564ef416456fa6bfe73f52dcac7cf959d46fb02d33c",
    "b431eb8361c345e3a6bd253d50f085dd47bae2342de4b8d793672f5f4083c356",
    "7d4e703188fa498e822a01a0f4691af66aa84725950dc627237b0929cc7d696e",
    "43ce24590db9a1e6ead09940fa8864ab7ae07667c6b5fdea846d07ed8ed67bb3",
    "a43e67a508ec75c4c803ad3ee45c4783eec83df5f44e31d35a5c08e7423d7bf9",
    "3614b9db829655d0078813e0a49db69c8b988f00776b5936dab1830be4762e5f",
    "cc117453a5dd2f10d8d1f996b7b80259aaf4c9a7fc049dd5ff0d15c79d415414",
    "d4740d3722dd5f2e599b6b02257b57b91404a0856ba8252602fbc8d7b589df8a",
    "85ab6f3a0c11000bfeb3e1e508f18f41da0f935ebab017524fd72bce795770ee",
    "8ae5f11038ade77cc946286ec16bd83151ae8d810ebea9732ca0af0336a1fa9a",
    "9f7ce458482dac41aafa3f09a9de2f00e57f6122fc938838fb32c0a9cf7f523f",
    "3e246415d2adaec042df01608bf33aeb94e2a6657f8d90d6239a5c83686526fa",
    "55f3842f5e1bebc58c18ebbfdeff19fc69ccd06dc32ae7837ab39017710ae625",
    "7903fa28063c38d77eb7c0aa7dbceabc280aff9a155a7e91f5155369566f0006",
    "ff875ea68e635f6af6c40ef06a5ddf8da7d4161ce93c3f65790195ca99e5526d",
    "ade925b5d30ccc77dfff2f14cf6f261d60e4497e54cbc96014e313e1c39576bf",
];

#[test]
fn seeded_rollouts_of_the_later_tasks_match_the_recorded_digests() {
    let got = all_digests();
    if std::env::var_os("LATTICEWELD_PRINT_DIGESTS").is_some() {
        println!("{got:#?}");
    }
    assert_eq!(got.len(), GOLDEN.len(), "{got:#?}");
    let changed: Vec<String> = (0..got.len())
        .filter(|&i| got[i] != GOLDEN[i])
        .map(|i| format!("rollout {i}: {}", got[i]))
        .collect();
    assert!(changed.is_empty(), "changed: {changed:#?}");
}
