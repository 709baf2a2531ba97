//! Quantities and chain lookups shared by the skill tests.
#![allow(dead_code)]
use skillchain_tasks::chains::default_chain;
use skillchain_tasks::quantities::{EndEffector, Objects, Pose, Quantities};
use skillchain_tasks::skills::Skill;
use skillchain_tasks::TaskKind;

pub fn ee(pos: [f64; 3], rpy: [f64; 3]) -> EndEffector {
    EndEffector { pos, quat: [1.0, 0.0, 0.0, 0.0], rpy, speed: 0.0 }
}

pub fn door_q(ee_pos: [f64; 3], handle: [f64; 3], hinge: f64, latch: f64) -> Quantities {
    Quantities {
        ee: ee(ee_pos, [0.0; 3]),
        objects: Objects::Door { handle_pos: handle, door_pos: [0.0; 3], hinge, latch },
        scene: Default::default(),
        grasping: false,
        actuator_force_abs_sum: 100.0,
    }
}

pub fn nut_q(ee_rpy: [f64; 3], nut_pos: [f64; 3], nut_yaw: f64) -> Quantities {
    Quantities {
        ee: ee([0.0; 3], ee_rpy),
        objects: Objects::Nut {
            nut: Pose { pos: nut_pos, quat: [1.0, 0.0, 0.0, 0.0] },
            nut_rpy: [0.0, 0.0, nut_yaw],
            handle_pos: [0.0; 3],
            peg_pos: [0.23, 0.10, 0.85],
            nut_vel: [0.0; 3],
        },
        scene: Default::default(),
        grasping: false,
        actuator_force_abs_sum: 0.0,
    }
}

pub fn skill(task: TaskKind, name: &str) -> Skill {
    default_chain(task).into_iter().find(|s| s.name == name).unwrap().skill
}

pub fn stack_q(block: [f64; 3], base: [f64; 3]) -> Quantities {
    let pose = |pos| Pose { pos, quat: [1.0, 0.0, 0.0, 0.0] };
    Quantities { ee: ee([0.0; 3], [0.0; 3]), objects: Objects::Stack { block: pose(block), base: pose(base) }, scene: Default::default(), grasping: false, actuator_force_abs_sum: 0.0 }
}
