//! Checks faer GEMM against a naive product for the layouts used, with guard padding.
use skillchain_rl::linalg::{gemm, View};
const PAD: usize = 4096;
fn main() {
    let mut bad = 0;
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    for &(m, k, n) in &[(args[0], args[1], args[2])] {
        for at in [false, true] {
            for bt in [false, true] {
                let a: Vec<f32> = (0..m * k + PAD).map(|i| ((i * 7 % 13) as f32) - 6.0).collect();
                let b: Vec<f32> = (0..k * n + PAD).map(|i| ((i * 5 % 11) as f32) - 5.0).collect();
                let mut c = vec![f32::NAN; m * n + PAD];
                let av = if at { View::new(&a, k, m).t() } else { View::new(&a, m, k) };
                let bv = if bt { View::new(&b, n, k).t() } else { View::new(&b, k, n) };
                gemm(&mut c, av, bv);
                let mut err = 0.0f32;
                for i in 0..m { for j in 0..n {
                    let mut s = 0.0f32;
                    for l in 0..k {
                        let x = if at { a[l * m + i] } else { a[i * k + l] };
                        let y = if bt { b[j * k + l] } else { b[l * n + j] };
                        s += x * y;
                    }
                    err = err.max((s - c[i * n + j]).abs());
                }}
                let pad_ok = c[m * n..].iter().all(|x| x.is_nan());
                if err > 1e-2 || !pad_ok { bad += 1; println!("BAD m{m} k{k} n{n} at{at} bt{bt} err {err} pad_ok {pad_ok}"); }
            }
        }
    }
    println!("bad = {bad}");
}
