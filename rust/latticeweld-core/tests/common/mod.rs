//! The seeded rollouts both behaviour locks (`golden.rs`, `golden_tasks.rs`) hash: each lock
//! says what it records of a step and of an episode's end through [`Record`].

use latticeweld_core::batch::{AutoresetMode, BatchEnv, BatchOut};
use latticeweld_core::control::Variant;
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, EpisodeMetrics, StepInfo, ACT_DIM};
use latticeweld_core::policy::AnalyticPolicy;
use rand::{Rng, SeedableRng};

pub fn config(
    task: &'static latticeweld_core::env::TaskDef,
    pairs: &[(&str, ConfigValue)],
) -> EnvConfig {
    let pairs: Vec<(String, ConfigValue)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    EnvConfig::from_pairs(task, &pairs).unwrap()
}

/// What a lock records: every step (the reset's included, as reward 0, not done) and every
/// episode's end, with the env that ended it.
pub trait Record {
    fn step(&mut self, obs: &[f32], reward: f64, term: bool, trunc: bool, info: &StepInfo);
    fn end(&mut self, metrics: &EpisodeMetrics, env: &Env);
}

/// Two seeded episodes of one env, each up to `max_steps` steps, recording the task's
/// observation channels: random actions in [-0.3, 0.3], or `analytic`'s.
pub fn single_rollout(
    rec: &mut impl Record,
    cfg: &EnvConfig,
    analytic: Option<Variant>,
    seed: u64,
    max_steps: usize,
) {
    let mut env = Env::new(cfg.clone()).unwrap();
    let d = env.obs_dim();
    let mut rng = latticeweld_core::rng::Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5eed);
    for ep in 0..2u64 {
        let (mut obs, info) = env.reset(Some(seed + ep)).unwrap();
        rec.step(&obs[..d], 0.0, false, false, &info);
        let mut policy = analytic.map(|v| AnalyticPolicy::new(v, cfg).unwrap());
        for _ in 0..max_steps {
            let a: [f32; ACT_DIM] = match policy.as_mut() {
                Some(p) => p.act(&obs[..d]),
                None => [(); ACT_DIM].map(|_| rng.random_range(-0.3f32..0.3)),
            };
            let r = env.step(&a).unwrap();
            rec.step(&r.obs[..d], r.reward, r.terminated, r.truncated, &r.info);
            obs = r.obs;
            if let Some(m) = r.metrics {
                rec.end(&m, &env);
                break;
            }
        }
    }
}

/// `n` envs on 2 threads, `steps` batched steps of random actions in [-1, 1] (NEXT_STEP
/// autoreset), recording every env.
pub fn batch_rollout(rec: &mut impl Record, cfg: &EnvConfig, n: usize, steps: usize, seed: u64) {
    let mut b = BatchEnv::new(cfg.clone(), n, 2, AutoresetMode::NextStep).unwrap();
    let d = b.obs_dim();
    let mut obs = vec![0f32; n * d];
    let mut infos = vec![StepInfo::default(); n];
    let seeds: Vec<u64> = (0..n as u64).map(|i| seed + i).collect();
    b.reset(Some(&seeds), None, &mut obs, &mut infos).unwrap();
    let mut rng = latticeweld_core::rng::Xoshiro256PlusPlus::seed_from_u64(seed);
    let (mut rew, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
    let mut metrics = vec![None; n];
    let mut final_obs = vec![0f32; n * d];
    let mut was_reset = vec![false; n];
    for _ in 0..steps {
        let a: Vec<f32> = (0..n * ACT_DIM)
            .map(|_| rng.random_range(-1.0f32..1.0))
            .collect();
        let out = BatchOut {
            obs: &mut obs,
            rewards: &mut rew,
            terminated: &mut term,
            truncated: &mut trunc,
            infos: &mut infos,
            metrics: &mut metrics,
            final_obs: &mut final_obs,
            was_reset: &mut was_reset,
        };
        b.step(&a, out).unwrap();
        for i in 0..n {
            rec.step(
                &obs[i * d..(i + 1) * d],
                rew[i],
                term[i],
                trunc[i],
                &infos[i],
            );
            if let Some(m) = &metrics[i] {
                rec.end(m, &b.envs[i]);
            }
        }
    }
}
