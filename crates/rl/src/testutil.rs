//! Shared helpers for unit tests: central finite differences.

/// Step of the central differences (f32 parameters, losses of order 1). Small enough not to cross
/// ReLU kinks of the tiny test networks, large enough that f32 rounding stays below [`FD_ATOL`].
pub const FD_STEP: f32 = 2.5e-4;
/// Relative tolerance of gradient checks.
pub const FD_RTOL: f32 = 2e-2;
/// Absolute tolerance of gradient checks.
pub const FD_ATOL: f32 = 1e-3;

/// Checks `analytic[i]` against (L(θᵢ + h) − L(θᵢ − h)) / 2h for every i, where
/// `loss_with(i, delta)` must return the loss with parameter i shifted by `delta` (and restore it).
/// Panics naming the first mismatching index. Returns the number of non-negligible gradients seen.
pub fn check_gradient(name: &str, analytic: &[f32], mut loss_with: impl FnMut(usize, f32) -> f32) -> usize {
    let mut significant = 0;
    for (i, &a) in analytic.iter().enumerate() {
        let up = f64::from(loss_with(i, FD_STEP));
        let down = f64::from(loss_with(i, -FD_STEP));
        let numeric = ((up - down) / (2.0 * f64::from(FD_STEP))) as f32;
        let tol = FD_ATOL + FD_RTOL * a.abs().max(numeric.abs());
        assert!((a - numeric).abs() <= tol, "{name}[{i}]: analytic {a} vs finite difference {numeric}");
        if a.abs() > 10.0 * FD_ATOL {
            significant += 1;
        }
    }
    significant
}
