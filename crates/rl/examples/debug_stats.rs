//! Prints update statistics on random data (debug aid).
use rand::Rng;
use skillchain_rl::{Batch, ReplayBuffer, Sac, SacConfig};
fn main() {
    let cfg = SacConfig { batch: 256, ..SacConfig::default() };
    let mut sac = Sac::new(57, 8, &cfg, 0).unwrap();
    let mut rng = skillchain_rl::rng::stream(0, skillchain_rl::rng::Stream::Sample);
    let mut buf = ReplayBuffer::new(57, 8, 10000);
    for _ in 0..10000 {
        let o: Vec<f32> = (0..57).map(|_| rng.gen_range(-1.0..1.0)).collect();
        let a: Vec<f32> = (0..8).map(|_| rng.gen_range(-1.0..1.0)).collect();
        buf.push(&o, &a, rng.gen_range(-1.0..0.0), &o, false);
    }
    let mut b = Batch::new(256, 57, 8);
    for i in 0..300 {
        buf.sample_into(&mut rng, &mut b);
        let s = sac.update(&b).unwrap();
        if i % 50 == 0 { println!("{i} {s:?}"); }
    }
}
