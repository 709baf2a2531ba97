//! The four tasks. Each has one module that owns its scene (handles resolved by name), placement and
//! reset, how its quantities are read, its observation layout (Table 1), its off-table rule, grasp point,
//! placed object and default chain: `door`, `stack`, `nut` (square and round). This file only registers
//! them: [`TaskKind`] names a task and dispatches to its [`TaskSpec`], [`ObjectHandles`] to its
//! [`TaskScene`], and [`Objects`] (the object quantities the rewards read) to its module's functions.
//!
//! Adding a task: write its module (a `TaskSpec` constant, handles implementing `TaskScene`, the
//! `observe`, `grasp_point` and `placed_object` functions, its default chain), add its MJCF scene under
//! `assets/mjcf/`, and register it here (a `TaskKind` variant, its spec, an `ObjectHandles` variant), with its
//! object quantities as an `Objects` variant in `quantities`.
pub mod door;
pub mod nut;
pub mod scene;
pub mod stack;

pub use door::DoorHandles;
pub use nut::{NutHandles, NutShape};
pub use scene::{FreeBody, TableTop};
pub use stack::StackHandles;

use crate::chains::StageConfig;
use crate::config::{EnvConfig, NutPlacement};
use crate::observation::ObsLayout;
use crate::quantities::{EndEffector, Objects, Pose, Quantities, SceneFacts};
use mujoco_rs::prelude::MjModel;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use skillchain_sim::assets::MjcfFile;
use skillchain_sim::{SimError, Simulation};
use std::borrow::Cow;
use std::fmt;
use std::str::FromStr;

/// A manipulation task of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TaskKind {
    Door,
    Stack,
    NutSquare,
    NutRound,
}

/// A task's static facts, one constant in its module.
#[derive(Debug, Clone, Copy)]
pub struct TaskSpec {
    /// The name used on the CLI, in files and logs.
    pub name: &'static str,
    /// The key of its chain in a config file (`[[chains.<key>]]`).
    pub config_key: &'static str,
    /// The embedded MJCF scene: (file name, contents).
    pub scene: MjcfFile,
    /// The observation's fields (name, length) in order (Table 1).
    pub obs_fields: &'static [(&'static str, usize)],
    /// Resolves the scene's object names in a compiled model.
    pub resolve: fn(&MjModel) -> Result<ObjectHandles, SimError>,
    /// The paper's chain with its weights, targets, thresholds and budgets.
    pub default_chain: fn() -> Vec<StageConfig>,
}

/// Error for an unknown task name; lists the valid ones.
#[derive(Debug, thiserror::Error)]
#[error("unknown task '{0}' (valid: door, stack, nut-square, nut-round)")]
pub struct UnknownTask(pub String);

impl TaskKind {
    /// Every task, in the paper's order.
    pub const ALL: [TaskKind; 4] = [TaskKind::Door, TaskKind::Stack, TaskKind::NutSquare, TaskKind::NutRound];

