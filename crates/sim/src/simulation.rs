//! One MuJoCo scene with the Panda and its torque controller: step at control rate, query task quantities,
//! snapshot and restore.
use crate::assets::compile_scene;
use crate::controller::{ControllerConfig, JointImpedance, TorqueController};
use crate::error::SimError;
use crate::panda::{lookup, PandaHandles, ARM_DOF};
use crate::state::SimState;
use mujoco_rs::prelude::*;

/// Length of the action vector: seven joint torques and one gripper command (paper Eq. 7).
pub const ACTION_DIM: usize = ARM_DOF + 1;

/// A compiled scene, its data, the robot handles and the controller.
pub struct Simulation {
    data: MjData<Box<MjModel>>,
    handles: PandaHandles,
    controller: TorqueController,
    substeps: usize,
    warnings_seen: i32,
    /// When set, the controls of every substep are appended here (benchmarks replay them exactly).
    ctrl_trace: Option<Vec<f64>>,
}

impl Simulation {
    /// Compiles an embedded scene and resolves the robot's names.
    ///
    /// # Errors
    /// [`SimError::Compile`] or [`SimError::MissingName`].
    pub fn new(
        scene_file: &str,
        files: &[(&str, &str)],
        controller: ControllerConfig,
        substeps: usize,
    ) -> Result<Self, SimError> {
        let model = Box::new(compile_scene(scene_file, files)?);
        let handles = PandaHandles::resolve(&model)?;
        let data = MjData::new(model);
        Ok(Self { data, handles, controller: TorqueController::new(controller), substeps, warnings_seen: 0, ctrl_trace: None })
    }

    /// The compiled model.
    pub fn model(&self) -> &MjModel {
        self.data.model()
    }
    /// The simulation data (read access for task quantities).
    pub fn data(&self) -> &MjData<Box<MjModel>> {
        &self.data
    }
    /// Mutable data, for resets that place objects.
    pub fn data_mut(&mut self) -> &mut MjData<Box<MjModel>> {
        &mut self.data
    }
    /// Robot handles.
    pub fn handles(&self) -> &PandaHandles {
        &self.handles
    }
    /// The controller (gripper target and configuration).
    pub fn controller(&self) -> &TorqueController {
        &self.controller
    }
    /// Mutable controller, e.g. to set the gripper target at reset.
    pub fn controller_mut(&mut self) -> &mut TorqueController {
        &mut self.controller
    }
    /// Physics steps per control step.
    pub fn substeps(&self) -> usize {
        self.substeps
    }
    /// Physics timestep in seconds.
    pub fn timestep(&self) -> f64 {
        self.model().opt().timestep
    }

    /// Validates an action: exact length, finite values; then clips to [-1, 1].
    ///
    /// # Errors
    /// [`SimError::ActionLength`] or [`SimError::NonFiniteAction`].
    pub fn checked_action(action: &[f64]) -> Result<[f64; ACTION_DIM], SimError> {
        if action.len() != ACTION_DIM {
            return Err(SimError::ActionLength { expected: ACTION_DIM, got: action.len() });
        }
        let mut out = [0.0; ACTION_DIM];
        for (i, (&a, o)) in action.iter().zip(out.iter_mut()).enumerate() {
            if !a.is_finite() {
                return Err(SimError::NonFiniteAction { index: i, value: a });
            }
            *o = a.clamp(-1.0, 1.0);
        }
        Ok(out)
    }

    /// One control step: latch the action, run the substeps (step1 -> controller -> step2), then refresh the
    /// kinematics so that poses read afterwards belong to the final state.
    ///
    /// # Errors
    /// Invalid actions (see [`Simulation::checked_action`]) or [`SimError::Unstable`] when the physics
    /// diverged; the state is then unusable until the next reset/restore.
    pub fn step(&mut self, action: &[f64]) -> Result<(), SimError> {
        let action = Self::checked_action(action)?;
        self.controller.set_action(&action);
        self.run_substeps()
    }

