//! The end-to-end baseline's staged reward (robosuite's reward_shaping terms) against hand-computed values,
//! in every stage of every task, and its success at the paper's final criterion.
use approx::assert_relative_eq;
use skillchain_tasks::end_to_end::{evaluate, validate, DoorStaged, NutStaged, StackStaged, StagedReward};
use skillchain_tasks::quantities::{EndEffector, Objects, Pose, Quantities, SceneFacts};

fn ee(pos: [f64; 3]) -> EndEffector {
    EndEffector { pos, quat: [1.0, 0.0, 0.0, 0.0], rpy: [0.0; 3], speed: 0.0 }
}

fn pose(pos: [f64; 3]) -> Pose {
    Pose { pos, quat: [1.0, 0.0, 0.0, 0.0] }
}

fn q(ee_pos: [f64; 3], objects: Objects, scene: SceneFacts, grasping: bool) -> Quantities {
    Quantities { ee: ee(ee_pos), objects, scene, grasping, actuator_force_abs_sum: 0.0 }
}

fn door(ee_pos: [f64; 3], hinge: f64, latch: f64) -> Quantities {
    q(ee_pos, Objects::Door { handle_pos: [0.5, 0.0, 1.0], door_pos: [0.0; 3], hinge, latch }, SceneFacts::default(), false)
}

#[test]
fn door_reach_then_latch_then_the_hinge_at_the_pulls_angle() {
    let r = StagedReward::Door(DoorStaged::default());
    // Reach: 5 cm from the handle, latch shut: 0.25 (1 - tanh(0.5)).
    let (v, done) = evaluate(&r, &door([0.5, 0.05, 1.0], 0.0, 0.0)).unwrap();
    assert_relative_eq!(v, 0.25 * (1.0 - 0.5f64.tanh()), epsilon = 1e-12);
    assert!(!done);
    // At the handle, latch turned 45 degrees: 0.25 + 0.25 * 0.5; turned past 90 degrees: capped at 0.25.
    assert_relative_eq!(evaluate(&r, &door([0.5, 0.0, 1.0], 0.0, std::f64::consts::FRAC_PI_4)).unwrap().0, 0.375, epsilon = 1e-12);
    assert_relative_eq!(evaluate(&r, &door([0.5, 0.0, 1.0], 0.0, -2.0)).unwrap().0, 0.5, epsilon = 1e-12);
    // The pull's criterion (pi/6 within sqrt(0.02)): 1, whatever the hand does; short of it, shaping only.
    assert_eq!(evaluate(&r, &door([0.0; 3], 0.5, 0.0)), Some((1.0, true)));
    assert!(!evaluate(&r, &door([0.0; 3], 0.3, 0.0)).unwrap().1);
}

fn stack(ee_pos: [f64; 3], block: [f64; 3], grasping: bool) -> Quantities {
    let scene = SceneFacts { table_z: 0.8, half_heights: [0.02, 0.025] };
    q(ee_pos, Objects::Stack { block: pose(block), base: pose([0.1, 0.0, 0.825]) }, scene, grasping)
}

#[test]
fn stack_reach_grasp_lift_hover_and_stacked() {
    let r = StagedReward::Stack(StackStaged::default());
    // Reach 10 cm from cube A on the table: 0.25 (1 - tanh(1)) / 2.
    let v = evaluate(&r, &stack([0.0, 0.0, 0.92], [0.0, 0.0, 0.82], false)).unwrap().0;
    assert_relative_eq!(v, 0.25 * (1.0 - 1.0f64.tanh()) / 2.0, epsilon = 1e-12);
    // Grasped at its centre, not lifted: (0.25 + 0.25) / 2.
    assert_relative_eq!(evaluate(&r, &stack([0.0, 0.0, 0.82], [0.0, 0.0, 0.82], true)).unwrap().0, 0.25, epsilon = 1e-12);
    // Lifted 5 cm (centre 0.85 > 0.8 + 0.04), 10 cm from B in the plane: (1 + 0.5 (1 - tanh(0.1))) / 2.
    let v = evaluate(&r, &stack([0.0, 0.0, 0.85], [0.0, 0.0, 0.85], true)).unwrap().0;
    assert_relative_eq!(v, (1.0 + 0.5 * (1.0 - 0.1f64.tanh())) / 2.0, epsilon = 1e-12);
    // On B (gap 0) and released: 2 / 2, success; still held: not yet.
    assert_eq!(evaluate(&r, &stack([0.1, 0.0, 0.95], [0.1, 0.0, 0.87], false)), Some((1.0, true)));
    assert!(!evaluate(&r, &stack([0.1, 0.0, 0.87], [0.1, 0.0, 0.87], true)).unwrap().1);
}

