//! `cargo run --release -p skillchain-rl --example bench_sac -- [hidden] [updates] [parallel 0|1]`
//! prints one JSON line of [`skillchain_rl::SacBench`] (obs 57, act 8, batch 256).
use skillchain_rl::{bench_sac_config, SacConfig};

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("integer argument")).collect();
    let hidden = args.first().copied().unwrap_or(256);
    let updates = args.get(1).copied().unwrap_or(300);
    let parallel_critics = args.get(2).copied().unwrap_or(0) == 1;
    let cfg = SacConfig { hidden: vec![hidden, hidden], batch: 256, buffer_size: 10_000, parallel_critics, ..SacConfig::default() };
    let r = bench_sac_config(&cfg, 57, 8, updates, 0).expect("valid benchmark config");
    println!("{}", serde_json::to_string(&r).expect("serialisable"));
}
