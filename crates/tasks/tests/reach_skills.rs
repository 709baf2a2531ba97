//! Reaching rewards and success criteria against hand-computed values (paper Eq. 9, 12, 15-17, 19) and our reach extensions.
mod common;

use approx::assert_relative_eq;
use common::{door_q, ee, nut_q, skill, stack_q};
use skillchain_tasks::quantities::{EndEffector, Objects, Pose, Quantities};
use skillchain_tasks::skills::{evaluate, LearnedSkill, Skill};
use skillchain_tasks::TaskKind;
use std::f64::consts::PI;

#[test]
fn door_reach_reward_and_success_eq9_eq12() {
    let s = skill(TaskKind::Door, "reach");
    let (r, ok) = evaluate(&s, &door_q([0.0; 3], [0.1, 0.2, -0.05], 0.0, 0.0)).unwrap();
    // -0.5*0.01 - 2*0.04 - 4*0.0025
    assert_relative_eq!(r, -0.095, epsilon = 1e-12);
    assert!(!ok);
    let (_, ok) = evaluate(&s, &door_q([0.008, 0.008, -0.008], [0.0; 3], 0.0, 0.0)).unwrap();
    assert!(ok, "6.4e-5 per axis is inside 7.5e-5");
    let (_, ok) = evaluate(&s, &door_q([0.008, 0.009, 0.0], [0.0; 3], 0.0, 0.0)).unwrap();
    assert!(!ok, "8.1e-5 on y is outside 7.5e-5");
}

#[test]
fn reach_linear_distance_term_adds_k_distance_times_euclidean_error() {
    let mut s = skill(TaskKind::Door, "reach");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.k_distance = -1.5;
    }
    // |(0.1, 0.2, -0.05) - 0| = sqrt(0.0525); quadratic part -0.095 as in Eq. 9 above.
    let (r, _) = evaluate(&s, &door_q([0.0; 3], [0.1, 0.2, -0.05], 0.0, 0.0)).unwrap();
    assert_relative_eq!(r, -0.095 - 1.5 * 0.0525f64.sqrt(), epsilon = 1e-12);
    assert!(s.validate().is_ok());
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.k_distance = 0.5;
    }
    assert!(s.validate().unwrap_err().contains("k_distance"), "a positive weight would reward distance");
}

#[test]
fn reach_tilt_term_is_k_tilt_times_one_minus_cos_tilt() {
    let mut s = skill(TaskKind::Stack, "reach");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.k_tilt = -2.0;
    }
    let stack_q = |quat: [f64; 4]| Quantities {
        ee: EndEffector { pos: [0.0; 3], quat, rpy: [0.0; 3], speed: 0.0 },
        objects: Objects::Stack { block: Pose { pos: [0.0; 3], quat: [1.0, 0.0, 0.0, 0.0] }, base: Pose { pos: [0.5; 3], quat: [1.0, 0.0, 0.0, 0.0] } },
        scene: Default::default(),
        grasping: false,
        actuator_force_abs_sum: 0.0,
    };
    // Pointing straight down (half turn about x): no tilt cost, and the reach is at its target.
    let (r, ok) = evaluate(&s, &stack_q([0.0, 1.0, 0.0, 0.0])).unwrap();
    assert_relative_eq!(r, 0.0, epsilon = 1e-12);
    assert!(ok);
    // Half turn about x, then 60 deg about the tool's y: cos tilt = 0.5, cost -2 * 0.5.
    let (c, h) = ((PI / 6.0).cos(), (PI / 6.0).sin());
    let quat = [0.0, c, 0.0, h]; // (0, 1, 0, 0) * (cos 30, 0, sin 30, 0)
    let (r, _) = evaluate(&s, &stack_q(quat)).unwrap();
    assert_relative_eq!(r, -1.0, epsilon = 1e-12);
}

#[test]
fn a_reach_with_a_speed_bound_succeeds_only_with_the_hand_nearly_at_rest() {
    let mut s = skill(TaskKind::Stack, "reach");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.success_speed = Some(0.05);
    }
    let q = |speed: f64| Quantities {
        ee: EndEffector { pos: [0.0; 3], quat: [0.0, 1.0, 0.0, 0.0], rpy: [0.0; 3], speed },
        objects: Objects::Stack { block: Pose { pos: [0.0; 3], quat: [1.0, 0.0, 0.0, 0.0] }, base: Pose { pos: [0.5; 3], quat: [1.0, 0.0, 0.0, 0.0] } },
        scene: Default::default(),
        grasping: false,
        actuator_force_abs_sum: 0.0,
    };
    assert!(evaluate(&s, &q(0.049)).unwrap().1, "in the box and slow");
    assert!(!evaluate(&s, &q(0.051)).unwrap().1, "in the box but moving");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.success_speed = Some(0.0);
    }
    assert!(s.validate().unwrap_err().contains("success_speed"));
}

