//! Thin row-major wrapper over faer's GEMM (sequential, or on `bench sac --gemm-threads` threads).
//!
//! All matrices in this crate are row-major `rows × cols` slices; transposes are free stride views.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// A read-only row-major matrix view.
#[derive(Clone, Copy)]
pub struct View<'a> {
    mat: MatRef<'a, f32>,
}

impl<'a> View<'a> {
    /// Views `data` as a `rows × cols` row-major matrix (row stride `cols`).
    pub fn new(data: &'a [f32], rows: usize, cols: usize) -> Self {
        View { mat: MatRef::from_row_major_slice(&data[..rows * cols], rows, cols) }
    }

    /// Views rows `[row0, row0 + rows)` of a row-major matrix with `cols` columns.
    pub fn rows(data: &'a [f32], cols: usize, row0: usize, rows: usize) -> Self {
        View::new(&data[row0 * cols..(row0 + rows) * cols], rows, cols)
    }

    /// The transposed view (no copy).
    pub fn t(self) -> Self {
        View { mat: self.mat.transpose() }
    }
}

thread_local! {
    /// Threads of the GEMMs called from this thread (1 = faer's sequential kernel; see [`set_gemm_threads`]).
    static GEMM_THREADS: std::cell::Cell<usize> = const { std::cell::Cell::new(1) };
}

/// Sets the threads that the GEMMs called from the current thread use (`bench sac --gemm-threads`). faer splits a
/// product into the same disjoint output blocks for a given thread count, so a fixed count gives the same
/// bits on every run (but not the bits of another count).
pub fn set_gemm_threads(n: usize) {
    GEMM_THREADS.with(|t| t.set(n.max(1)));
}

fn gemm_par() -> Par {
    match GEMM_THREADS.with(std::cell::Cell::get) {
        1 => Par::Seq,
        n => Par::rayon(n),
    }
}

/// `dst (rows × cols, row stride ld) ← a · b` (or `+=` when `accumulate`).
pub fn gemm_into(dst: &mut [f32], ld: usize, a: View<'_>, b: View<'_>, accumulate: bool) {
    let (rows, cols) = (a.mat.nrows(), b.mat.ncols());
    let len = if rows == 0 { 0 } else { (rows - 1) * ld + cols };
    // faer 0.22.6's `from_row_major_slice_with_stride_mut` builds a column-major view (upstream bug),
    // so build the transposed column-major view explicitly.
    let dst = MatMut::from_column_major_slice_with_stride_mut(&mut dst[..len], cols, rows, ld).transpose_mut();
    let accum = if accumulate { Accum::Add } else { Accum::Replace };
    matmul(dst, accum, a.mat, b.mat, 1.0f32, gemm_par());
    clear_upper_simd_state();
}

/// Clears the upper halves of the AVX registers after faer's AVX-512 kernels, so that the crate's
/// SSE-compiled element-wise code (and libm) does not pay the SSE/AVX transition penalty.
#[inline]
fn clear_upper_simd_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: `vzeroupper` only requires AVX, which was just detected at runtime.
        unsafe { avx_zeroupper() }
    }
}

/// Executes `vzeroupper`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn avx_zeroupper() {
    std::arch::x86_64::_mm256_zeroupper();
}

/// `dst (rows × cols, contiguous) ← a · b`.
pub fn gemm(dst: &mut [f32], a: View<'_>, b: View<'_>) {
    let cols = b.mat.ncols();
    gemm_into(dst, cols, a, b, false);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Naive reference product with explicit index maps.
    fn naive(m: usize, k: usize, n: usize, a: impl Fn(usize, usize) -> f32, b: impl Fn(usize, usize) -> f32) -> Vec<f32> {
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|l| a(i, l) * b(l, j)).sum();
            }
        }
        c
    }

    #[test]
    fn gemm_matches_naive_for_all_transposes_and_strided_destination() {
        let shapes = [(3, 4, 5), (57, 16, 8), (1, 7, 3), (9, 1, 9), (33, 65, 2)];
        for (m, k, n) in shapes {
            let a: Vec<f32> = (0..m * k).map(|i| ((i * 7 % 13) as f32) - 6.0).collect();
            let b: Vec<f32> = (0..k * n).map(|i| ((i * 5 % 11) as f32) - 5.0).collect();
            for (at, bt) in [(false, false), (true, false), (false, true), (true, true)] {
                let av = if at { View::new(&a, k, m).t() } else { View::new(&a, m, k) };
                let bv = if bt { View::new(&b, n, k).t() } else { View::new(&b, k, n) };
                let fa = |i: usize, l: usize| if at { a[l * m + i] } else { a[i * k + l] };
                let fb = |l: usize, j: usize| if bt { b[j * k + l] } else { b[l * n + j] };
                let want = naive(m, k, n, fa, fb);
                let ld = n + 3;
                let mut dst = vec![f32::NAN; m * ld];
                gemm_into(&mut dst, ld, av, bv, false);
                for i in 0..m {
                    assert_eq!(&dst[i * ld..i * ld + n], &want[i * n..(i + 1) * n], "m{m} k{k} n{n} at{at} bt{bt} row {i}");
                    assert!(dst[i * ld + n..(i + 1) * ld].iter().all(|x| x.is_nan()), "wrote outside row {i}");
                }
                gemm_into(&mut dst, ld, av, bv, true);
                assert_eq!(dst[0], 2.0 * want[0], "accumulate");
            }
        }
    }
}
