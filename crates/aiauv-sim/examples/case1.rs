//! Runs the paper's case 1 and prints its summary.
fn main() {
    let out = aiauv_sim::run(&aiauv_sim::Scenario::paper_case1()).unwrap();
    println!("{:#?}", out.summary);
    if let Some(f) = out.failure {
        println!("FAILED: {f}");
    }
}