    /// The task's static facts.
    pub const fn spec(self) -> &'static TaskSpec {
        match self {
            TaskKind::Door => &door::SPEC,
            TaskKind::Stack => &stack::SPEC,
            TaskKind::NutSquare => &nut::SQUARE,
            TaskKind::NutRound => &nut::ROUND,
        }
    }

    /// The name used on the CLI, in files and logs.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The embedded MJCF scene's file name.
    pub fn scene_file(self) -> &'static str {
        self.spec().scene.0
    }

    /// The layout of the task's observation (Table 1).
    pub fn obs_layout(self) -> ObsLayout {
        ObsLayout { fields: self.spec().obs_fields }
    }

    /// Observation size of Table 1: 46 (door), 51 (stack), 57 (nut assembly).
    pub fn obs_dim(self) -> usize {
        self.obs_layout().dim()
    }

    /// The paper's chain of this task.
    pub fn default_chain(self) -> Vec<StageConfig> {
        (self.spec().default_chain)()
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

/// The MJCF files the scenes are compiled from: the shared pegs and every task's scene (each `<include>`s
/// the robot files of the sim crate). `pegs.xml` holds the nut's material as its defaults; [`scene_files`]
/// writes the configured one in.
pub const TASK_FILES: &[MjcfFile] = &[
    ("pegs.xml", include_str!("../../../../assets/mjcf/pegs.xml")),
    door::SPEC.scene,
    stack::SPEC.scene,
    nut::SQUARE.scene,
    nut::ROUND.scene,
];

/// The nut class's material attributes exactly as `pegs.xml` writes them (the defaults of `env.nut`).
const NUT_MATERIAL: &str = r#"density="300" friction="0.95 0.02 0.0001""#;

/// [`TASK_FILES`] with the nut's `density` and `friction` from `nut` in `pegs.xml`'s nut class. With the
/// default material the files are the embedded ones, byte for byte.
pub fn scene_files(nut: &NutPlacement) -> Vec<(&'static str, Cow<'static, str>)> {
    let [slide, torsion, roll] = nut.friction;
    let material = format!(r#"density="{}" friction="{slide} {torsion} {roll}""#, nut.density);
    TASK_FILES
        .iter()
        .map(|&(name, text)| match name {
            "pegs.xml" if material != NUT_MATERIAL => (name, Cow::Owned(text.replacen(NUT_MATERIAL, &material, 1))),
            _ => (name, Cow::Borrowed(text)),
        })
        .collect()
}

/// Runs `f` on [`scene_files`] as borrowed (name, contents) pairs, the form the sim crate compiles.
pub fn with_scene_files<R>(nut: &NutPlacement, f: impl FnOnce(&[(&str, &str)]) -> R) -> R {
    let files = scene_files(nut);
    let pairs: Vec<(&str, &str)> = files.iter().map(|(name, text)| (*name, text.as_ref())).collect();
    f(&pairs)
}

/// What a task's scene does with its handles: reset, read, and the rules that depend on its objects.
pub trait TaskScene {
    /// The arm's nominal start pose, rad (`env.init_qpos` unless the task has its own).
    fn home_qpos(&self, config: &EnvConfig) -> [f64; 7] {
        config.init_qpos
    }
    /// Places the objects for a new episode from the seeded `rng`.
    fn place(&self, sim: &mut Simulation, config: &EnvConfig, rng: &mut ChaCha8Rng);
    /// The object quantities of the current state, and whether both finger pads touch the graspable
    /// object (lever, cube A, nut).
    fn read(&self, sim: &Simulation) -> (Objects, bool);
    /// The static facts rewards measure heights against.
    fn scene_facts(&self) -> SceneFacts;
    /// True when a loose object has left the table (below its top by more than `slack`, m).
    fn off_table(&self, sim: &Simulation, slack: f64) -> bool;
    /// The table height and the (placed, base) half heights a put's placed check measures against.
    fn put_reference(&self, config: &EnvConfig) -> (f64, (f64, f64));
}

/// The handles of whichever task the scene is.
#[derive(Debug, Clone)]
pub enum ObjectHandles {
    Door(DoorHandles),
    Stack(StackHandles),
    Nut(NutHandles),
}

impl ObjectHandles {
    /// Resolves the object names of `task` in `model`.
    ///
    /// # Errors
    /// [`SimError::MissingName`] for the first absent name.
    pub fn resolve(task: TaskKind, model: &MjModel) -> Result<Self, SimError> {
        (task.spec().resolve)(model)
    }

    /// All quantities of the current state: the end effector's and the objects'.
    pub fn read_quantities(&self, sim: &Simulation, ee: EndEffector, actuator_force_abs_sum: f64) -> Quantities {
        let scene = self.scene();
        let (objects, grasping) = scene.read(sim);
        Quantities { ee, objects, scene: scene.scene_facts(), grasping, actuator_force_abs_sum }
    }

    /// The task scene behind the handles.
    pub fn scene(&self) -> &dyn TaskScene {
        match self {
            ObjectHandles::Door(h) => h,
            ObjectHandles::Stack(h) => h,
            ObjectHandles::Nut(h) => h,
        }
    }
}

impl Objects {
    /// Appends the object part of the observation (Table 1) of `q`, positional differences times
    /// `config.difference_scale`, the nut's quaternion modulo `config.nut_quaternion_symmetry`.
    pub(crate) fn observe(q: &Quantities, config: &EnvConfig, out: &mut Vec<f32>) {
        let scale = config.difference_scale;
        match &q.objects {
            Objects::Door { .. } => door::observe(q, scale, out),
            Objects::Stack { .. } => stack::observe(q, scale, out),
            Objects::Nut { .. } => nut::observe(q, scale, config.nut_quaternion_symmetry, out),
        }
    }

    /// Where a grasp closes: the door handle, cube A's centre, the nut handle.
    pub fn grasp_point(&self) -> [f64; 3] {
        match self {
            Objects::Door { .. } => door::grasp_point(self),
            Objects::Stack { .. } => stack::grasp_point(self),
            Objects::Nut { .. } => nut::grasp_point(self),
        }
    }

    /// The object a put places (cube A, the nut) and where it goes (cube B's centre, the peg's); `None` for
    /// the door.
    pub fn placed_object(&self) -> Option<(Pose, [f64; 3])> {
        match self {
            Objects::Door { .. } => None,
            Objects::Stack { .. } => Some(stack::placed_object(self)),
            Objects::Nut { .. } => Some(nut::placed_object(self)),
        }
    }
}
