//! Block stacking: cube A (picked, 4 cm) and cube B (base, 5 cm) placed apart on the table, and the
//! paper's chain reach -> grasp -> reach-over -> put.
use super::scene::{pads_touch_any, uniform, FreeBody, TableTop};
use super::{Objects, ObjectHandles, TaskScene, TaskSpec};
use crate::chains::{grasp, learned, put, reach, scripted, GripperMode, StageConfig, REACH_K, REACH_SUCCESS};
use crate::config::EnvConfig;
use crate::observation::{push, push_difference, ROBOT};
use crate::quantities::{Pose, Quantities, SceneFacts};
use crate::scripted::PutCheck;
use crate::skills::ReachTarget;
use mujoco_rs::prelude::*;
use rand_chacha::ChaCha8Rng;
use skillchain_sim::{SimError, Simulation};

/// The stack's static facts.
pub const SPEC: TaskSpec = TaskSpec {
    name: "stack",
    config_key: "stack",
    scene: ("stack.xml", include_str!("../../../../assets/mjcf/stack.xml")),
    obs_fields: &[
        ROBOT[0], ROBOT[1], ROBOT[2], ROBOT[3], ROBOT[4], ROBOT[5],
        ("p_block", 3), ("q_block", 4), ("ee_minus_block", 3), ("p_base", 3), ("ee_minus_base", 3), ("block_minus_base", 3),
    ],
    resolve,
    default_chain,
};

/// Stack scene handles.
#[derive(Debug, Clone)]
pub struct StackHandles {
    /// The picked 4 cm cube (target block).
    pub cube_a: FreeBody,
    /// The 5 cm base cube.
    pub cube_b: FreeBody,
    /// Half edge of cube A and of cube B, m.
    pub half_a: f64,
    pub half_b: f64,
    /// The table top, read from the `table` geom.
    pub table: TableTop,
}

fn resolve(model: &MjModel) -> Result<ObjectHandles, SimError> {
    let (a, b) = (FreeBody::resolve(model, "cube_a", "cube_a_joint")?, FreeBody::resolve(model, "cube_b", "cube_b_joint")?);
    let half = |fb: &FreeBody| model.geom_size()[fb.geoms[0]][2];
    Ok(ObjectHandles::Stack(StackHandles { half_a: half(&a), half_b: half(&b), cube_a: a, cube_b: b, table: TableTop::resolve(model)? }))
}

impl TaskScene for StackHandles {
    /// Both cubes at seeded xy at least `min_separation` apart, each at a seeded heading, resting on the table.
    fn place(&self, sim: &mut Simulation, config: &EnvConfig, rng: &mut ChaCha8Rng) {
        let p = &config.stack;
        let a = [uniform(rng, p.xy), uniform(rng, p.xy)];
        let b = loop {
            let b = [uniform(rng, p.xy), uniform(rng, p.xy)];
            if (a[0] - b[0]).hypot(a[1] - b[1]) >= p.min_separation {
                break b;
            }
        };
        self.cube_a.place(sim, [a[0], a[1], p.table_z + self.half_a], uniform(rng, p.yaw));
        self.cube_b.place(sim, [b[0], b[1], p.table_z + self.half_b], uniform(rng, p.yaw));
    }

    fn read(&self, sim: &Simulation) -> (Objects, bool) {
        (Objects::Stack { block: self.cube_a.pose(sim), base: self.cube_b.pose(sim) }, pads_touch_any(sim, &self.cube_a.geoms))
    }

    fn scene_facts(&self) -> SceneFacts {
        SceneFacts { table_z: self.table.top_z, half_heights: [self.half_a, self.half_b] }
    }

    /// Either cube off the table.
    fn off_table(&self, sim: &Simulation, slack: f64) -> bool {
        self.table.excludes(&self.cube_a.position(sim), slack) || self.table.excludes(&self.cube_b.position(sim), slack)
    }

    fn put_reference(&self, config: &EnvConfig) -> (f64, (f64, f64)) {
        (config.stack.table_z, (self.half_a, self.half_b))
    }
}

/// The object part of the observation (Table 1): S_b (position, quaternion), P~_b, P_s, P~_s, P~_o.
pub(super) fn observe(q: &Quantities, scale: f64, out: &mut Vec<f32>) {
    let Objects::Stack { block, base } = &q.objects else { unreachable!("stack quantities") };
    push(out, &block.pos);
    push(out, &block.quat);
    push_difference(out, &q.ee.pos, &block.pos, scale);
    push(out, &base.pos);
    push_difference(out, &q.ee.pos, &base.pos, scale);
    push_difference(out, &block.pos, &base.pos, scale);
}

/// Where a grasp closes: cube A's centre.
pub(super) fn grasp_point(objects: &Objects) -> [f64; 3] {
    let Objects::Stack { block, .. } = objects else { unreachable!("stack quantities") };
    block.pos
}

/// What a put places and where: cube A onto cube B's centre.
pub(super) fn placed_object(objects: &Objects) -> (Pose, [f64; 3]) {
    let Objects::Stack { block, base } = objects else { unreachable!("stack quantities") };
    (block.clone(), base.pos)
}

/// The paper's chain with its weights, targets, thresholds and episode budgets (section 5: both reaches
/// 5000 episodes).
fn default_chain() -> Vec<StageConfig> {
    use GripperMode::{Closed, Open};
    vec![
        learned("reach", reach(ReachTarget::Block, [0.0; 3], REACH_K, REACH_SUCCESS, false), Open, 5000),
        scripted("grasp", grasp(), Closed),
        // "Over the base block": the held 4 cm cube's centre 5 cm above the 5 cm cube's centre.
        learned("reach-over", reach(ReachTarget::BaseBlock, [0.0, 0.0, 0.05], REACH_K, REACH_SUCCESS, true), Closed, 5000),
        scripted("put", put(PutCheck::Stacked, 0.02, 0.005), Open),
    ]
}
