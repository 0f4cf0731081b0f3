//! Prints the §4 claims table: `cargo run --release --example paper_summary`.
fn main() {
    println!("| claim | paper | ours, paper controller | ours, tuned controller | unit |");
    println!("|---|---|---|---|---|");
    for r in latticeweld_core::paper::claims().expect("simulations run") {
        println!(
            "| {} | {} | {:.4} | {:.4} | {} |",
            r.claim, r.paper_value, r.ours_paper, r.ours_tuned, r.unit
        );
    }
}
