//! Typed errors of the simulation layer.
use thiserror::Error;

/// Everything that can go wrong while loading or stepping a scene.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// MuJoCo refused to compile a scene.
    #[error("MuJoCo could not compile scene '{scene}': {message}")]
    Compile { scene: String, message: String },
    /// An MJCF name the code relies on is missing from the compiled model.
    #[error("scene has no {kind} named '{name}'")]
    MissingName { kind: &'static str, name: String },
    /// An action contained NaN or infinity.
    #[error("action[{index}] is not finite ({value})")]
    NonFiniteAction { index: usize, value: f64 },
    /// An action had the wrong length.
    #[error("action has {got} values, expected {expected}")]
    ActionLength { expected: usize, got: usize },
    /// A snapshot does not fit this model.
    #[error("snapshot field '{field}' has {got} values, model needs {expected}")]
    SnapshotMismatch { field: &'static str, expected: usize, got: usize },
    /// The physics produced non-finite state or MuJoCo flagged instability.
    #[error("physics became unstable at t = {time:.3} s ({reason})")]
    Unstable { time: f64, reason: String },
    /// Writing an exported scene failed.
    #[error("could not write '{path}': {source}")]
    Io { path: String, #[source] source: std::io::Error },
}
