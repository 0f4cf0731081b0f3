//! Rolls the MPC (both variants) and the tuned controller through seeded CornerTurn-v2
//! episodes and prints the corner's quality and the MPC's solve times:
//! `cargo run --release --example mpc_rollout -- [episodes] [name=value ...]`
//! (options like `noise=1`, MPC settings like `w_speed=2`).
use latticeweld_core::control::Variant;
use latticeweld_core::env::reward::CORNER_EXCLUSION;
use latticeweld_core::env::tasks::CORNER_TURN_V2;
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, OPTIONS};
use latticeweld_core::mpc::{MpcPolicy, MpcSettings, MpcVariant, MPC_SETTINGS};
use latticeweld_core::policy::AnalyticPolicy;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let episodes: u64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(5);
    let (mut options, mut settings) = (Vec::new(), Vec::new());
    for kv in args.iter().filter(|a| a.contains('=')) {
        let (k, v) = kv.split_once('=').unwrap();
        let v: f64 = v.parse().expect("a number");
        if MPC_SETTINGS.iter().any(|s| s.name == k) {
            settings.push((k.to_string(), v));
        } else {
            assert!(OPTIONS.iter().any(|o| o.name == k), "unknown name {k}");
            options.push((k.to_string(), ConfigValue::Num(v)));
        }
    }
    let cfg = EnvConfig::from_pairs(&CORNER_TURN_V2, &options).unwrap();
    let settings = MpcSettings::from_pairs(&settings).unwrap();
    for name in ["tuned", "tuned_band", "mpc", "mpc_oracle"] {
        let mut env = Env::new(cfg.clone()).unwrap();
        let mut mpc = (!name.starts_with("tuned")).then(|| {
            MpcPolicy::new(MpcVariant::parse(name).unwrap(), settings.clone(), &cfg).unwrap()
        });
        let variant = if name == "tuned_band" {
            Variant::TunedBand
        } else {
            Variant::Tuned
        };
        let mut tuned = AnalyticPolicy::new(variant, &cfg).unwrap();
        for ep in 0..episodes {
            let (mut obs, _) = env.reset(Some(10_000 + ep)).unwrap();
            tuned.reset();
            if let Some(m) = mpc.as_mut() {
                m.reset();
            }
            let (mut t, mut band_err, mut vmin, mut vmax) = (0.0, 0.0f64, f64::INFINITY, 0.0f64);
            loop {
                let a = match mpc.as_mut() {
                    Some(m) if m.variant == MpcVariant::Oracle => m.act_true(&env).unwrap(),
                    Some(m) => m.act(&obs[..env.obs_dim()]).unwrap(),
                    None => tuned.act(&obs[..env.obs_dim()]),
                };
                let r = env.step(&a).unwrap();
                t += cfg.control_dt;
                let v = r.info.weld_speed_mm_s;
                if t > 5.0
                    && r.metrics.is_none()
                    && !env.path().near_vertex(r.info.tip, CORNER_EXCLUSION)
                {
                    band_err = band_err.max((v - 7.5).abs());
                    vmin = vmin.min(v);
                    vmax = vmax.max(v);
                }
                obs = r.obs;
                if let Some(m) = r.metrics {
                    println!(
                        "{name:>10} seed {}: {} seam rms {:.3} max {:.3} vertex {:.3} mm | speed rmse {:.3}, band err after 5 s {:.2} mm/s [{vmin:.2}, {vmax:.2}] | drift {:.1} mm, {:.1} s",
                        10_000 + ep, m.outcome.name(), m.seam_rms_mm, m.seam_max_mm, m.vertex_seam_max_mm,
                        m.speed_rmse_mm_s, band_err, m.p0_drift_max_mm, m.duration_s
                    );
                    break;
                }
            }
        }
        if let Some(m) = mpc {
            let mut us = m.stats.solve_us.clone();
            us.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let q = |f: f64| us[((us.len() - 1) as f64 * f) as usize];
            println!(
                "{name}: {} solves, {} fallbacks, {} unconverged, {:.1} iterations/solve; solve time median {:.0} µs, p99 {:.0} µs, max {:.0} µs",
                m.stats.solves, m.stats.fallbacks, m.stats.unconverged,
                m.stats.iterations as f64 / m.stats.solves as f64, q(0.5), q(0.99), q(1.0)
            );
        }
    }
}
