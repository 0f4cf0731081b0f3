//! Rolls the analytic policies through both envs: `cargo run --release --example env_rollout`.
use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::{CORNER_TURN_V0, STRAIGHT_SEAM_V0};
use latticeweld_core::env::{ActionMode, Env, EnvConfig};
use latticeweld_core::policy::AnalyticPolicy;

fn main() {
    for task in [&CORNER_TURN_V0, &STRAIGHT_SEAM_V0] {
        for mode in [ActionMode::Torque, ActionMode::ComputedTorque] {
            for control_dt in [0.1, 0.01] {
                for variant in [Variant::Paper, Variant::Tuned] {
                    let mut cfg = EnvConfig::new(task);
                    cfg.action_mode = mode;
                    cfg.control_dt = control_dt;
                    cfg.max_episode_steps = (120.0 / control_dt) as u32;
                    let mut env = Env::new(cfg.clone()).unwrap();
                    let mut pol = AnalyticPolicy::new(variant, &cfg).unwrap();
                    let (mut obs, _) = env.reset(Some(1)).unwrap();
                    let mut amax = [0f32; 3];
                    loop {
                        let a = pol.act(&obs);
                        for i in 0..3 {
                            amax[i] = amax[i].max(a[i].abs());
                        }
                        let r = env.step(&a).unwrap();
                        obs = r.obs;
                        if let Some(m) = r.metrics {
                            println!("{task:?} {mode:?} dt={control_dt} {variant:?}: {} seam rms {:.3} max {:.3} mm, speed rmse {:.3} max {:.3} mm/s, t={:.1}s E={:.3} ret={:.1} amax={:?}",
                                m.outcome.name(), m.seam_rms_mm, m.seam_max_mm, m.speed_rmse_mm_s, m.speed_max_err_mm_s, m.duration_s, m.energy_j, m.episode_return, amax);
                            break;
                        }
                    }
                }
            }
        }
    }
}
