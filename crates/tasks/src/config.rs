//! Environment configuration (TOML-loadable). Defaults follow robosuite's scenes where our scene mirrors
//! them (see docs/simulation.md for every range).
use serde::{Deserialize, Serialize};
use skillchain_sim::ControllerConfig;
use std::f64::consts::PI;

/// A closed interval [lo, hi] to sample uniformly from.
pub type Range = [f64; 2];

/// Everything that defines the simulated environment of a task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Physics steps per control step: 25 x 2 ms = 20 Hz control (default 25).
    pub substeps: usize,
    /// Torque scales, bias compensation and gripper rate.
    pub controller: ControllerConfig,
    /// Nominal arm pose at reset, rad (default robosuite's [0, pi/16, 0, -5pi/6, 0, pi-0.2, pi/4]).
    pub init_qpos: [f64; 7],
    /// Std of the Gaussian noise added to each arm joint at reset, rad (default 0.02, as robosuite).
    pub init_noise_std: f64,
    /// Finger opening at reset, m per finger (default 0.04: fully open).
    pub init_finger_opening: f64,
    /// Door placement.
    pub door: DoorPlacement,
    /// Cube placement.
    pub stack: StackPlacement,
    /// Nut placement and material.
    pub nut: NutPlacement,
    /// Factor on every positional-difference field of the observation (the P~ terms of Table 1, and the
    /// position half of S~_n). Default 1: the paper's raw metres. Our extension: with 10 a 1 cm reach error
    /// is 0.1 network input units instead of 0.01, so the critic can resolve the Eq. 15-20 success boxes.
    pub difference_scale: f64,
    /// Report the nut's orientation Q_n (Table 1) modulo a turn of this angle about the nut's own axis, rad:
    /// the equivalent orientation whose yaw lies within half this angle of the world's (the pegs' yaw), with
    /// w >= 0. Default 0: the true quaternion. Our extension for the square nut, whose ring and hole repeat
    /// every quarter turn (pi/2): its yaw modulo a quarter turn, which the peg-in-hole needs, is then a
    /// monotonic function of the quaternion's z part instead of one of four times its angle. The handle's
    /// direction stays in P_nh and the orientation half of S~_n, which are unchanged.
    pub nut_quaternion_symmetry: f64,
}

/// Door assembly pose, sampled per episode (world frame, offsets from the nominal pose in door.xml).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DoorPlacement {
    /// x offset of the door root, m (default [-0.01, 0.01]).
    pub dx: Range,
    /// y offset, m (default [-0.01, 0.01]).
    pub dy: Range,
    /// Yaw about world z, rad (default [-0.25, 0]: robosuite's 0.25 rad spread).
    pub yaw: Range,
    /// Arm start pose for this task, rad (replaces `env.init_qpos`; noise is still added). Default: the
    /// grip site 12 cm in front of the handle with the gripper pointing at the door and its fingers one
    /// above the other (found by IK on our model). From robosuite's pose, whose gripper points down, a
    /// top-down grasp of a lever parallel to the panel puts the 20 cm-wide hand into the panel, and the
    /// straight path to the handle runs a finger into the lever.
    pub init_qpos: Option<[f64; 7]>,
}

/// Cube placement on the table (robosuite Stack ranges).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StackPlacement {
    /// x and y of each cube centre, m (default [-0.08, 0.08]).
    pub xy: Range,
    /// Yaw of each cube, rad (default [0, 2 pi]).
    pub yaw: Range,
    /// Least xy distance between the cube centres, m (default 0.0636: sum of horizontal radii).
    pub min_separation: f64,
    /// Table-top height, m (default 0.80).
    pub table_z: f64,
}

/// Nut placement (robosuite NutAssembly ranges) and the nut's material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NutPlacement {
    /// Nut centre x, m (default [-0.115, -0.11]).
    pub x: Range,
    /// Square-nut centre y, m (default [0.11, 0.225]).
    pub y_square: Range,
    /// Round-nut centre y, m (default [-0.225, -0.11]).
    pub y_round: Range,
    /// Nut yaw, rad (default [0, 2 pi]).
    pub yaw: Range,
    /// Table-top height, m (default 0.82).
    pub table_z: f64,
    /// Density of every collision box of the nut, kg/m^3: it sets the nut's mass and inertia. Default 300
    /// (a square nut of 47.4 g, a round one of 58.2 g); robosuite's nuts have 100 (15.8 and 19.4 g).
    pub density: f64,
    /// Sliding, torsional and rolling friction of the nut's boxes (MuJoCo's three `friction` values; the
    /// pair's is the larger of the two geoms', per value). Default [0.95, 0.02, 0.0001]; robosuite's nuts
    /// have [0.95, 0.3, 0.1], under which a held nut resists turning in the fingers.
    pub friction: [f64; 3],
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            substeps: 25,
            controller: ControllerConfig::default(),
            init_qpos: [0.0, PI / 16.0, 0.0, -PI / 2.0 - PI / 3.0, 0.0, PI - 0.2, PI / 4.0],
            init_noise_std: 0.02,
            init_finger_opening: 0.04,
            door: DoorPlacement::default(),
            stack: StackPlacement::default(),
            nut: NutPlacement::default(),
            difference_scale: 1.0,
            nut_quaternion_symmetry: 0.0,
        }
    }
}

