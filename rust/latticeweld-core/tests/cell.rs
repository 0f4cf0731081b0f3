//! LatticeCell: the analytic supervisors weld whole cells, the seam closes, the robot's own
//! corner counter matches the corners, and per-section metrics add up.

use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::LATTICE_CELL_V0;
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, EpisodeMetrics, Outcome};
use latticeweld_core::policy::AnalyticPolicy;

fn cell(pairs: &[(&str, ConfigValue)]) -> EnvConfig {
    let pairs: Vec<(String, ConfigValue)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    EnvConfig::from_pairs(&LATTICE_CELL_V0, &pairs).unwrap()
}

fn run(variant: Variant, cfg: &EnvConfig, seed: u64) -> (EpisodeMetrics, Vec<f32>, Env) {
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut policy = AnalyticPolicy::new(variant, cfg).unwrap();
    let (mut obs, _) = env.reset(Some(seed)).unwrap();
    loop {
        let a = policy.act(&obs[..env.obs_dim()]);
        let r = env.step(&a).unwrap();
        obs = r.obs;
        if let Some(m) = r.metrics {
            return (m, obs[..env.obs_dim()].to_vec(), env);
        }
    }
}

#[test]
fn the_tuned_supervisor_welds_the_whole_cell() {
    let (m, obs, env) = run(Variant::Tuned, &cell(&[]), 0);
    assert_eq!(m.outcome, Outcome::Success, "{m:?}");
    assert_eq!((m.corners_done, m.closure_gap_mm), (4, 0.0));
    assert!(
        m.p0_drift_max_mm < 10.0 && m.seam_rms_mm < 0.5 && m.speed_rmse_mm_s < 1.5,
        "{m:?}"
    );
    // The robot's own counter saw four corners; about 4 m of seam at 7.5 mm/s.
    assert_eq!(obs[13], 4.0);
    assert!((520.0..620.0).contains(&m.duration_s), "{}", m.duration_s);
    let sections = env.section_metrics();
    assert_eq!(sections.len(), 9);
    let energy: f64 = sections.iter().map(|s| s.energy_j).sum();
    assert!(
        (energy - m.energy_j).abs() < 1e-9 * m.energy_j,
        "{energy} vs {}",
        m.energy_j
    );
    for s in &sections {
        assert!(s.time_s > 20.0, "{s:?}");
        assert!(s.kind == "corner" || s.p0_drift_max_mm == 0.0, "{s:?}");
    }
}

#[test]
fn the_papers_supervisor_loses_the_seam_after_the_first_corner() {
    // docs/envs.md: Table 2's straight law corrects P0's turning drift by spinning about P0.
    let (m, _, _) = run(Variant::Paper, &cell(&[]), 0);
    assert_eq!((m.outcome, m.corners_done), (Outcome::SeamLost, 1), "{m:?}");
}

#[test]
fn other_cell_sizes_and_offsets_weld_too() {
    for (w, l, x0) in [(0.75, 0.95, 0.255), (1.4, 1.2, 0.24), (1.0, 1.5, 0.2)] {
        let cfg = cell(&[
            ("cell_width", ConfigValue::Num(w)),
            ("cell_length", ConfigValue::Num(l)),
            ("turn_offset", ConfigValue::Num(x0)),
        ]);
        let (m, _, env) = run(Variant::Tuned, &cfg, 1);
        assert_eq!(m.outcome, Outcome::Success, "{w} x {l}, x0 {x0}: {m:?}");
        let time: f64 = env.section_metrics().iter().map(|s| s.time_s).sum();
        let seam = 2.0 * (w + l) - 0.0; // the bead closes where it started
        assert!(
            (time * 0.0075 - seam).abs() < 0.15 * seam,
            "{time} s for {seam} m"
        );
    }
}

#[test]
fn infeasible_cells_are_refused_naming_the_limit() {
    let err = EnvConfig::from_pairs(
        &LATTICE_CELL_V0,
        &[("cell_width".to_string(), ConfigValue::Num(0.6))],
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("cell_width") && err.contains("[0.710, 1.5]"),
        "{err}"
    );
    let err = EnvConfig::from_pairs(
        &latticeweld_core::env::tasks::CORNER_TURN_V1,
        &[("cell_width".to_string(), ConfigValue::Num(1.2))],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("only applies to LatticeCell"), "{err}");
}

#[test]
#[allow(clippy::needless_range_loop)] // k indexes the reference trace and the step
fn a_batch_of_cells_is_bit_identical_to_single_envs_at_any_thread_count() {
    use latticeweld_core::batch::{AutoresetMode, BatchEnv, BatchOut};
    use latticeweld_core::env::StepInfo;
    let cfg = cell(&[
        ("noise", ConfigValue::Num(1.0)),
        ("mismatch", ConfigValue::Num(0.1)),
    ]);
    let (n, steps) = (3, 1300); // through the first corner and its handover
    let d = cfg.obs_dim();
    let seeds: Vec<u64> = (0..n as u64).map(|i| 40 + i).collect();
    let mut reference = Vec::new();
    for &seed in &seeds {
        let mut env = Env::new(cfg.clone()).unwrap();
        let mut policy = AnalyticPolicy::new(Variant::Tuned, &cfg).unwrap();
        let (mut obs, _) = env.reset(Some(seed)).unwrap();
        let mut trace = Vec::new();
        for _ in 0..steps {
            let a = policy.act(&obs[..d]);
            obs = env.step(&a).unwrap().obs;
            trace.push(obs[..d].to_vec());
        }
        reference.push(trace);
    }
    for threads in [1, 2] {
        let mut batch = BatchEnv::new(cfg.clone(), n, threads, AutoresetMode::NextStep).unwrap();
        let mut policies: Vec<AnalyticPolicy> = (0..n)
            .map(|_| AnalyticPolicy::new(Variant::Tuned, &cfg).unwrap())
            .collect();
        let mut obs = vec![0f32; n * d];
        let mut infos = vec![StepInfo::default(); n];
        batch
            .reset(Some(&seeds), None, &mut obs, &mut infos)
            .unwrap();
        let (mut rew, mut te, mut tr) = (vec![0.0; n], vec![false; n], vec![false; n]);
        let (mut metrics, mut fo, mut wr) = (vec![None; n], vec![0f32; n * d], vec![false; n]);
        for k in 0..steps {
            let actions: Vec<f32> = (0..n)
                .flat_map(|i| policies[i].act(&obs[i * d..(i + 1) * d]))
                .collect();
            let out = BatchOut {
                obs: &mut obs,
                rewards: &mut rew,
                terminated: &mut te,
                truncated: &mut tr,
                infos: &mut infos,
                metrics: &mut metrics,
                final_obs: &mut fo,
                was_reset: &mut wr,
            };
            batch.step(&actions, out).unwrap();
            for i in 0..n {
                assert_eq!(
                    obs[i * d..(i + 1) * d],
                    reference[i][k][..],
                    "threads {threads}, env {i}, step {k}"
                );
            }
        }
    }
}
