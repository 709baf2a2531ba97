//! Joint-torque controller of the paper's action space (Eq. 7-8): a in [-1, 1]^8 -> seven joint torques
//! scaled per joint, plus full bias compensation (gravity + Coriolis, MuJoCo's `qfrc_bias`) recomputed every
//! substep, plus one gripper command (+ closes, - opens).
use crate::panda::{PandaHandles, ARM_DOF};
use serde::{Deserialize, Serialize};

/// Controller parameters. Defaults are skillchain's choice (see docs/simulation.md): each scale equals the
/// joint's damping in N.m.s/rad times 1 rad/s, so a full action drives a joint at about 1 rad/s after a
/// ~0.1 s transient: the arm crosses the workspace (about 0.6 m) in about two seconds, and |a| = 0.05 still
/// moves it at a controllable 2-3 mm per control step. robosuite's +-0.1 N.m cannot overcome friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// Torque (N.m) applied for action +1 on each arm joint, on top of bias compensation
    /// (default 10, 10, 8, 8, 2, 2, 1).
    pub torque_scale: [f64; ARM_DOF],
    /// Add `qfrc_bias` (gravity and Coriolis) to the commanded torque every substep (default true).
    pub bias_compensation: bool,
    /// Finger-opening change (m per finger) per control step for gripper action +-1; the target opening is
    /// integrated and clipped to [0, max_finger_opening] (default 0.008: open to closed in 5 steps).
    pub gripper_rate: f64,
    /// Largest opening per finger in m (default 0.04, the Panda hand's stroke).
    pub max_finger_opening: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            torque_scale: [10.0, 10.0, 8.0, 8.0, 2.0, 2.0, 1.0],
            bias_compensation: true,
            gripper_rate: 0.008,
            max_finger_opening: 0.04,
        }
    }
}

/// Joint-space impedance that replaces an action's torques for one control step and is evaluated at every
/// substep (scripted phases only: a PD latched once per 50 ms control step rings on the light wrist
/// joints). Torque = kp (target - q) - kd qd, plus bias compensation, clipped to the torque limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointImpedance {
    pub target: [f64; ARM_DOF],
    /// Stiffness, N.m/rad.
    pub kp: f64,
    /// Damping, N.m.s/rad.
    pub kd: f64,
}

/// Applies one action's torques and gripper command. Holds the gripper target (part of the state snapshot).
#[derive(Debug, Clone)]
pub struct TorqueController {
    config: ControllerConfig,
    torque: [f64; ARM_DOF],
    impedance: Option<JointImpedance>,
    /// Current finger-opening target in m.
    pub gripper_target: f64,
}

impl TorqueController {
    /// A controller holding the gripper fully open.
    pub fn new(config: ControllerConfig) -> Self {
        let gripper_target = config.max_finger_opening;
        Self { config, torque: [0.0; ARM_DOF], impedance: None, gripper_target }
    }

    /// The parameters in use.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Latches a (clipped, finite) action for the coming substeps: arm torques and the gripper target.
    pub fn set_action(&mut self, action: &[f64; ARM_DOF + 1]) {
        for ((torque, scale), a) in self.torque.iter_mut().zip(&self.config.torque_scale).zip(action) {
            *torque = scale * a;
        }
        self.impedance = None;
        self.move_gripper(action[ARM_DOF]);
    }

    /// Latches a joint impedance for the coming substeps instead of action torques, and a gripper action.
    pub fn set_impedance(&mut self, impedance: JointImpedance, gripper_action: f64) {
        self.impedance = Some(impedance);
        self.move_gripper(gripper_action);
    }

    fn move_gripper(&mut self, action: f64) {
        let target = self.gripper_target - self.config.gripper_rate * action;
        self.gripper_target = target.clamp(0.0, self.config.max_finger_opening);
    }

    /// The controls of one substep, after `mj_step1` has computed `qfrc_bias` (`qpos`, `qvel`: the state's):
    /// seven arm torques (clipped to the torque limits) then the two finger targets, in the order of the
    /// handles' actuator ids.
    pub fn substep_ctrl(&self, handles: &PandaHandles, qfrc_bias: &[f64], qpos: &[f64], qvel: &[f64]) -> [f64; ARM_DOF + 2] {
        let mut out = [self.gripper_target; ARM_DOF + 2];
        for i in 0..ARM_DOF {
            let bias = if self.config.bias_compensation { qfrc_bias[handles.arm_dof[i]] } else { 0.0 };
            let torque = match &self.impedance {
                Some(imp) => imp.kp * (imp.target[i] - qpos[handles.arm_qpos[i]]) - imp.kd * qvel[handles.arm_dof[i]],
                None => self.torque[i],
            };
            let [lo, hi] = handles.arm_ctrlrange[i];
            out[i] = (torque + bias).clamp(lo, hi);
        }
        out
    }
}