fn nut(ee_pos: [f64; 3], nut_pos: [f64; 3], grasping: bool) -> Quantities {
    let objects = Objects::Nut { nut: pose(nut_pos), nut_rpy: [0.0; 3], handle_pos: [nut_pos[0] + 0.05, nut_pos[1], nut_pos[2]], peg_pos: [0.23, -0.1, 0.85], nut_vel: [0.0; 3] };
    q(ee_pos, objects, SceneFacts { table_z: 0.82, half_heights: [0.005, 0.0] }, grasping)
}

#[test]
fn nut_reach_grasp_lift_hover_and_seated() {
    let r = StagedReward::Nut(NutStaged::default());
    let hover_far = |xy: f64| (1.0 - (10.0 * xy).tanh()) * 0.2;
    // Nut on the table 0.34 m from the peg, hand 10 cm from its handle: max(0.1 (1 - tanh 1), hover).
    let start = [0.23, -0.1 - 0.34, 0.825];
    let v = evaluate(&r, &nut([start[0] + 0.05, start[1], 0.925], start, false)).unwrap().0;
    assert_relative_eq!(v, (0.1 * (1.0 - 1.0f64.tanh())).max(hover_far(0.34)), epsilon = 1e-12);
    // Grasped on the table: lift = 0.35 + (1 - tanh(15 * 0.17)) * 0.15 (0.175 - 0.005 still to go), plus hover.
    let lift = 0.35 + (1.0 - (15.0f64 * 0.17).tanh()) * 0.15;
    let v = evaluate(&r, &nut([start[0] + 0.05, start[1], 0.825], start, true)).unwrap().0;
    assert_relative_eq!(v, lift + hover_far(0.34), epsilon = 1e-9);
    // Carried to the lift height right over the peg: 0.5 + 0.2.
    let v = evaluate(&r, &nut([0.28, -0.1, 0.995], [0.23, -0.1, 0.995], true)).unwrap().0;
    assert_relative_eq!(v, 0.7, epsilon = 1e-12);
    // Seated around the peg (within 3 cm, below 0.87 m) and released: 1, success; held there: not yet.
    assert_eq!(evaluate(&r, &nut([0.3, -0.1, 0.95], [0.24, -0.09, 0.83], false)), Some((1.0, true)));
    assert!(!evaluate(&r, &nut([0.3, -0.1, 0.83], [0.24, -0.09, 0.83], true)).unwrap().1);
}

#[test]
fn a_staged_reward_does_not_apply_to_another_scene_and_bad_weights_are_named() {
    assert!(evaluate(&StagedReward::Door(DoorStaged::default()), &stack([0.0; 3], [0.0; 3], false)).is_none());
    assert!(evaluate(&StagedReward::Nut(NutStaged::default()), &door([0.0; 3], 0.0, 0.0)).is_none());
    let e = validate(&StagedReward::Stack(StackStaged { normaliser: 0.0, ..StackStaged::default() })).unwrap_err();
    assert!(e.contains("normaliser"), "{e}");
    let e = validate(&StagedReward::Door(DoorStaged { reach: f64::NAN, ..DoorStaged::default() })).unwrap_err();
    assert!(e.contains("reach"), "{e}");
    assert!(validate(&StagedReward::Nut(NutStaged::default())).is_ok());
}
