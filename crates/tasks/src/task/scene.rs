//! What the task modules share: name lookups in the compiled model, free bodies, the table top, contact
//! and pose reads, and seeded sampling.
use mujoco_rs::prelude::*;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use skillchain_sim::math::yaw_quat;
use skillchain_sim::panda::{joint_addresses, lookup};
use skillchain_sim::{SimError, Simulation};

use crate::config::Range;
use crate::quantities::Pose;

/// A free-floating body: addresses of its 7 qpos / 6 dof values, its id and its collision geoms.
#[derive(Debug, Clone)]
pub struct FreeBody {
    pub qpos: usize,
    pub dof: usize,
    pub body: usize,
    pub geoms: Vec<usize>,
}

impl FreeBody {
    /// Resolves the body `body` with the free joint `joint`.
    ///
    /// # Errors
    /// [`SimError::MissingName`] for an absent name.
    pub fn resolve(model: &MjModel, body: &str, joint: &str) -> Result<Self, SimError> {
        let body = body_id(model, body)?;
        let (qpos, dof) = joint_addresses(model, joint)?;
        let geoms = (0..model.ffi().ngeom as usize).filter(|&g| model.geom_bodyid()[g] as usize == body).collect();
        Ok(FreeBody { qpos, dof, body, geoms })
    }

    /// The body's pose in the current state.
    pub fn pose(&self, sim: &Simulation) -> Pose {
        let q = &sim.data().qpos()[self.qpos..self.qpos + 7];
        Pose { pos: [q[0], q[1], q[2]], quat: [q[3], q[4], q[5], q[6]] }
    }

    /// The body's position in the current state.
    pub fn position(&self, sim: &Simulation) -> [f64; 3] {
        let q = &sim.data().qpos()[self.qpos..self.qpos + 3];
        [q[0], q[1], q[2]]
    }

    /// Places the body at `pos` with heading `yaw`, at rest.
    pub fn place(&self, sim: &mut Simulation, pos: [f64; 3], yaw: f64) {
        let q = yaw_quat(yaw);
        let d = sim.data_mut();
        d.qpos_mut()[self.qpos..self.qpos + 7].copy_from_slice(&[pos[0], pos[1], pos[2], q[0], q[1], q[2], q[3]]);
        d.qvel_mut()[self.dof..self.dof + 6].fill(0.0);
    }
}

/// Extent of the table top the objects rest on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableTop {
    pub center: [f64; 2],
    pub half: [f64; 2],
    pub top_z: f64,
}

impl TableTop {
    /// Reads the `table` geom.
    ///
    /// # Errors
    /// [`SimError::MissingName`] when the scene has no `table` geom.
    pub fn resolve(model: &MjModel) -> Result<Self, SimError> {
        let g = lookup(model, MjtObjBase::mjOBJ_GEOM, "geom", "table")?;
        let (pos, size) = (model.geom_pos()[g], model.geom_size()[g]);
        Ok(TableTop { center: [pos[0], pos[1]], half: [size[0], size[1]], top_z: pos[2] + size[2] })
    }

    /// True when `p` is not above the table (beyond its edge, or below its top by more than `slack`).
    pub fn excludes(&self, p: &[f64; 3], slack: f64) -> bool {
        (p[0] - self.center[0]).abs() > self.half[0] || (p[1] - self.center[1]).abs() > self.half[1] || p[2] < self.top_z - slack
    }
}

/// The id of body `name`.
pub fn body_id(model: &MjModel, name: &str) -> Result<usize, SimError> {
    lookup(model, MjtObjBase::mjOBJ_BODY, "body", name)
}

/// The id of site `name`.
pub fn site_id(model: &MjModel, name: &str) -> Result<usize, SimError> {
    lookup(model, MjtObjBase::mjOBJ_SITE, "site", name)
}

/// Both finger pads touch one of `geoms`.
pub fn pads_touch_any(sim: &Simulation, geoms: &[usize]) -> bool {
    sim.handles().pads.iter().all(|&pad| geoms.iter().any(|&g| sim.in_contact(pad, g)))
}

/// A uniform sample of `r` (its lower end when the range is empty).
pub fn uniform(rng: &mut ChaCha8Rng, r: Range) -> f64 {
    if r[1] > r[0] { rng.gen_range(r[0]..=r[1]) } else { r[0] }
}
