//! The full env loop against the physics-only loop, alternated in one run (N = 1024, random
//! actions): `cargo run --release --features bench --example env_cost [repeats]`.
//! A quick check of per-substep savings; benchmarks/vector_throughput.py is the reference.
//! A second argument `env` times the env loop only (for a profiler); a third sets the
//! `sampling` option (`substep`, the default, or `control_step`), a fourth the threads (1).
use latticeweld_core::bench::{bench_physics_only, bench_rollout, BenchActions};
use latticeweld_core::env::tasks::CORNER_TURN_V0;
use latticeweld_core::env::{ConfigValue, EnvConfig};

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let mut config = EnvConfig::new(&CORNER_TURN_V0);
    if let Some(sampling) = std::env::args().nth(3) {
        config
            .set("sampling", &ConfigValue::Str(sampling))
            .expect("sampling is 'substep' or 'control_step'");
    }
    let threads: usize = std::env::args()
        .nth(4)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1);
    let (n, steps) = (1024, 400);
    if std::env::args().nth(2).as_deref() == Some("env") {
        for _ in 0..repeats {
            let env = bench_rollout(&config, n, threads, steps, BenchActions::Random, 7).unwrap();
            println!("env {env:.3} s");
        }
        return;
    }
    let mut ratios = Vec::new();
    for _ in 0..repeats {
        let env = bench_rollout(&config, n, threads, steps, BenchActions::Random, 7).unwrap();
        let physics = bench_physics_only(&config, n, threads, steps, 7).unwrap();
        ratios.push(physics / env);
        println!(
            "env {env:.3} s, physics {physics:.3} s, ratio {:.3}",
            physics / env
        );
    }
    ratios.sort_by(f64::total_cmp);
    println!(
        "median full env / physics-only throughput: {:.3}",
        ratios[repeats / 2]
    );
}
