//! Writes the actor of a training checkpoint as a policy file, e.g. to evaluate a stage whose training was
//! stopped before its bar (`eval` reads `<run>/<stage>/policy.safetensors`).
//! Usage: cargo run --release -p skillchain-pipeline --example export_checkpoint -- <checkpoint-dir> <out.safetensors>
use skillchain_rl::Trainer;
use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (dir, out) = (PathBuf::from(&args[1]), PathBuf::from(&args[2]));
    let trainer = Trainer::load_checkpoint(&dir).expect("readable checkpoint");
    trainer.agent().export_policy(&out).expect("policy written");
    println!("{} episodes, {} env steps -> {}", trainer.episodes(), trainer.env_steps(), out.display());
}
