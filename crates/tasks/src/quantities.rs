//! Task quantities read from the simulation: everything the observations, rewards and success checks use.
use skillchain_sim::math::{mat_to_quat, mat_to_rpy};
use skillchain_sim::Simulation;

/// End-effector quantities common to every task.
#[derive(Debug, Clone, PartialEq)]
pub struct EndEffector {
    /// Grip-site position P_ee, m.
    pub pos: [f64; 3],
    /// Grip-site orientation Q_ee, quaternion (w, x, y, z).
    pub quat: [f64; 4],
    /// (roll, pitch, yaw) of the tool frame: the grip-site frame turned by pi about its x axis, so that a
    /// gripper pointing straight down has roll = pitch = 0 and yaw = heading of its x axis.
    pub rpy: [f64; 3],
    /// Grip-site linear speed, m/s (from the arm's joint velocities through the site Jacobian).
    pub speed: f64,
}

/// A rigid body pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub pos: [f64; 3],
    /// (w, x, y, z)
    pub quat: [f64; 4],
}

/// Task-specific object quantities, read by each task's module (`task::TaskScene::read`).
#[derive(Debug, Clone, PartialEq)]
pub enum Objects {
    Door {
        /// Door handle P_h (grasp point on the lever).
        handle_pos: [f64; 3],
        /// Door panel centre P_d.
        door_pos: [f64; 3],
        /// Hinge angle Theta_i, rad.
        hinge: f64,
        /// Handle (latch) angle Theta_h, rad.
        latch: f64,
    },
    Stack {
        /// Target block S_b (the picked cube A).
        block: Pose,
        /// Base block (cube B) P_s.
        base: Pose,
    },
    Nut {
        /// Nut centre S_n.
        nut: Pose,
        /// Nut (roll, pitch, yaw), rad.
        nut_rpy: [f64; 3],
        /// Nut handle P_nh.
        handle_pos: [f64; 3],
        /// Peg P_p.
        peg_pos: [f64; 3],
        /// Linear velocity of the nut centre, m/s (not observed; our assembly's at-rest test).
        nut_vel: [f64; 3],
    },
}

/// Static facts of the scene that rewards measure heights against.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SceneFacts {
    /// Top of the table the loose objects rest on, m (0 for the door, which has none).
    pub table_z: f64,
    /// Half heights of the loose objects, m: stack (cube A, cube B), nut (the nut, 0).
    pub half_heights: [f64; 2],
}

/// Everything a reward or success check may need at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantities {
    pub ee: EndEffector,
    pub objects: Objects,
    pub scene: SceneFacts,
    /// Both finger pads touch the task's graspable object (lever, cube A or nut).
    pub grasping: bool,
    /// Sum over the 8 action channels of |F_i| (7 joint torques, gripper force), N.m / N (Eq. 9).
    pub actuator_force_abs_sum: f64,
}

/// Reads the end-effector quantities.
pub fn end_effector(sim: &Simulation) -> EndEffector {
    let r = sim.grip_mat();
    let tool = [r[0], -r[1], -r[2], r[3], -r[4], -r[5], r[6], -r[7], -r[8]];
    let (jac, qd) = (sim.grip_jacobian(), sim.arm_qd());
    let speed = (0..3).map(|i| (0..qd.len()).map(|k| jac[i][k] * qd[k]).sum::<f64>().powi(2)).sum::<f64>().sqrt();
    EndEffector { pos: sim.grip_pos(), quat: mat_to_quat(&r), rpy: mat_to_rpy(&tool), speed }
}

/// The 8 action channels' force magnitudes: 7 arm actuators and the gripper (mean of the two servos).
pub fn force_abs_sum(sim: &Simulation) -> f64 {
    let h = sim.handles();
    let f = sim.actuator_forces();
    let arm: f64 = h.arm_actuator.iter().map(|&a| f[a].abs()).sum();
    arm + 0.5 * (f[h.finger_actuator[0]].abs() + f[h.finger_actuator[1]].abs())
}

impl Quantities {
    /// Which way the object a stage carries points about the vertical, rad in (-pi, pi]: the bearing of the
    /// nut's handle from the nut's centre, or the picked cube's yaw; `None` for the door, whose pose is
    /// fixed to its frame. Start states are balanced over it (`training.start_balance`).
    pub fn object_bearing(&self) -> Option<f64> {
        match &self.objects {
            Objects::Nut { nut, handle_pos, .. } => Some((handle_pos[1] - nut.pos[1]).atan2(handle_pos[0] - nut.pos[0])),
            Objects::Stack { block, .. } => {
                let [w, x, y, z] = block.quat;
                Some((2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)))
            }
            Objects::Door { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(pos: [f64; 3], yaw: f64) -> Pose {
        Pose { pos, quat: [(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()] }
    }

    fn with(objects: Objects) -> Quantities {
        let ee = EndEffector { pos: [0.0; 3], quat: [1.0, 0.0, 0.0, 0.0], rpy: [0.0; 3], speed: 0.0 };
        Quantities { ee, objects, scene: SceneFacts::default(), grasping: false, actuator_force_abs_sum: 0.0 }
    }

    #[test]
    fn the_bearing_is_the_handles_direction_from_the_nut_or_the_cubes_yaw() {
        let nut = Objects::Nut {
            nut: pose([0.1, 0.2, 0.9], 0.0), nut_rpy: [0.0; 3], handle_pos: [0.1, 0.15, 0.9], peg_pos: [0.0; 3], nut_vel: [0.0; 3],
        };
        let b = with(nut).object_bearing().unwrap();
        assert!((b + std::f64::consts::FRAC_PI_2).abs() < 1e-12, "handle straight along -y: {b}");
        let stack = Objects::Stack { block: pose([0.0; 3], 2.5), base: pose([0.0; 3], 0.0) };
        assert!((with(stack).object_bearing().unwrap() - 2.5).abs() < 1e-12);
        let door = Objects::Door { handle_pos: [0.0; 3], door_pos: [0.0; 3], hinge: 0.0, latch: 0.0 };
        assert_eq!(with(door).object_bearing(), None);
    }
}
