//! Prints a summary of the §4 runs: `cargo run --release --example paper_summary`.
use latticeweld_core::control::{TurnDerivative, Variant};
use latticeweld_core::paper::{simulate, Scenario};

fn main() {
    for (scenario, dur) in [(Scenario::Straight, 40.0), (Scenario::Turning, 75.0)] {
        for variant in [Variant::Paper, Variant::Tuned] {
            let run = simulate(scenario, variant, TurnDerivative::Implicit, dur, 0.01).unwrap();
            let t = run.column("t");
            let xc = run.column("x_c");
            let vw = run.column("v_weld");
            let xs = run.column("x_s");
            let se = run.column("seam_error");
            let tau_r = run.column("tau_r");
            let tau_s = run.column("tau_s");
            let phid = run.column("phi_dot");
            let phir = run.column("phi_dot_ref");
            println!("== {scenario:?} {variant:?}: {} rows", t.len());
            for ts in (0..76).map(|i| i as f64) {
                let k = (ts / 0.01) as usize;
                if k < t.len() {
                    println!(
                        "t={:5.1} x_c={:8.3}mm vw={:7.3}mm/s x_s={:8.4}mm seam={:8.4}mm phid={:9.5} ref={:9.5} tau_r={:9.5} tau_s={:9.3}",
                        t[k], xc[k] * 1e3, vw[k] * 1e3, xs[k] * 1e3, se[k] * 1e3, phid[k], phir[k], tau_r[k], tau_s[k]
                    );
                }
            }
            let max = |v: &[f64]| v.iter().fold(0f64, |a, b| a.max(b.abs()));
            println!(
                "max|tau_r|={:.4} max|tau_s|={:.3} max|seam|={:.4}mm",
                max(&tau_r),
                max(&tau_s),
                max(&se) * 1e3
            );
        }
    }
    let run = simulate(
        Scenario::Turning,
        Variant::Paper,
        TurnDerivative::BackwardDifference,
        5.0,
        0.01,
    )
    .unwrap();
    println!(
        "backward-difference turning: {} rows, last phi_dot {:?}",
        run.rows.len(),
        run.column("phi_dot").last()
    );
}
