//! The `granclust` binary: parse arguments, run, map the outcome to an exit code.
fn main() {
    let scale: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(0.1);
    for c in granclust::bench::standard_cases(scale) {
        let r = granclust::bench::run_case(&c).unwrap();
        println!("{}", serde_json::to_string(&r).unwrap());
    }
}
