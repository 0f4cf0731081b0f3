//! Per-episode options mean the same thing however they are given: at construction, per
//! episode (`set_options`), drawn from a degenerate range, or in another keyword order. The
//! residual prior follows the episode's drawn job settings.

use latticeweld_core::env::tasks::CORNER_TURN_V2;
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, TaskDef};
use latticeweld_core::make_env;

fn pairs(items: &[(&str, ConfigValue)]) -> Vec<(String, ConfigValue)> {
    items
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

fn built(task: &'static TaskDef, items: &[(&str, ConfigValue)]) -> Env {
    make_env(EnvConfig::from_pairs(task, &pairs(items)).unwrap()).unwrap()
}

/// Observations of `steps` steps under a fixed action sequence.
fn rollout(env: &mut Env, seed: u64, steps: usize) -> Vec<Vec<f32>> {
    let d = env.obs_dim();
    let mut out = vec![env.reset(Some(seed)).unwrap().0[..d].to_vec()];
    for k in 0..steps {
        let a = [0.2 + 0.01 * (k % 5) as f32, 0.25, -0.05];
        let r = env.step(&a).unwrap();
        out.push(r.obs[..d].to_vec());
        if r.terminated || r.truncated {
            break;
        }
    }
    out
}

fn num(v: f64) -> ConfigValue {
    ConfigValue::Num(v)
}

#[test]
fn the_weld_speed_channel_is_scaled_by_the_episodes_v_ref_however_it_is_given() {
    let mut constructed = built(&CORNER_TURN_V2, &[("v_ref", num(0.01))]);
    let mut per_episode = built(&CORNER_TURN_V2, &[]);
    per_episode
        .set_options(&pairs(&[("v_ref", num(0.01))]))
        .unwrap();
    let mut drawn = built(
        &CORNER_TURN_V2,
        &[("v_ref_range", ConfigValue::Range(0.01, 0.01))],
    );
    let reference = rollout(&mut constructed, 0, 30);
    assert_eq!(rollout(&mut per_episode, 0, 30), reference);
    assert_eq!(rollout(&mut drawn, 0, 30), reference);
    // And the channel is the measured speed over that v_ref: at rest it reads 0, and while
    // moving it differs from the default scale's reading by the ratio of the two v_refs.
    let mut default = built(&CORNER_TURN_V2, &[]);
    let slow = rollout(&mut default, 0, 30);
    let k = reference.len().min(slow.len()) - 1;
    let (a, b) = (reference[k][8] as f64, slow[k][8] as f64);
    assert!(
        a != 0.0 && (a * 0.01 / (b * 0.0075) - 1.0).abs() < 1e-5,
        "{a} {b}"
    );
}

#[test]
fn draws_do_not_depend_on_the_order_the_ranges_were_given_in() {
    let noise = ("noise_range", ConfigValue::Range(0.0, 1.0));
    let speed = ("v_ref_range", ConfigValue::Range(0.006, 0.009));
    let offset = ("turn_offset_range", ConfigValue::Range(0.2, 0.26));
    let mut one = built(
        &CORNER_TURN_V2,
        &[noise.clone(), speed.clone(), offset.clone()],
    );
    let mut other = built(&CORNER_TURN_V2, &[offset, speed, noise]);
    for seed in 0..4 {
        assert_eq!(rollout(&mut one, seed, 20), rollout(&mut other, seed, 20));
    }
}

#[test]
fn an_option_and_its_range_in_one_call_are_refused_on_both_paths() {
    let both = pairs(&[
        ("noise_range", ConfigValue::Range(0.0, 0.0)),
        ("noise", num(1.0)),
    ]);
    let err = EnvConfig::from_pairs(&CORNER_TURN_V2, &both)
        .unwrap_err()
        .to_string();
    assert!(err.contains("noise") && err.contains("not both"), "{err}");
    let env = built(&CORNER_TURN_V2, &[]);
    let err = env.config().with_options(&both).unwrap_err().to_string();
    assert!(err.contains("not both"), "{err}");
}

#[test]
fn the_residual_prior_follows_the_episodes_turning_offset_and_v_ref() {
    let task = &CORNER_TURN_V2;
    let residual = ("residual", ConfigValue::Str("paper".into()));
    for (x0, v_ref) in [(0.20, 0.0075), (0.25, 0.006), (0.22, 0.011)] {
        let mut constructed = built(
            task,
            &[
                residual.clone(),
                ("turn_offset", num(x0)),
                ("v_ref", num(v_ref)),
            ],
        );
        let mut per_episode = built(task, std::slice::from_ref(&residual));
        per_episode
            .set_options(&pairs(&[("turn_offset", num(x0)), ("v_ref", num(v_ref))]))
            .unwrap();
        let mut drawn = built(
            task,
            &[
                residual.clone(),
                ("turn_offset_range", ConfigValue::Range(x0, x0)),
                ("v_ref_range", ConfigValue::Range(v_ref, v_ref)),
            ],
        );
        let reference = rollout(&mut constructed, 3, 40);
        assert_eq!(rollout(&mut per_episode, 3, 40), reference, "x0 {x0}");
        assert_eq!(rollout(&mut drawn, 3, 40), reference, "x0 {x0}");
    }
    // Two offsets give two different first actions of the prior (seen in the next observation).
    let mut near = built(task, &[residual.clone(), ("turn_offset", num(0.20))]);
    let mut far = built(task, &[residual, ("turn_offset", num(0.25))]);
    assert_ne!(rollout(&mut near, 3, 1)[1], rollout(&mut far, 3, 1)[1]);
}

#[test]
fn infeasible_starts_are_redrawn_and_infeasible_geometry_is_refused() {
    use latticeweld_core::env::tasks::LATTICE_CELL_V0;
    use latticeweld_core::env::Outcome;
    // init_spread 2.5: about a quarter of raw draws start out of bounds; none may end at once.
    let mut env = built(&CORNER_TURN_V2, &[("init_spread", num(2.5))]);
    for seed in 0..30 {
        env.reset(Some(seed)).unwrap();
        let r = env.step(&[0.0, 0.0, 0.0]).unwrap();
        let ended_at_once = r.metrics.is_some_and(|m| m.outcome != Outcome::TimeLimit);
        assert!(!ended_at_once, "seed {seed} started infeasible");
    }
    // Where the first draw is feasible no redraw happens: two envs agree bit for bit.
    let mut plain = built(&CORNER_TURN_V2, &[]);
    let mut again = built(&CORNER_TURN_V2, &[]);
    assert_eq!(rollout(&mut plain, 4, 10), rollout(&mut again, 4, 10));
    // A cell whose start is in wall contact for every draw is refused at construction.
    let pairs = pairs(&[("turn_offset", num(0.165))]);
    let err = Env::new(EnvConfig::from_pairs(&LATTICE_CELL_V0, &pairs).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("turn_offset = 0.165") && err.contains("wall_contact"),
        "{err}"
    );
    let mut cell = built(&LATTICE_CELL_V0, &[]);
    assert!(cell.set_options(&pairs).is_err());
    cell.reset(Some(0)).unwrap();
}
