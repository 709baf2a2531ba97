//! Full simulation snapshots: everything needed to continue a trajectory bit-identically.
use serde::{Deserialize, Serialize};

/// A complete copy of the integration state: qpos, qvel, act, ctrl, time, the solver warm start, the mocap
/// poses (object placements) and the controller's gripper target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimState {
    pub time: f64,
    pub qpos: Vec<f64>,
    pub qvel: Vec<f64>,
    pub act: Vec<f64>,
    pub ctrl: Vec<f64>,
    pub qacc_warmstart: Vec<f64>,
    pub mocap_pos: Vec<[f64; 3]>,
    pub mocap_quat: Vec<[f64; 4]>,
    pub gripper_target: f64,
}
