//! Door opening: the door on its mocap root (hinge and latch), the handle and panel sites, the arm's own
//! start pose, and the paper's chain reach -> grasp -> turn -> pull.
use super::scene::{body_id, pads_touch_any, site_id, uniform};
use super::{Objects, ObjectHandles, TaskScene, TaskSpec};
use crate::chains::{grasp, learned, reach, scripted, GripperMode, StageConfig};
use crate::config::EnvConfig;
use crate::observation::{push, push_difference, ROBOT};
use crate::quantities::{Quantities, SceneFacts};
use crate::skills::{AngleSkill, DoorAngle, LearnedSkill, ReachTarget, Skill};
use mujoco_rs::prelude::*;
use rand_chacha::ChaCha8Rng;
use skillchain_sim::math::yaw_quat;
use skillchain_sim::panda::{joint_addresses, lookup};
use skillchain_sim::{SimError, Simulation};
use std::f64::consts::PI;

/// The door's static facts.
pub const SPEC: TaskSpec = TaskSpec {
    name: "door",
    config_key: "door",
    scene: ("door.xml", include_str!("../../../../assets/mjcf/door.xml")),
    obs_fields: &[
        ROBOT[0], ROBOT[1], ROBOT[2], ROBOT[3], ROBOT[4], ROBOT[5],
        ("p_handle", 3), ("ee_minus_handle", 3), ("p_door", 3), ("ee_minus_door", 3), ("hinge_angle", 1), ("handle_angle", 1),
    ],
    resolve,
    default_chain,
};

/// Door scene handles.
#[derive(Debug, Clone)]
pub struct DoorHandles {
    /// Index into mocap_pos/mocap_quat of the door assembly root.
    pub mocap: usize,
    /// Nominal root position from door.xml.
    pub nominal_pos: [f64; 3],
    /// Site at the lever's grasp point (P_h).
    pub handle_site: usize,
    /// Site at the panel centre (P_d).
    pub door_site: usize,
    /// Hinge (qpos, dof) address: Theta_i.
    pub hinge: (usize, usize),
    /// Latch (qpos, dof) address: Theta_h.
    pub latch: (usize, usize),
    /// The lever geom (what the pads grasp).
    pub lever: usize,
}

fn resolve(model: &MjModel) -> Result<ObjectHandles, SimError> {
    let root = body_id(model, "door_root")?;
    let mocap = model.body_mocapid()[root];
    if mocap < 0 {
        return Err(SimError::MissingName { kind: "mocap body", name: "door_root".into() });
    }
    Ok(ObjectHandles::Door(DoorHandles {
        mocap: mocap as usize,
        nominal_pos: model.body_pos()[root],
        handle_site: site_id(model, "handle")?,
        door_site: site_id(model, "door_center")?,
        hinge: joint_addresses(model, "hinge")?,
        latch: joint_addresses(model, "latch")?,
        lever: lookup(model, MjtObjBase::mjOBJ_GEOM, "geom", "lever")?,
    }))
}

impl TaskScene for DoorHandles {
    fn home_qpos(&self, config: &EnvConfig) -> [f64; 7] {
        config.door.init_qpos.unwrap_or(config.init_qpos)
    }

    fn place(&self, sim: &mut Simulation, config: &EnvConfig, rng: &mut ChaCha8Rng) {
        let p = &config.door;
        let pos = [self.nominal_pos[0] + uniform(rng, p.dx), self.nominal_pos[1] + uniform(rng, p.dy), self.nominal_pos[2]];
        let quat = yaw_quat(uniform(rng, p.yaw));
        let d = sim.data_mut();
        d.mocap_pos_mut()[self.mocap] = pos;
        d.mocap_quat_mut()[self.mocap] = quat;
    }

    fn read(&self, sim: &Simulation) -> (Objects, bool) {
        let d = sim.data();
        let objects = Objects::Door {
            handle_pos: d.site_xpos()[self.handle_site],
            door_pos: d.site_xpos()[self.door_site],
            hinge: d.qpos()[self.hinge.0],
            latch: d.qpos()[self.latch.0],
        };
        (objects, pads_touch_any(sim, &[self.lever]))
    }

    fn scene_facts(&self) -> SceneFacts {
        SceneFacts::default()
    }

    /// The door has no loose object.
    fn off_table(&self, _sim: &Simulation, _slack: f64) -> bool {
        false
    }

    /// The door has nothing to put (a put's check fails on it).
    fn put_reference(&self, config: &EnvConfig) -> (f64, (f64, f64)) {
        (config.nut.table_z, (0.0, 0.0))
    }
}

/// The object part of the observation (Table 1): P_h, P~_h, P_d, P~_d, Theta_i, Theta_h.
pub(super) fn observe(q: &Quantities, scale: f64, out: &mut Vec<f32>) {
    let Objects::Door { handle_pos, door_pos, hinge, latch } = &q.objects else { unreachable!("door quantities") };
    push(out, handle_pos);
    push_difference(out, &q.ee.pos, handle_pos, scale);
    push(out, door_pos);
    push_difference(out, &q.ee.pos, door_pos, scale);
    push(out, &[*hinge, *latch]);
}

/// Where a grasp closes: the handle.
pub(super) fn grasp_point(objects: &Objects) -> [f64; 3] {
    let Objects::Door { handle_pos, .. } = objects else { unreachable!("door quantities") };
    *handle_pos
}

/// Table 2, door: K = diag(-0.5, -2, -4); Eq. 12: 7.5e-5 per axis.
const REACH_K: [f64; 3] = [-0.5, -2.0, -4.0];
const REACH_SUCCESS: [f64; 3] = [7.5e-5, 7.5e-5, 7.5e-5];

/// The paper's chain with its weights, targets, thresholds and episode budgets (section 5: reach 3000
/// episodes, turn and pull 2000 each).
fn default_chain() -> Vec<StageConfig> {
    use GripperMode::{Closed, Open};
    vec![
        learned("reach", reach(ReachTarget::DoorHandle, [0.0; 3], REACH_K, REACH_SUCCESS, false), Open, 3000),
        scripted("grasp", grasp(), Closed),
        // Table 3 / Eq. 13: handle to 5 pi/12, K_o = -10, (err)^2 < 0.0025.
        learned("turn", Skill::Learned(LearnedSkill::Turn(AngleSkill { angle: DoorAngle::Handle, target: 5.0 * PI / 12.0, k: -10.0, success_sq: 0.0025 })), Closed, 2000),
        // Table 3 / Eq. 14: hinge to pi/6, K_o = -10, (err)^2 < 0.02.
        learned("pull", Skill::Learned(LearnedSkill::Turn(AngleSkill { angle: DoorAngle::Hinge, target: PI / 6.0, k: -10.0, success_sq: 0.02 })), Closed, 2000),
    ]
}
