//! Nut assembly, square and round: the nut placed on the table, its handle site, the task's peg, and the
//! paper's chain reach-above -> align -> reach-handle -> grasp -> assemble -> put.
use super::scene::{body_id, pads_touch_any, site_id, uniform, FreeBody, TableTop};
use super::{Objects, ObjectHandles, TaskScene, TaskSpec};
use crate::chains::{grasp, learned, put, reach, scripted, GripperMode, StageConfig, REACH_K, REACH_SUCCESS};
use crate::config::EnvConfig;
use crate::observation::{orientation_difference, push, push_difference, ROBOT};
use crate::quantities::{Pose, Quantities, SceneFacts};
use crate::scripted::PutCheck;
use crate::skills::{AlignSkill, AssembleSkill, LearnedSkill, ReachTarget, Skill};
use mujoco_rs::prelude::*;
use rand_chacha::ChaCha8Rng;
use skillchain_sim::math::{mat_to_rpy, quat_modulo_yaw, quat_to_mat};
use skillchain_sim::{SimError, Simulation};
use std::f64::consts::PI;

const OBS_FIELDS: &[(&str, usize)] = &[
    ROBOT[0], ROBOT[1], ROBOT[2], ROBOT[3], ROBOT[4], ROBOT[5],
    ("p_nut", 3), ("q_nut", 4), ("ee_minus_nut_pos", 3), ("ee_minus_nut_rpy", 3),
    ("p_nut_handle", 3), ("ee_minus_nut_handle", 3), ("p_peg", 3), ("nut_minus_peg", 3),
];

/// The square nut's static facts.
pub const SQUARE: TaskSpec = TaskSpec {
    name: "nut-square",
    config_key: "nut_square",
    scene: ("nut_square.xml", include_str!("../../../../assets/mjcf/nut_square.xml")),
    obs_fields: OBS_FIELDS,
    resolve: |model| resolve(model, NutShape::Square),
    default_chain: || default_chain(NutShape::Square),
};

/// The round nut's static facts.
pub const ROUND: TaskSpec = TaskSpec {
    name: "nut-round",
    config_key: "nut_round",
    scene: ("nut_round.xml", include_str!("../../../../assets/mjcf/nut_round.xml")),
    obs_fields: OBS_FIELDS,
    resolve: |model| resolve(model, NutShape::Round),
    default_chain: || default_chain(NutShape::Round),
};

/// Which nut (and peg) the scene holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NutShape {
    Square,
    Round,
}

/// Nut-assembly scene handles.
#[derive(Debug, Clone)]
pub struct NutHandles {
    pub shape: NutShape,
    pub nut: FreeBody,
    /// Site at the nut handle (P_nh).
    pub handle_site: usize,
    /// World position of this task's peg body (P_p).
    pub peg_pos: [f64; 3],
    /// Half thickness of the nut, m.
    pub half_thickness: f64,
    /// The table top.
    pub table: TableTop,
}

fn resolve(model: &MjModel, shape: NutShape) -> Result<ObjectHandles, SimError> {
    let nut = FreeBody::resolve(model, "nut", "nut_joint")?;
    let peg = body_id(model, if shape == NutShape::Square { "peg_square" } else { "peg_round" })?;
    let half_thickness = model.geom_size()[nut.geoms[0]][2];
    let handle_site = site_id(model, "nut_handle")?;
    Ok(ObjectHandles::Nut(NutHandles { shape, nut, handle_site, peg_pos: model.body_pos()[peg], half_thickness, table: TableTop::resolve(model)? }))
}

impl TaskScene for NutHandles {
    /// The nut flat on the table at a seeded x, y (its shape's range) and heading.
    fn place(&self, sim: &mut Simulation, config: &EnvConfig, rng: &mut ChaCha8Rng) {
        let p = &config.nut;
        let y = if self.shape == NutShape::Square { p.y_square } else { p.y_round };
        let pos = [uniform(rng, p.x), uniform(rng, y), p.table_z + self.half_thickness];
        self.nut.place(sim, pos, uniform(rng, p.yaw));
    }

