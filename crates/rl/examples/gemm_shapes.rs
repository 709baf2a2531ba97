//! Micro-benchmark of the GEMM shapes one SAC update uses.
use skillchain_rl::linalg::{gemm, View};
use std::time::Instant;
fn bench(name: &str, m: usize, k: usize, n: usize, at: bool, bt: bool) {
    let a = vec![0.5f32; m * k];
    let b = vec![0.25f32; k * n];
    let mut c = vec![0.0f32; m * n];
    let mut best = f64::INFINITY;
    for _ in 0..200 {
        let t = Instant::now();
        let av = if at { View::new(&a, k, m).t() } else { View::new(&a, m, k) };
        let bv = if bt { View::new(&b, n, k).t() } else { View::new(&b, k, n) };
        gemm(&mut c, av, bv);
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("{name:30} m{m} k{k} n{n} at{at} bt{bt}: {:.1} GFLOP/s  {:.1} us", 2.0 * (m * k * n) as f64 / best / 1e9, best * 1e6);
}
fn main() {
    for &(m, k, n, at, bt, name) in &[
        (256, 57, 256, false, false, "fwd l0 actor"),
        (256, 65, 256, false, false, "fwd l0 critic"),
        (256, 256, 256, false, false, "fwd l1"),
        (256, 256, 16, false, false, "fwd l2 actor"),
        (256, 256, 1, false, false, "fwd l2 critic"),
        (57, 256, 256, true, false, "dW l0 actor"),
        (65, 256, 256, true, false, "dW l0 critic"),
        (256, 256, 256, true, false, "dW l1"),
        (256, 256, 16, true, false, "dW l2 actor"),
        (256, 256, 1, true, false, "dW l2 critic"),
        (256, 16, 256, false, true, "dX l2 actor"),
        (256, 1, 256, false, true, "dX l2 critic"),
        (256, 256, 256, false, true, "dX l1"),
        (256, 256, 8, false, true, "dX l0 act cols"),
    ] {
        bench(name, m, k, n, at, bt);
    }
}
