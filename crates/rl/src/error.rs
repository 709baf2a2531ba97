//! Typed errors of the learning layer.

use std::path::PathBuf;

/// An invalid [`crate::SacConfig`] field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// `hidden` has no layers.
    #[error("config field `hidden` must list at least one layer width")]
    EmptyHidden,
    /// A hidden layer has width 0.
    #[error("config field `hidden[{index}]` must be > 0")]
    ZeroHiddenWidth {
        /// Position of the zero width.
        index: usize,
    },
    /// A count that must be positive is 0.
    #[error("config field `{field}` must be > 0")]
    Zero {
        /// Name of the field.
        field: &'static str,
    },
    /// A numeric field lies outside its valid range.
    #[error("config field `{field}` = {value} is out of range, expected {expected}")]
    OutOfRange {
        /// Name of the field.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Description of the valid range.
        expected: &'static str,
    },
    /// The replay buffer cannot hold one batch.
    #[error("config field `buffer_size` = {buffer_size} is smaller than `batch` = {batch}")]
    BufferSmallerThanBatch {
        /// Configured capacity.
        buffer_size: usize,
        /// Configured batch size.
        batch: usize,
    },
}

/// Errors building or using a [`crate::Sac`] agent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SacError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// An observation or action dimension is 0.
    #[error("dimension `{name}` must be > 0")]
    ZeroDim {
        /// `obs_dim` or `act_dim`.
        name: &'static str,
    },
    /// A batch does not match the agent's dimensions or batch size.
    #[error("batch shape mismatch: {what} expected {expected}, got {got}")]
    BatchShape {
        /// Which quantity mismatched.
        what: &'static str,
        /// Expected value.
        expected: usize,
        /// Actual value.
        got: usize,
    },
    /// A warm-start policy's architecture differs from the agent's.
    #[error("warm-start policy {what} is {found}, the agent's is {expected}")]
    WarmStartMismatch {
        /// Which property mismatched (`obs_dim`, `act_dim`, `hidden`, `log_std bounds`).
        what: &'static str,
        /// The policy's value.
        found: String,
        /// The agent's value.
        expected: String,
    },
}

/// Errors of the training loop, generic over the environment's error.
#[derive(Debug, thiserror::Error)]
pub enum TrainError<E: std::error::Error + 'static> {
    /// The environment failed.
    #[error("environment error: {0}")]
    Env(#[source] E),
    /// The agent could not be built.
    #[error(transparent)]
    Sac(#[from] SacError),
    /// The environment returned a vector of the wrong length.
    #[error("environment returned {what} of length {got}, expected {expected}")]
    EnvShape {
        /// `observation` or similar.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
}

/// "checkpoint" for a checkpoint file, "policy" for any other weights file.
fn file_kind(path: &std::path::Path) -> &'static str {
    if path.file_name().is_some_and(|n| n == crate::checkpoint::CHECKPOINT_FILE) { "checkpoint" } else { "policy" }
}

/// Errors saving or loading checkpoints and policies.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// A file-system operation failed.
    #[error("i/o error on {path}: {source}")]
    Io {
        /// File involved.
        path: PathBuf,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a valid checkpoint (truncated, bad header, bad metadata).
    #[error("corrupt {} {path}: {reason}", file_kind(path))]
    Corrupt {
        /// File involved.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A tensor holds NaN or an infinity (a damaged file; training never writes one).
    #[error("tensor `{name}` holds a non-finite value (NaN or infinity): the file is damaged")]
    NonFinite {
        /// Tensor name.
        name: String,
    },
    /// A required tensor is absent.
    #[error("the file lacks tensor `{name}`")]
    MissingTensor {
        /// Tensor name.
        name: String,
    },
    /// A tensor has the wrong shape (or element type, reported as shape of bytes).
    #[error("tensor `{name}` has shape {got:?}, expected {expected:?}")]
    ShapeMismatch {
        /// Tensor name.
        name: String,
        /// Expected shape.
        expected: Vec<usize>,
        /// Found shape.
        got: Vec<usize>,
    },
    /// A tensor has the wrong element type.
    #[error("tensor `{name}` has dtype {got}, expected {expected}")]
    DtypeMismatch {
        /// Tensor name.
        name: String,
        /// Expected dtype.
        expected: String,
        /// Found dtype.
        got: String,
    },
    /// The checkpoint was written by an incompatible format version.
    #[error("file format version {found} is not supported (expected {expected})")]
    Version {
        /// Version in the file.
        found: u32,
        /// Version this code reads.
        expected: u32,
    },
    /// A full checkpoint can only be taken between episodes.
    #[error("checkpoints must be taken at an episode boundary (an episode is in progress)")]
    MidEpisode,
    /// The checkpoint does not fit the environment it is resumed with.
    #[error("checkpoint {what} = {found} does not match the environment's {expected}")]
    EnvMismatch {
        /// `obs_dim` or `act_dim`.
        what: &'static str,
        /// Value in the checkpoint.
        found: usize,
        /// Value of the environment.
        expected: usize,
    },
    /// The stored configuration is invalid.
    #[error(transparent)]
    Sac(#[from] SacError),
}
