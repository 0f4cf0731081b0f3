//! Behaviour lock: SHA-256 digests of seeded rollouts (both v0 tasks, several option sets, both action modes, single and batch, random and
//! analytic actions). A digest changes only if a trajectory changes in any bit.

mod common;

use common::{batch_rollout, config, single_rollout, Record};
use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::{CORNER_TURN_V0, STRAIGHT_SEAM_V0};
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, EpisodeMetrics, StepInfo};
use sha2::{Digest, Sha256};

fn option_sets() -> Vec<(&'static str, EnvConfig)> {
    use ConfigValue::{Num, Str};
    let mut out = Vec::new();
    for (tname, task) in [("corner", &CORNER_TURN_V0), ("straight", &STRAIGHT_SEAM_V0)] {
        out.push((tname, config(task, &[])));
        out.push((
            tname,
            config(task, &[("action_mode", Str("computed_torque".into()))]),
        ));
        out.push((
            tname,
            config(
                task,
                &[
                    ("noise", Num(1.0)),
                    ("mismatch", Num(0.2)),
                    ("init_spread", Num(1.0)),
                    ("wheel_friction", Num(0.001)),
                    ("slider_friction", Num(2.0)),
                ],
            ),
        ));
    }
    out
}

/// The v0 lock's record: the observation, reward, flags, phase, seam error, weld speed, tip
/// and progress of every step; the metrics of every episode's end.
struct V0Digest(Sha256);

impl Record for V0Digest {
    fn step(&mut self, obs: &[f32], reward: f64, term: bool, trunc: bool, info: &StepInfo) {
        let h = &mut self.0;
        for v in obs {
            h.update(v.to_le_bytes());
        }
        h.update(reward.to_le_bytes());
        h.update([term as u8, trunc as u8, info.phase as u8]);
        for v in [
            info.seam_error_mm,
            info.weld_speed_mm_s,
            info.tip[0],
            info.tip[1],
            info.progress,
        ] {
            h.update(v.to_le_bytes());
        }
    }

    fn end(&mut self, m: &EpisodeMetrics, _env: &Env) {
        let h = &mut self.0;
        h.update([m.completed as u8, m.outcome as u8]);
        h.update(m.steps.to_le_bytes());
        for v in [
            m.seam_rms_mm,
            m.seam_max_mm,
            m.speed_rmse_mm_s,
            m.speed_max_err_mm_s,
            m.duration_s,
            m.energy_j,
            m.constraint_violation,
            m.episode_return,
        ] {
            h.update(v.to_le_bytes());
        }
    }
}

fn single_digest(
    cfg: &EnvConfig,
    analytic: Option<Variant>,
    seed: u64,
    max_steps: usize,
) -> String {
    let mut rec = V0Digest(Sha256::new());
    single_rollout(&mut rec, cfg, analytic, seed, max_steps);
    format!("{:x}", rec.0.finalize())
}

fn batch_digest(cfg: &EnvConfig, n: usize, steps: usize, seed: u64) -> String {
    let mut rec = V0Digest(Sha256::new());
    batch_rollout(&mut rec, cfg, n, steps, seed);
    format!("{:x}", rec.0.finalize())
}

fn all_digests() -> Vec<String> {
    let mut out = Vec::new();
    for (k, (_, cfg)) in option_sets().iter().enumerate() {
        let seed = 100 + k as u64;
        out.push(single_digest(cfg, None, seed, 300));
        out.push(single_digest(cfg, Some(Variant::Paper), seed, 1200));
        out.push(single_digest(cfg, Some(Variant::Tuned), seed, 1200));
        out.push(batch_digest(cfg, 8, 150, seed));
    }
    out
}

const GOLDEN: &[&str] = &[
    "03952dbe199e3c95ea54e6bd1184beb9b187714c7a2a172f3bf105dea3569aa8",
    "d02ab18b9bfc09fce485f89ff0e9d5fdefb6027909dcc201d14c25ee02dcaf95",
    "974d8362eeb504941cdc9427cae02d53bb92981585a352718a0f835d4abb3822",
    "d921fd8072ea037589d7c8f48ef9453943fe992be705d4b57f59692a08c3ee9c",
    "32628178700e1a92d475bea8c6b3ce8214d40ab7d0598ee8bf4c012aa5a4c114",
    "7eb3738f16397fb78697184951f21f4a59c51e3cc77a8423f0dae37b43d39ebe",
    // Rollouts 6 and 10 run the tuned controller, whose post-turn line (LatticeCell's
    // handover) can act in CornerTurn's last steps: they lock the controller as well.
    "3c7151bcb0237b49bc7e3e83f2fbf1a2f32416f9fe8e99e2f109793860436e65",
    "1db60cc41ad86b61de59178d78852e0eaec8677cf4607a2db03414684684178e",
    "eba645ce85789c011706a0c14cd0e6ced4cf958d2631f60fec8e4f401e88b584",
    "5fb10a1eef9dbdba6c93679fefaa0761d4e66e8b10ce9e0de5cbd27f749030fb",
    "d4ed90284a55a69b798f4594a5421fec13a56593a60deec65e20d08c1f4199ec",
    "f91426b6a4ff22e9a5c5624bd415b8cf1f0de3e8e04c8eae57616631dd045230",
    "8b62c08521a3f50560f0674ed48fa0be4938234cb4676ec75abcff9b01628541",
    "7232f5303aea1d20cd2062e3aa676aacf4a6b886716f8f47c6a3f5dbd02c8cef",
    "754682bd102cf3a91137524bdd93c4be979f711462199139380947f18ecfbac1",
    "edafd7b82797fc88a5ff14bb99c1689df5511ea1e47a67feea98fba7bceac50f",
    "4922dd629a80640151168b667ac28b554f8d3f439e12cc2b6ca918098f574a7f",
    "8e3debafb9df2f99d5c94d20c2d68feafc041cb324f4c36a3b53f295a32dbf75",
    "d4822f4a5c0bf41488dcee59895bb07e39680db7e0793f41ad07b1025b012db7",
    "6a12ab91b544eb9d3fb71d6b6eb7fa85d0d68c43618f8b7d3369d8f7d66aea08",
    "25dc1dd841681c968288ae7b1f7f1811a7336dc507b4839c78fbcb694b09f5c4",
    "4891643ed8a02bfba0f63215b89f50151482745b519e6e3c58b65300eedf1380",
    "2269b2d7fe2a45787697741cdcabf9e4f4947bfc5266ddd28ff5a1dc286f0521",
    "74e1e83eea028d1181d9550c2bc69f4230ee98f0cd256ea348f20ab98563a345",
];

#[test]
fn seeded_rollouts_match_the_recorded_digests() {
    let got = all_digests();
    assert_eq!(got.len(), GOLDEN.len());
    let changed: Vec<String> = (0..got.len())
        .filter(|&i| got[i] != GOLDEN[i])
        .map(|i| format!("rollout {i}: {}", got[i]))
        .collect();
    assert!(changed.is_empty(), "changed: {changed:#?}");
}
