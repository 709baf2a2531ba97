//! Simulation layer: MuJoCo through `mujoco-rs`, our embedded MJCF scenes, the Panda's name handles
//! (resolved once), the joint-torque controller with gravity/bias compensation, and full state snapshots.
//!
//! Quaternions are in MuJoCo order **(w, x, y, z)** everywhere in this workspace.
pub mod assets;
pub mod controller;
pub mod error;
pub mod ik;
pub mod math;
pub mod panda;
pub mod render;
pub mod simulation;
pub mod state;

pub use controller::{ControllerConfig, JointImpedance, TorqueController};
pub use error::SimError;
pub use panda::PandaHandles;
pub use simulation::Simulation;
pub use state::SimState;
