//! Object handles of each task scene, resolved by name once at construction.
use crate::task::TaskKind;
use mujoco_rs::prelude::*;
use skillchain_sim::panda::{joint_addresses, lookup};
use skillchain_sim::SimError;

/// A free-floating body: addresses of its 7 qpos / 6 dof values, its id and its collision geoms.
#[derive(Debug, Clone)]
pub struct FreeBody {
    pub qpos: usize,
    pub dof: usize,
    pub body: usize,
    pub geoms: Vec<usize>,
}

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
    /// The table top: (centre x, centre y, half x, half y, top z), read from the `table` geom.
    pub table: TableTop,
}

/// Extent of the table top the objects rest on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableTop {
    pub center: [f64; 2],
    pub half: [f64; 2],
    pub top_z: f64,
}

impl TableTop {
    /// True when `p` is not above the table (beyond its edge, or below its top by more than `slack`).
    pub fn excludes(&self, p: &[f64; 3], slack: f64) -> bool {
        (p[0] - self.center[0]).abs() > self.half[0] || (p[1] - self.center[1]).abs() > self.half[1] || p[2] < self.top_z - slack
    }
}

fn table_top(model: &MjModel) -> Result<TableTop, SimError> {
    let g = lookup(model, MjtObjBase::mjOBJ_GEOM, "geom", "table")?;
    let (pos, size) = (model.geom_pos()[g], model.geom_size()[g]);
    Ok(TableTop { center: [pos[0], pos[1]], half: [size[0], size[1]], top_z: pos[2] + size[2] })
}

/// Nut-assembly scene handles.
#[derive(Debug, Clone)]
pub struct NutHandles {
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

/// The handles of whichever task the scene is.
#[derive(Debug, Clone)]
pub enum ObjectHandles {
    Door(DoorHandles),
    Stack(StackHandles),
    Nut(NutHandles),
}

fn body_id(model: &MjModel, name: &str) -> Result<usize, SimError> {
    lookup(model, MjtObjBase::mjOBJ_BODY, "body", name)
}

fn site_id(model: &MjModel, name: &str) -> Result<usize, SimError> {
    lookup(model, MjtObjBase::mjOBJ_SITE, "site", name)
}

fn free_body(model: &MjModel, body: &str, joint: &str) -> Result<FreeBody, SimError> {
    let body = body_id(model, body)?;
    let (qpos, dof) = joint_addresses(model, joint)?;
    let geoms = (0..model.ffi().ngeom as usize).filter(|&g| model.geom_bodyid()[g] as usize == body).collect();
    Ok(FreeBody { qpos, dof, body, geoms })
}

impl ObjectHandles {
    /// Resolves the object names of `task` in `model`.
    ///
    /// # Errors
    /// [`SimError::MissingName`] for the first absent name.
    pub fn resolve(task: TaskKind, model: &MjModel) -> Result<Self, SimError> {
        Ok(match task {
            TaskKind::Door => ObjectHandles::Door(resolve_door(model)?),
            TaskKind::Stack => {
                let (a, b) = (free_body(model, "cube_a", "cube_a_joint")?, free_body(model, "cube_b", "cube_b_joint")?);
                let half = |fb: &FreeBody| model.geom_size()[fb.geoms[0]][2];
                ObjectHandles::Stack(StackHandles { half_a: half(&a), half_b: half(&b), cube_a: a, cube_b: b, table: table_top(model)? })
            }
            TaskKind::NutSquare | TaskKind::NutRound => {
                let nut = free_body(model, "nut", "nut_joint")?;
                let peg = body_id(model, if task == TaskKind::NutSquare { "peg_square" } else { "peg_round" })?;
                let half_thickness = model.geom_size()[nut.geoms[0]][2];
                let handle_site = site_id(model, "nut_handle")?;
                ObjectHandles::Nut(NutHandles { nut, handle_site, peg_pos: model.body_pos()[peg], half_thickness, table: table_top(model)? })
            }
        })
    }
}

fn resolve_door(model: &MjModel) -> Result<DoorHandles, SimError> {
    let root = body_id(model, "door_root")?;
    let mocap = model.body_mocapid()[root];
    if mocap < 0 {
        return Err(SimError::MissingName { kind: "mocap body", name: "door_root".into() });
    }
    Ok(DoorHandles {
        mocap: mocap as usize,
        nominal_pos: model.body_pos()[root],
        handle_site: site_id(model, "handle")?,
        door_site: site_id(model, "door_center")?,
        hinge: joint_addresses(model, "hinge")?,
        latch: joint_addresses(model, "latch")?,
        lever: lookup(model, MjtObjBase::mjOBJ_GEOM, "geom", "lever")?,
    })
}