    /// One control step under a joint impedance (evaluated every substep) and a gripper action, for scripted
    /// phases.
    ///
    /// # Errors
    /// A non-finite target, gain or gripper action ([`SimError::NonFiniteAction`], indexed target, kp, kd,
    /// gripper), or [`SimError::Unstable`].
    pub fn step_impedance(&mut self, impedance: JointImpedance, gripper_action: f64) -> Result<(), SimError> {
        let extra = [impedance.kp, impedance.kd, gripper_action];
        let values: [f64; ARM_DOF + 3] = std::array::from_fn(|i| if i < ARM_DOF { impedance.target[i] } else { extra[i - ARM_DOF] });
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFiniteAction { index, value: values[index] });
        }
        self.controller.set_impedance(impedance, gripper_action.clamp(-1.0, 1.0));
        self.run_substeps()
    }

    fn run_substeps(&mut self) -> Result<(), SimError> {
        for _ in 0..self.substeps {
            self.data.step1();
            let values = self.controller.substep_ctrl(&self.handles, self.data.qfrc_bias(), self.data.qpos(), self.data.qvel());
            let ids = self.handles.arm_actuator.iter().chain(&self.handles.finger_actuator);
            let ctrl = self.data.ctrl_mut();
            for (&id, v) in ids.zip(values) {
                ctrl[id] = v;
            }
            if let Some(trace) = &mut self.ctrl_trace {
                trace.extend_from_slice(self.data.ctrl());
            }
            self.data.step2();
        }
        self.data.kinematics();
        self.check_stable()
    }

    fn check_stable(&mut self) -> Result<(), SimError> {
        let warnings: i32 = self.data.warning().iter().map(|w| w.number).sum();
        let diverged = warnings > self.warnings_seen;
        self.warnings_seen = warnings;
        let finite = self.data.qpos().iter().chain(self.data.qvel()).all(|v| v.is_finite());
        if diverged || !finite {
            let reason = if finite { "MuJoCo warning (bad acceleration / solver)" } else { "non-finite state" };
            return Err(SimError::Unstable { time: self.data.ffi().time, reason: reason.into() });
        }
        Ok(())
    }

    /// Recomputes all derived quantities (positions, contacts, forces) for the current state.
    pub fn forward(&mut self) {
        self.data.forward();
    }

    /// Captures the full state.
    pub fn snapshot(&self) -> SimState {
        let d = &self.data;
        SimState {
            time: d.ffi().time,
            qpos: d.qpos().to_vec(),
            qvel: d.qvel().to_vec(),
            act: d.act().to_vec(),
            ctrl: d.ctrl().to_vec(),
            qacc_warmstart: d.qacc_warmstart().to_vec(),
            mocap_pos: d.mocap_pos().to_vec(),
            mocap_quat: d.mocap_quat().to_vec(),
            gripper_target: self.controller.gripper_target,
        }
    }

    /// Restores a snapshot taken from the same scene and recomputes derived quantities.
    ///
    /// # Errors
    /// [`SimError::SnapshotMismatch`] naming the field whose length does not fit the model.
    pub fn restore(&mut self, s: &SimState) -> Result<(), SimError> {
        let d = &mut self.data;
        copy_checked("qpos", &s.qpos, d.qpos_mut())?;
        copy_checked("qvel", &s.qvel, d.qvel_mut())?;
        copy_checked("act", &s.act, d.act_mut())?;
        copy_checked("ctrl", &s.ctrl, d.ctrl_mut())?;
        copy_checked("qacc_warmstart", &s.qacc_warmstart, d.qacc_warmstart_mut())?;
        copy_checked("mocap_pos", &s.mocap_pos, d.mocap_pos_mut())?;
        copy_checked("mocap_quat", &s.mocap_quat, d.mocap_quat_mut())?;
        // SAFETY: writing a plain f64 field of mjData.
        unsafe { d.ffi_mut().time = s.time };
        self.controller.gripper_target = s.gripper_target;
        self.data.forward();
        self.warnings_seen = self.data.warning().iter().map(|w| w.number).sum();
        Ok(())
    }

    /// Resets MuJoCo data to the model defaults (clears warnings, contacts, time).
    pub fn reset_data(&mut self) {
        self.data.reset();
        self.warnings_seen = 0;
        self.controller.gripper_target = self.controller.config().max_finger_opening;
    }

    /// World position of the grip site (the end effector P_ee).
    pub fn grip_pos(&self) -> [f64; 3] {
        self.data.site_xpos()[self.handles.grip_site]
    }
    /// Row-major orientation matrix of the grip site.
    pub fn grip_mat(&self) -> [f64; 9] {
        self.data.site_xmat()[self.handles.grip_site]
    }
    /// Jacobian of the grip site over the arm joints (linear rows, then angular), at the current state.
    pub fn grip_jacobian(&self) -> crate::ik::ArmJacobian {
        let (jp, jr) = self.data.jac_site(true, true, self.handles.grip_site);
        let nv = self.model().ffi().nv as usize;
        std::array::from_fn(|r| {
            let (m, row) = if r < 3 { (&jp, r) } else { (&jr, r - 3) };
            std::array::from_fn(|j| m[row * nv + self.handles.arm_dof[j]])
        })
    }
    /// Arm joint angles.
    pub fn arm_q(&self) -> [f64; ARM_DOF] {
        std::array::from_fn(|i| self.data.qpos()[self.handles.arm_qpos[i]])
    }
    /// Arm joint velocities.
    pub fn arm_qd(&self) -> [f64; ARM_DOF] {
        std::array::from_fn(|i| self.data.qvel()[self.handles.arm_dof[i]])
    }
    /// Finger openings (m) and velocities: (q_left, q_right, qd_left, qd_right).
    pub fn gripper_state(&self) -> [f64; 4] {
        let h = &self.handles;
        let (q, v) = (self.data.qpos(), self.data.qvel());
        [q[h.finger_qpos[0]], q[h.finger_qpos[1]], v[h.finger_dof[0]], v[h.finger_dof[1]]]
    }
    /// Forces of all actuators (7 arm torques incl. compensation, 2 finger forces): the F_i of Eq. 9.
    pub fn actuator_forces(&self) -> &[f64] {
        self.data.actuator_force()
    }

    /// Sets the arm joint angles (velocities zeroed) without stepping.
    pub fn set_arm_q(&mut self, q: &[f64; ARM_DOF]) {
        for ((&qa, &da), &value) in self.handles.arm_qpos.iter().zip(&self.handles.arm_dof).zip(q) {
            self.data.qpos_mut()[qa] = value;
            self.data.qvel_mut()[da] = 0.0;
        }
    }

    /// Sets both fingers' opening and the gripper target.
    pub fn set_gripper(&mut self, opening: f64) {
        let h = self.handles.clone();
        for i in 0..2 {
            self.data.qpos_mut()[h.finger_qpos[i]] = opening;
            self.data.qvel_mut()[h.finger_dof[i]] = 0.0;
            self.data.ctrl_mut()[h.finger_actuator[i]] = opening;
        }
        self.controller.gripper_target = opening;
    }

    /// True when geoms `a` and `b` touch in the current contact list.
    pub fn in_contact(&self, a: usize, b: usize) -> bool {
        let (a, b) = (a as i32, b as i32);
        let n = self.data.ffi().ncon as usize;
        self.data.contact()[..n].iter().any(|c| (c.geom1 == a && c.geom2 == b) || (c.geom1 == b && c.geom2 == a))
    }

    /// Geom id by name.
    ///
    /// # Errors
    /// [`SimError::MissingName`].
    pub fn geom_id(&self, name: &str) -> Result<usize, SimError> {
        lookup(self.model(), MjtObjBase::mjOBJ_GEOM, "geom", name)
    }

    /// Starts (or stops, returning what was recorded) recording every substep's controls.
    pub fn record_ctrl(&mut self, on: bool) -> Option<Vec<f64>> {
        std::mem::replace(&mut self.ctrl_trace, on.then(Vec::new))
    }

    /// Raw physics throughput reference: replays recorded controls (nu values per substep, as produced by
    /// [`Simulation::record_ctrl`]) with plain `mj_step`, one call per substep.
    pub fn replay_raw(&mut self, ctrl_trace: &[f64]) {
        let nu = self.data.ctrl().len();
        for ctrl in ctrl_trace.chunks_exact(nu) {
            self.data.ctrl_mut().copy_from_slice(ctrl);
            self.data.step();
        }
    }
}

fn copy_checked<T: Copy>(field: &'static str, src: &[T], dst: &mut [T]) -> Result<(), SimError> {
    if src.len() != dst.len() {
        return Err(SimError::SnapshotMismatch { field, expected: dst.len(), got: src.len() });
    }
    dst.copy_from_slice(src);
    Ok(())
}
