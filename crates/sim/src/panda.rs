//! Name handles of our Panda model, resolved once at construction (never inside `step`).
use crate::error::SimError;
use mujoco_rs::prelude::*;

/// Arm joint names in chain order.
pub const ARM_JOINTS: [&str; 7] = ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7"];
/// Arm torque motor names, same order as [`ARM_JOINTS`].
pub const ARM_ACTUATORS: [&str; 7] = ["torque1", "torque2", "torque3", "torque4", "torque5", "torque6", "torque7"];
/// Finger slide joints (both open toward positive q).
pub const FINGER_JOINTS: [&str; 2] = ["finger_left", "finger_right"];
/// Finger position servos.
pub const FINGER_ACTUATORS: [&str; 2] = ["finger_left_servo", "finger_right_servo"];
/// The tool centre point between the finger pads.
pub const GRIP_SITE: &str = "grip_site";
/// Friction pads used for grasp detection.
pub const PAD_GEOMS: [&str; 2] = ["left_pad", "right_pad"];

/// Number of arm joints.
pub const ARM_DOF: usize = 7;

/// Resolved indices into MuJoCo arrays for the robot.
#[derive(Debug, Clone)]
pub struct PandaHandles {
    /// qpos address of each arm joint.
    pub arm_qpos: [usize; ARM_DOF],
    /// dof (qvel) address of each arm joint.
    pub arm_dof: [usize; ARM_DOF],
    /// Actuator id of each arm motor.
    pub arm_actuator: [usize; ARM_DOF],
    /// Lower/upper joint limit of each arm joint.
    pub arm_range: [[f64; 2]; ARM_DOF],
    /// Actuator ctrlrange of each arm motor (the torque limit).
    pub arm_ctrlrange: [[f64; 2]; ARM_DOF],
    /// qpos address of each finger joint.
    pub finger_qpos: [usize; 2],
    /// dof address of each finger joint.
    pub finger_dof: [usize; 2],
    /// Actuator id of each finger servo.
    pub finger_actuator: [usize; 2],
    /// Site id of the grip site (end effector).
    pub grip_site: usize,
    /// Geom ids of the two finger pads.
    pub pads: [usize; 2],
}

/// Looks up an object id by name, with a typed error naming what is missing.
pub fn lookup(model: &MjModel, kind: MjtObjBase, kind_name: &'static str, name: &str) -> Result<usize, SimError> {
    model.name_to_id(kind, name).ok_or_else(|| SimError::MissingName { kind: kind_name, name: name.to_string() })
}

/// qpos and dof address of a named joint.
pub fn joint_addresses(model: &MjModel, name: &str) -> Result<(usize, usize), SimError> {
    let id = lookup(model, MjtObjBase::mjOBJ_JOINT, "joint", name)?;
    Ok((model.jnt_qposadr()[id] as usize, model.jnt_dofadr()[id] as usize))
}

impl PandaHandles {
    /// Resolves every robot name in `model`.
    ///
    /// # Errors
    /// [`SimError::MissingName`] naming the first joint, actuator, site or geom that is absent.
    pub fn resolve(model: &MjModel) -> Result<Self, SimError> {
        let mut arm_qpos = [0; ARM_DOF];
        let mut arm_dof = [0; ARM_DOF];
        let mut arm_actuator = [0; ARM_DOF];
        let mut arm_range = [[0.0; 2]; ARM_DOF];
        let mut arm_ctrlrange = [[0.0; 2]; ARM_DOF];
        for i in 0..ARM_DOF {
            let jid = lookup(model, MjtObjBase::mjOBJ_JOINT, "joint", ARM_JOINTS[i])?;
            (arm_qpos[i], arm_dof[i]) = joint_addresses(model, ARM_JOINTS[i])?;
            arm_range[i] = model.jnt_range()[jid];
            arm_actuator[i] = lookup(model, MjtObjBase::mjOBJ_ACTUATOR, "actuator", ARM_ACTUATORS[i])?;
            arm_ctrlrange[i] = model.actuator_ctrlrange()[arm_actuator[i]];
        }
        let mut finger_qpos = [0; 2];
        let mut finger_dof = [0; 2];
        let mut finger_actuator = [0; 2];
        let mut pads = [0; 2];
        for i in 0..2 {
            (finger_qpos[i], finger_dof[i]) = joint_addresses(model, FINGER_JOINTS[i])?;
            finger_actuator[i] = lookup(model, MjtObjBase::mjOBJ_ACTUATOR, "actuator", FINGER_ACTUATORS[i])?;
            pads[i] = lookup(model, MjtObjBase::mjOBJ_GEOM, "geom", PAD_GEOMS[i])?;
        }
        let grip_site = lookup(model, MjtObjBase::mjOBJ_SITE, "site", GRIP_SITE)?;
        Ok(Self {
            arm_qpos, arm_dof, arm_actuator, arm_range, arm_ctrlrange,
            finger_qpos, finger_dof, finger_actuator, grip_site, pads,
        })
    }
}
