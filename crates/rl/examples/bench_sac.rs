//! `cargo run --release -p skillchain-rl --example bench_sac -- [hidden] [updates]`
fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("integer argument")).collect();
    let hidden = args.first().copied().unwrap_or(256);
    let updates = args.get(1).copied().unwrap_or(300);
    let r = skillchain_rl::bench_sac(hidden, 256, 57, 8, updates, 0).expect("valid benchmark config");
    println!("{}", serde_json::to_string(&r).expect("serialisable"));
}