/// Cube A held at `block`, the grip site exactly 5 cm over cube B's centre (Eq. 16's box holds), cube B
/// turned by `base_quat`.
fn held_over_b(block: [f64; 3], base_quat: [f64; 4]) -> Quantities {
    let mut q = stack_q(block, [0.10, 0.00, 0.825]);
    q.ee = ee([0.10, 0.00, 0.875], [0.0; 3]);
    q.grasping = true;
    if let Objects::Stack { base, .. } = &mut q.objects {
        base.quat = base_quat;
    }
    q
}

#[test]
fn reach_over_held_cube_cost_and_criterion_measure_cube_a_against_cube_b() {
    let mut s = skill(TaskKind::Stack, "reach-over");
    let over_b = |block: [f64; 3]| held_over_b(block, [1.0, 0.0, 0.0, 0.0]);
    // Cube A held 1.5 cm off the grip site in x and 2 cm in y: 2.5 cm from cube B's axis.
    let q = over_b([0.115, 0.02, 0.875]);
    let (paper_r, paper_ok) = evaluate(&s, &q).unwrap();
    assert!(paper_ok, "Eq. 16 measures the grip site only");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.k_held_xy = -2.0;
        r.success_held_xy = Some(0.02);
    }
    let (r, ok) = evaluate(&s, &q).unwrap();
    assert_relative_eq!(r, paper_r - 2.0 * 0.025, epsilon = 1e-12);
    assert!(!ok, "2.5 cm is outside 2 cm");
    assert!(evaluate(&s, &over_b([0.11, 0.01, 0.875])).unwrap().1, "1.4 cm is inside");
    // The door has no held object to place: the options do not fit it.
    let mut door = skill(TaskKind::Door, "reach");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut door {
        r.success_held_xy = Some(0.02);
    }
    assert!(evaluate(&door, &door_q([0.0; 3], [0.0; 3], 0.0, 0.0)).is_none());
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.k_held_xy = 1.0;
    }
    assert!(s.validate().unwrap_err().contains("k_held_xy"));
}

#[test]
fn a_reach_over_with_a_base_tilt_bound_needs_cube_b_resting_on_a_face() {
    let mut s = skill(TaskKind::Stack, "reach-over");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.success_base_tilt = Some(0.1);
    }
    // Cube B turned by `angle` about its x axis; the grip site 5 cm over it, cube A held: Eq. 16 holds.
    let q = |angle: f64| held_over_b([0.10, 0.00, 0.875], [(angle / 2.0).cos(), (angle / 2.0).sin(), 0.0, 0.0]);
    assert!(evaluate(&s, &q(0.0)).unwrap().1, "flat");
    assert!(evaluate(&s, &q(0.09)).unwrap().1, "0.09 rad, inside the bound");
    assert!(!evaluate(&s, &q(0.7)).unwrap().1, "propped on an edge (40 deg)");
    assert!(evaluate(&s, &q(PI / 2.0 + 0.05)).unwrap().1, "resting on another face, 0.05 rad off it");
    assert!(!evaluate(&s, &q(PI / 2.0 - 0.2)).unwrap().1, "0.2 rad short of another face");
    assert_relative_eq!(skillchain_tasks::reward_geometry::cube_tilt(&[(0.35f64).cos(), (0.35f64).sin(), 0.0, 0.0]), 0.7, epsilon = 1e-12);
    // The door has no base block.
    let mut door = skill(TaskKind::Door, "reach");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut door {
        r.success_base_tilt = Some(0.1);
    }
    assert!(evaluate(&door, &door_q([0.0; 3], [0.0; 3], 0.0, 0.0)).is_none());
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.success_base_tilt = Some(-1.0);
    }
    assert!(s.validate().unwrap_err().contains("success_base_tilt"));
}

#[test]
fn a_reach_along_the_handle_targets_a_point_past_the_handle_site_on_the_line_from_the_nut_centre() {
    let mut s = skill(TaskKind::NutSquare, "reach-handle");
    let Skill::Learned(LearnedSkill::Reach(r)) = &mut s else { panic!("reach-handle is a learned reach") };
    r.along_handle = 0.0075;
    r.k_distance = 0.0;
    // Nut at the origin, handle site 5.4 cm out at 90 deg: the target is (0, 0.0615, 0).
    let mut q = nut_q([0.0; 3], [0.0; 3], PI / 2.0);
    if let Objects::Nut { handle_pos, .. } = &mut q.objects {
        *handle_pos = [0.0, 0.054, 0.0];
    }
    q.ee.pos = [0.0, 0.0615, 0.0];
    let (reward, ok) = evaluate(&s, &q).unwrap();
    assert_relative_eq!(reward, 0.0, epsilon = 1e-12);
    assert!(ok);
    // At the handle site itself the error is 7.5 mm on y: -2 * 0.0075^2.
    q.ee.pos = [0.0, 0.054, 0.0];
    let (reward, _) = evaluate(&s, &q).unwrap();
    assert_relative_eq!(reward, -2.0 * 0.0075f64.powi(2), epsilon = 1e-12);
    assert!(s.validate().is_ok());
    let mut door = skill(TaskKind::Door, "reach");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut door {
        r.along_handle = 0.01;
    }
    assert!(door.validate().unwrap_err().contains("along_handle"), "the door has no nut handle");
}