    fn read(&self, sim: &Simulation) -> (Objects, bool) {
        let nut = self.nut.pose(sim);
        let nut_rpy = mat_to_rpy(&quat_to_mat(&nut.quat));
        let handle_pos = sim.data().site_xpos()[self.handle_site];
        let v = &sim.data().qvel()[self.nut.dof..self.nut.dof + 3];
        let nut_vel = [v[0], v[1], v[2]];
        (Objects::Nut { nut, nut_rpy, handle_pos, peg_pos: self.peg_pos, nut_vel }, pads_touch_any(sim, &self.nut.geoms))
    }

    fn scene_facts(&self) -> SceneFacts {
        SceneFacts { table_z: self.table.top_z, half_heights: [self.half_thickness, 0.0] }
    }

    fn off_table(&self, sim: &Simulation, slack: f64) -> bool {
        self.table.excludes(&self.nut.position(sim), slack)
    }

    fn put_reference(&self, config: &EnvConfig) -> (f64, (f64, f64)) {
        (config.nut.table_z, (0.0, 0.0))
    }
}

/// The object part of the observation (Table 1): S_n (position, quaternion), S~_n (position and
/// orientation differences), P_nh, P~_nh, P_p, P~_p.
/// The nut's quaternion is reported modulo a turn of `quat_symmetry` about its axis (0: as it is).
pub(super) fn observe(q: &Quantities, scale: f64, quat_symmetry: f64, out: &mut Vec<f32>) {
    let Objects::Nut { nut, nut_rpy, handle_pos, peg_pos, .. } = &q.objects else { unreachable!("nut quantities") };
    push(out, &nut.pos);
    push(out, &quat_modulo_yaw(&nut.quat, nut_rpy[2], quat_symmetry));
    push_difference(out, &q.ee.pos, &nut.pos, scale);
    push(out, &orientation_difference(&q.ee.rpy, nut_rpy));
    push(out, handle_pos);
    push_difference(out, &q.ee.pos, handle_pos, scale);
    push(out, peg_pos);
    push_difference(out, &nut.pos, peg_pos, scale);
}

/// Where a grasp closes: the nut handle.
pub(super) fn grasp_point(objects: &Objects) -> [f64; 3] {
    let Objects::Nut { handle_pos, .. } = objects else { unreachable!("nut quantities") };
    *handle_pos
}

/// What a put places and where: the nut around its peg's axis.
pub(super) fn placed_object(objects: &Objects) -> (Pose, [f64; 3]) {
    let Objects::Nut { nut, peg_pos, .. } = objects else { unreachable!("nut quantities") };
    (nut.clone(), *peg_pos)
}

/// The paper's chain with its weights, targets, thresholds and episode budgets (section 5: reach-above
/// and align 2000 episodes, reach-handle 6000, assemble 10 000).
fn default_chain(shape: NutShape) -> Vec<StageConfig> {
    use GripperMode::{Closed, Open};
    let symmetry = if shape == NutShape::Square { PI / 2.0 } else { 2.0 * PI };
    let assemble = AssembleSkill { k: REACH_K, success_sq: REACH_SUCCESS, offset: [0.0; 3], k_orientation: 0.0, symmetry, k_distance: 0.0, success_yaw: None, k_tilt: 0.0, success_tilt: None, success_speed: None, clearance: None, approach: None };
    vec![
        // "Above the nut handle": 10 cm over it.
        learned("reach-above", reach(ReachTarget::NutHandle, [0.0, 0.0, 0.1], REACH_K, REACH_SUCCESS, false), Open, 2000),
        // Eq. 10 / 18.
        learned("align", Skill::Learned(LearnedSkill::Align(AlignSkill { k_pitch: -1.0, k_yaw: -1.0, success_pitch_sq: 0.01, success_yaw_sq: 0.001, hold: None })), Open, 2000),
        learned("reach-handle", reach(ReachTarget::NutHandle, [0.0; 3], REACH_K, REACH_SUCCESS, false), Open, 6000),
        scripted("grasp", grasp(), Closed),
        // Eq. 11 / 20.
        learned("assemble", Skill::Learned(LearnedSkill::Assemble(assemble)), Closed, 10000),
        scripted("put", put(PutCheck::Seated, 0.03, 0.05), Open),
    ]
}