impl Default for DoorPlacement {
    fn default() -> Self {
        Self {
            dx: [-0.01, 0.01],
            dy: [-0.01, 0.01],
            yaw: [-0.25, 0.0],
            init_qpos: Some([0.599, 0.5, -0.377, -2.33, -1.262, 1.643, -1.163]),
        }
    }
}

impl Default for StackPlacement {
    fn default() -> Self {
        Self { xy: [-0.08, 0.08], yaw: [0.0, 2.0 * PI], min_separation: 0.0636, table_z: 0.80 }
    }
}

impl Default for NutPlacement {
    fn default() -> Self {
        Self {
            x: [-0.115, -0.11],
            y_square: [0.11, 0.225],
            y_round: [-0.225, -0.11],
            yaw: [0.0, 2.0 * PI],
            table_z: 0.82,
            density: 300.0,
            friction: [0.95, 0.02, 0.0001],
        }
    }
}

/// An invalid configuration value, naming its key.
#[derive(Debug, thiserror::Error)]
#[error("invalid config value '{key}': {reason}")]
pub struct ConfigError {
    pub key: String,
    pub reason: String,
}

fn check(ok: bool, key: &str, reason: &str) -> Result<(), ConfigError> {
    if ok { Ok(()) } else { Err(ConfigError { key: key.into(), reason: reason.into() }) }
}

fn check_range(r: Range, key: &str) -> Result<(), ConfigError> {
    check(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1], key, "must be [lo, hi] with lo <= hi, finite")
}

impl EnvConfig {
    /// Checks every value once at load.
    ///
    /// # Errors
    /// [`ConfigError`] naming the first offending key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check(self.substeps >= 1, "env.substeps", "must be at least 1")?;
        let c = &self.controller;
        check(c.torque_scale.iter().all(|s| s.is_finite() && *s > 0.0), "env.controller.torque_scale", "must be > 0")?;
        check(c.gripper_rate > 0.0 && c.gripper_rate.is_finite(), "env.controller.gripper_rate", "must be > 0")?;
        check(c.max_finger_opening > 0.0 && c.max_finger_opening <= 0.04, "env.controller.max_finger_opening", "must be in (0, 0.04]")?;
        check(self.init_qpos.iter().all(|q| q.is_finite()), "env.init_qpos", "must be finite")?;
        check(self.init_noise_std >= 0.0, "env.init_noise_std", "must be >= 0")?;
        check((0.0..=0.04).contains(&self.init_finger_opening), "env.init_finger_opening", "must be in [0, 0.04]")?;
        check_range(self.door.dx, "env.door.dx")?;
        check_range(self.door.dy, "env.door.dy")?;
        check_range(self.door.yaw, "env.door.yaw")?;
        check(self.door.init_qpos.is_none_or(|q| q.iter().all(|v| v.is_finite())), "env.door.init_qpos", "must be finite")?;
        check_range(self.stack.xy, "env.stack.xy")?;
        check_range(self.stack.yaw, "env.stack.yaw")?;
        let span = self.stack.xy[1] - self.stack.xy[0];
        check(self.stack.min_separation >= 0.0 && self.stack.min_separation < span * std::f64::consts::SQRT_2,
            "env.stack.min_separation", "must be >= 0 and achievable inside env.stack.xy")?;
        check_range(self.nut.x, "env.nut.x")?;
        check_range(self.nut.y_square, "env.nut.y_square")?;
        check_range(self.nut.y_round, "env.nut.y_round")?;
        check_range(self.nut.yaw, "env.nut.yaw")?;
        check(self.difference_scale.is_finite() && self.difference_scale > 0.0, "env.difference_scale", "must be finite and > 0")?;
        check(self.nut.density.is_finite() && self.nut.density > 0.0, "env.nut.density", "must be finite and > 0")?;
        check(self.nut.friction.iter().all(|f| f.is_finite() && *f >= 0.0), "env.nut.friction", "every value must be finite and >= 0")?;
        check(self.nut_quaternion_symmetry.is_finite() && self.nut_quaternion_symmetry >= 0.0, "env.nut_quaternion_symmetry", "must be finite and >= 0")
    }
}
