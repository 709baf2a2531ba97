//! The four tasks and their static facts.
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A manipulation task of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TaskKind {
    Door,
    Stack,
    NutSquare,
    NutRound,
}

/// Error for an unknown task name; lists the valid ones.
#[derive(Debug, thiserror::Error)]
#[error("unknown task '{0}' (valid: door, stack, nut-square, nut-round)")]
pub struct UnknownTask(pub String);

impl TaskKind {
    /// Every task, in the paper's order.
    pub const ALL: [TaskKind; 4] = [TaskKind::Door, TaskKind::Stack, TaskKind::NutSquare, TaskKind::NutRound];

    /// The name used on the CLI, in files and logs.
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::Door => "door",
            TaskKind::Stack => "stack",
            TaskKind::NutSquare => "nut-square",
            TaskKind::NutRound => "nut-round",
        }
    }

    /// The embedded MJCF scene.
    pub fn scene_file(self) -> &'static str {
        match self {
            TaskKind::Door => "door.xml",
            TaskKind::Stack => "stack.xml",
            TaskKind::NutSquare => "nut_square.xml",
            TaskKind::NutRound => "nut_round.xml",
        }
    }

    /// Observation size of Table 1: 46 (door), 51 (stack), 57 (nut assembly).
    pub fn obs_dim(self) -> usize {
        crate::observation::layout(self).dim()
    }

    /// True for the two nut-assembly tasks.
    pub fn is_nut(self) -> bool {
        matches!(self, TaskKind::NutSquare | TaskKind::NutRound)
    }
}

impl fmt::Display for TaskKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TaskKind {
    type Err = UnknownTask;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TaskKind::ALL.into_iter().find(|t| t.name() == s).ok_or_else(|| UnknownTask(s.to_string()))
    }
}
