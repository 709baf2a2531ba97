//! Reward and success formulas against hand-computed values (paper Eq. 10, 11, 13, 14, 18, 20), our
//! extensions of them, and the skills' config forms (reaches: `reach_skills.rs`).
mod common;

use approx::assert_relative_eq;
use common::{door_q, ee, nut_q, skill, stack_q};
use skillchain_tasks::chains::default_chain;
use skillchain_tasks::quantities::{Objects, Pose, Quantities};
use skillchain_tasks::skills::{energy_reward, AlignHold, evaluate, fingers_across_turn, put_success, LearnedSkill, OrientSkill, ScriptedSkill, Skill};
use skillchain_tasks::TaskKind;
use std::f64::consts::PI;

#[test]
fn energy_term_is_minus_3e_5_times_force_sum() {
    assert_relative_eq!(energy_reward(-0.00003, &door_q([0.0; 3], [0.0; 3], 0.0, 0.0)), -0.003, epsilon = 1e-15);
}

#[test]
fn turn_and_pull_rewards_table3_eq13_eq14() {
    let turn = skill(TaskKind::Door, "turn");
    let (r, ok) = evaluate(&turn, &door_q([0.0; 3], [0.0; 3], 0.0, 1.0)).unwrap();
    assert_relative_eq!(r, -10.0 * (1.0 - 5.0 * PI / 12.0).powi(2), epsilon = 1e-12);
    assert!(!ok);
    assert!(evaluate(&turn, &door_q([0.0; 3], [0.0; 3], 0.0, 1.3)).unwrap().1);
    let pull = skill(TaskKind::Door, "pull");
    assert!(evaluate(&pull, &door_q([0.0; 3], [0.0; 3], 0.4, 1.3)).unwrap().1, "(0.4 - pi/6)^2 = 0.0153 < 0.02");
    assert!(!evaluate(&pull, &door_q([0.0; 3], [0.0; 3], 0.3, 1.3)).unwrap().1, "(0.3 - pi/6)^2 = 0.050");
}

#[test]
fn align_reward_and_success_eq10_eq18() {
    let s = skill(TaskKind::NutSquare, "align");
    let (r, ok) = evaluate(&s, &nut_q([0.0, 0.05, 0.02], [0.0; 3], 0.0)).unwrap();
    assert_relative_eq!(r, -(0.0025 + 0.0004), epsilon = 1e-12);
    assert!(ok);
    assert!(!evaluate(&s, &nut_q([0.0, 0.05, 0.04], [0.0; 3], 0.0)).unwrap().1, "yaw^2 = 0.0016 > 0.001");
    assert!(evaluate(&s, &nut_q([0.0, 0.0, PI + 0.01], [0.0; 3], 0.0)).unwrap().1, "half-turn symmetric");
    assert!(!evaluate(&s, &nut_q([0.0, 0.11, 0.0], [0.0; 3], 0.0)).unwrap().1, "pitch^2 = 0.0121 > 0.01");
}

#[test]
fn align_hold_adds_a_linear_cost_and_a_radius_to_success() {
    let mut s = skill(TaskKind::NutRound, "align");
    let Skill::Learned(LearnedSkill::Align(a)) = &mut s else { panic!("align is learned") };
    a.hold = Some(AlignHold { k: -2.0, offset: [0.0, 0.0, 0.1], radius: Some(0.02) });
    // Grip site at (0.03, 0, 0.14), handle at the origin: 3 cm in x and 4 cm in z from the hold point, 5 cm.
    let mut q = nut_q([0.0, 0.05, 0.02], [0.0; 3], 0.0);
    q.ee.pos = [0.03, 0.0, 0.14];
    let (r, ok) = evaluate(&s, &q).unwrap();
    assert_relative_eq!(r, -(0.0025 + 0.0004) - 2.0 * 0.05, epsilon = 1e-12);
    assert!(!ok, "aligned, but 5 cm from the hold point > 2 cm");
    q.ee.pos = [0.01, 0.0, 0.115];
    let (r, ok) = evaluate(&s, &q).unwrap();
    assert_relative_eq!(r, -(0.0025 + 0.0004) - 2.0 * 0.018_027_756_377_319_945, epsilon = 1e-12);
    assert!(ok, "1.8 cm from the hold point");
    let Skill::Learned(l) = &s else { unreachable!() };
    let mut terms = [0.0; 3];
    l.terms(&q, &mut terms);
    assert_relative_eq!(terms.iter().sum::<f64>(), r, epsilon = 1e-12);
    assert_relative_eq!(terms[2], -2.0 * 0.018_027_756_377_319_945, epsilon = 1e-12);
    let facts = skillchain_tasks::diagnose::facts(&s, &q);
    let hold = facts.iter().find(|f| f.0 == "hold_distance_m").expect("eval reports the hold distance");
    assert_relative_eq!(hold.1, 0.018_027_756_377_319_945, epsilon = 1e-12);
    for bad in [AlignHold { k: 1.0, offset: [0.0; 3], radius: None }, AlignHold { k: -1.0, offset: [0.0; 3], radius: Some(0.0) }, AlignHold { k: -1.0, offset: [f64::NAN, 0.0, 0.0], radius: None }] {
        let Skill::Learned(LearnedSkill::Align(a)) = &mut s else { unreachable!() };
        a.hold = Some(bad);
        let Skill::Learned(l) = &s else { unreachable!() };
        assert!(l.validate().unwrap_err().contains("hold."), "{bad:?}");
    }
}

#[test]
fn assembly_reward_and_success_eq11_eq20() {
    let mut s = skill(TaskKind::NutSquare, "assemble");
    let q = nut_q([0.0; 3], [0.24, 0.11, 0.86], PI / 2.0 + 0.1);
    let (r, ok) = evaluate(&s, &q).unwrap();
    assert_relative_eq!(r, -2e-4 - 2e-4 - 1e-4, epsilon = 1e-12);
    assert!(ok);
    assert!(!evaluate(&s, &nut_q([0.0; 3], [0.242, 0.10, 0.85], 0.0)).unwrap().1, "(0.012)^2 > 1.25e-4");
    if let Skill::Learned(LearnedSkill::Assemble(a)) = &mut s {
        a.k_orientation = -1.0;
    }
    let (r2, _) = evaluate(&s, &q).unwrap();
    assert_relative_eq!(r2 - r, -0.01, epsilon = 1e-9);
}

#[test]
fn assembly_linear_cost_and_yaw_success_extensions() {
    let mut s = skill(TaskKind::NutSquare, "assemble");
    if let Skill::Learned(LearnedSkill::Assemble(a)) = &mut s {
        a.offset = [0.0, 0.0, 0.14];
        a.k_distance = -1.0;
        a.success_yaw = Some(0.15);
    }
    // Peg (0.23, 0.10, 0.85) + offset (0, 0, 0.14); the nut is 3 cm off in x and 4 cm in z: |P_e| = 5 cm.
    let (r, ok) = evaluate(&s, &nut_q([0.0; 3], [0.26, 0.10, 1.03], 0.0)).unwrap();
    assert_relative_eq!(r, -2.0 * 9e-4 - 1.0 * 16e-4 - 0.05, epsilon = 1e-12);
    assert!(!ok);
    let over = |yaw: f64| evaluate(&s, &nut_q([0.0; 3], [0.232, 0.10, 0.99], yaw)).unwrap().1;
    assert!(over(PI / 2.0 + 0.1), "0.1 rad off square, modulo the quarter turn");
    assert!(!over(0.2), "0.2 rad > 0.15");
    assert!(!over(PI / 4.0), "diagonal");
}

#[test]
fn assembly_nut_tilt_cost_and_level_success_extensions() {
    let mut s = skill(TaskKind::NutRound, "assemble");
    if let Skill::Learned(LearnedSkill::Assemble(a)) = &mut s {
        a.k_tilt = -2.0;
        a.success_tilt = Some(0.3);
    }
    // The nut exactly at its target (the peg origin), pitched about x by `tilt`: 1 - cos tilt costs
    // 2 (1 - cos 0.2) = 0.0398673 at 0.2 rad; 0.4 rad fails the 0.3 rad level test.
    let tilted = |tilt: f64| {
        let mut q = nut_q([0.0; 3], [0.23, 0.10, 0.85], 0.0);
        if let Objects::Nut { nut, .. } = &mut q.objects {
            nut.quat = [(tilt / 2.0).cos(), (tilt / 2.0).sin(), 0.0, 0.0];
        }
        evaluate(&s, &q).unwrap()
    };
    let (r, ok) = tilted(0.2);
    assert_relative_eq!(r, -2.0 * (1.0 - 0.2f64.cos()), epsilon = 1e-12);
    assert!(ok);
    assert!(!tilted(0.4).1, "0.4 rad > 0.3");
    assert_relative_eq!(tilted(0.0).0, 0.0, epsilon = 1e-15);
    if let Skill::Learned(LearnedSkill::Assemble(a)) = &mut s {
        a.success_speed = Some(0.03);
    }
    let moving = |v: [f64; 3]| {
        let mut q = nut_q([0.0; 3], [0.23, 0.10, 0.85], 0.0);
        if let Objects::Nut { nut_vel, .. } = &mut q.objects {
            *nut_vel = v;
        }
        evaluate(&s, &q).unwrap().1
    };
    assert!(moving([0.02, 0.0, -0.02]), "|v| = 0.028 m/s < 0.03");
    assert!(!moving([0.03, 0.0, -0.01]), "|v| = 0.032 m/s");
}

#[test]
fn stacked_put_check() {
    let s = skill(TaskKind::Stack, "put");
    let stacked = |dx: f64, dz: f64, grasping: bool| Quantities {
        ee: ee([0.0; 3], [0.0; 3]),
        objects: Objects::Stack {
            block: Pose { pos: [dx, 0.0, 0.825 + 0.045 + dz], quat: [1.0, 0.0, 0.0, 0.0] },
            base: Pose { pos: [0.0, 0.0, 0.825], quat: [1.0, 0.0, 0.0, 0.0] },
        },
        scene: Default::default(),
        grasping,
        actuator_force_abs_sum: 0.0,
    };
    let Skill::Scripted(ScriptedSkill::Put(p)) = &s else { panic!() };
    assert!(put_success(p, &stacked(0.005, 0.001, false), 0.8, (0.02, 0.025)));
    assert!(!put_success(p, &stacked(0.005, 0.001, true), 0.8, (0.02, 0.025)), "still held");
    assert!(!put_success(p, &stacked(0.03, 0.0, false), 0.8, (0.02, 0.025)), "off the base");
    assert!(!put_success(p, &stacked(0.0, -0.045, false), 0.8, (0.02, 0.025)), "beside, not on top");
}

#[test]
fn skills_that_do_not_fit_the_scene_are_refused() {
    let turn = skill(TaskKind::Door, "turn");
    assert!(evaluate(&turn, &nut_q([0.0; 3], [0.0; 3], 0.0)).is_none());
}


#[test]
fn finger_orientation_turn_squares_the_fingers_to_the_line_between_the_cubes() {
    // B lies along +x from A, so square fingers close along y.
    let q = stack_q([0.1, 0.0, 0.82], [0.2, 0.0, 0.825]);
    assert_relative_eq!(fingers_across_turn(&q, [0.0, 1.0]).unwrap(), 0.0, epsilon = 1e-12);
    assert_relative_eq!(fingers_across_turn(&q, [0.0, -2.0]).unwrap(), 0.0, epsilon = 1e-12);
    assert_relative_eq!(fingers_across_turn(&q, [1.0, 1.0]).unwrap(), PI / 4.0, epsilon = 1e-12);
    assert_relative_eq!(fingers_across_turn(&q, [-1.0, 1.0]).unwrap(), -PI / 4.0, epsilon = 1e-12);
    // Fingers pointing at B: a quarter turn (either way; the range is (-pi/2, pi/2]).
    assert_relative_eq!(fingers_across_turn(&q, [1.0, 0.0]).unwrap(), PI / 2.0, epsilon = 1e-12);
    // B diagonally behind A (line at -135 deg): square fingers lie at -45 deg (or 135 deg).
    let diagonal = stack_q([0.0, 0.0, 0.82], [-0.05, -0.05, 0.825]);
    assert_relative_eq!(fingers_across_turn(&diagonal, [1.0, 0.0]).unwrap(), -PI / 4.0, epsilon = 1e-12);
    assert!(fingers_across_turn(&nut_q([0.0; 3], [0.0; 3], 0.0), [1.0, 0.0]).is_none(), "no cubes");
}

#[test]
fn finger_orientation_is_validated_and_fits_only_the_stack() {
    let orient = OrientSkill { steps: 20, kp: 1000.0, kd: 40.0, joint_margin: 0.1 };
    assert!(Skill::Scripted(ScriptedSkill::Orient(orient.clone())).validate().is_ok());
    assert!(Skill::Scripted(ScriptedSkill::Orient(OrientSkill { steps: 0, ..orient.clone() })).validate().unwrap_err().contains("steps"));
    assert!(Skill::Scripted(ScriptedSkill::Orient(OrientSkill { kp: 0.0, ..orient.clone() })).validate().unwrap_err().contains("kp"));
    assert!(Skill::Scripted(ScriptedSkill::Orient(OrientSkill { joint_margin: f64::NAN, ..orient.clone() })).validate().unwrap_err().contains("joint_margin"));
    let skill = Skill::Scripted(ScriptedSkill::Orient(orient));
    assert!(!skill.is_learned());
    assert!(skill.applies_to(&stack_q([0.0; 3], [0.1, 0.0, 0.0])));
    assert!(!skill.applies_to(&nut_q([0.0; 3], [0.0; 3], 0.0)));
}

#[test]
fn assembly_clearance_shaping_costs_height_below_the_peg_top_only_off_axis() {
    use skillchain_tasks::skills::Clearance;
    let mut s = skill(TaskKind::NutRound, "assemble");
    if let Skill::Learned(LearnedSkill::Assemble(a)) = &mut s {
        a.clearance = Some(Clearance { k: -1.0, height: 0.12, radius: 0.01, ramp: None });
    }
    // Peg origin (0.23, 0.10, 0.85): clearance height 0.97. A nut 0.2 m off in x at z = 0.87 is 0.1 m
    // below it: Eq. 11 gives -2 * 0.04 - 1 * 4e-4, the clearance -1 * 0.1.
    let (r, _) = evaluate(&s, &nut_q([0.0; 3], [0.43, 0.10, 0.87], 0.0)).unwrap();
    assert_relative_eq!(r, -2.0 * 0.04 - 4e-4 - 0.1, epsilon = 1e-12);
    // Above the clearance height the term is 0.
    let (r, _) = evaluate(&s, &nut_q([0.0; 3], [0.43, 0.10, 0.99], 0.0)).unwrap();
    assert_relative_eq!(r, -2.0 * 0.04 - 0.0196, epsilon = 1e-12);
    // Over the peg's axis (8 mm off, inside the 1 cm radius) the nut may go down: only Eq. 11 remains.
    let (r, ok) = evaluate(&s, &nut_q([0.0; 3], [0.238, 0.10, 0.85], 0.0)).unwrap();
    assert_relative_eq!(r, -2.0 * 6.4e-5, epsilon = 1e-12);
    assert!(ok);
    // The step into the column over the peg raises the reward.
    let (outside, _) = evaluate(&s, &nut_q([0.0; 3], [0.241, 0.10, 0.90], 0.0)).unwrap();
    let (inside, _) = evaluate(&s, &nut_q([0.0; 3], [0.239, 0.10, 0.90], 0.0)).unwrap();
    assert!(inside > outside, "{inside} > {outside}");
    if let Skill::Learned(LearnedSkill::Assemble(a)) = &mut s {
        a.clearance = Some(Clearance { k: 1.0, height: 0.12, radius: 0.01, ramp: None });
    }
    assert!(s.validate().unwrap_err().contains("clearance.k"));
}

#[test]
fn assembly_clearance_ramp_lowers_the_clearance_height_away_from_the_peg() {
    use skillchain_tasks::skills::Clearance;
    let c = Clearance { k: -10.0, height: 0.13, radius: 0.006, ramp: Some(0.156) };
    let peg = [0.23, 0.10, 0.85];
    // 8.1 cm off the axis (half way between 0.6 and 15.6 cm): clearance height 0.065 over the origin; a
    // nut 2 cm over it is 4.5 cm below, costing -10 * 0.045.
    assert_relative_eq!(c.reward(&[0.311, 0.10, 0.87], &peg), -0.45, epsilon = 1e-12);
    // Just outside the inner radius (6.1 mm) nearly the full height: 0.13 * 14.99 / 15.
    assert_relative_eq!(c.reward(&[0.2361, 0.10, 0.87], &peg), -10.0 * (0.13 * 0.1499 / 0.15 - 0.02), epsilon = 1e-9);
    // Beyond the ramp, and inside the radius, nothing.
    assert_eq!(c.reward(&[0.40, 0.10, 0.86], &peg), 0.0);
    assert_eq!(c.reward(&[0.235, 0.10, 0.86], &peg), 0.0);
    // Rising and nearing both pay: the term's slope points up and in.
    assert!(c.reward(&[0.311, 0.10, 0.88], &peg) > c.reward(&[0.311, 0.10, 0.87], &peg));
    let mut s = skill(TaskKind::NutSquare, "assemble");
    if let Skill::Learned(LearnedSkill::Assemble(a)) = &mut s {
        a.clearance = Some(Clearance { ramp: Some(0.005), ..c });
    }
    assert!(s.validate().unwrap_err().contains("clearance.ramp"));
}

#[test]
fn assembly_approach_measures_the_distance_term_over_the_peg_top() {
    use skillchain_tasks::skills::Approach;
    let a = Approach { height: 0.14, radius: 0.006 };
    let peg = [0.23, 0.10, 0.85];
    // 20 cm off the axis, 2 cm over the origin: to V = (0.23, 0.10, 0.99), then 0.14 down to the origin.
    assert_relative_eq!(a.distance(&[0.43, 0.10, 0.87], &peg, &peg), (0.04f64 + 0.0144).sqrt() + 0.14, epsilon = 1e-12);
    // In the column (3 mm off the axis) the straight line: sqrt(9e-6 + 0.05^2).
    assert_relative_eq!(a.distance(&[0.233, 0.10, 0.90], &peg, &peg), (9e-6f64 + 0.0025).sqrt(), epsilon = 1e-12);
    // Off the axis, rising shortens the way (the straight line would prefer sinking toward the origin).
    assert!(a.distance(&[0.33, 0.10, 0.90], &peg, &peg) < a.distance(&[0.33, 0.10, 0.86], &peg, &peg));
    // Leaving the column below V costs the climb back: 2 x (V - z) more at 5 cm under V.
    let inside = a.distance(&[0.235, 0.10, 0.94], &peg, &peg);
    let outside = a.distance(&[0.237, 0.10, 0.94], &peg, &peg);
    assert_relative_eq!(outside - inside, 0.1, epsilon = 1e-3);
    // At V's height the step into the column is about the radius, the level way to V (7 mm off: 0.147;
    // 5 mm off: 0.1401), not the climb.
    let step = a.distance(&[0.237, 0.10, 0.99], &peg, &peg) - a.distance(&[0.235, 0.10, 0.99], &peg, &peg);
    assert!(step > 0.0 && step < 0.007, "{step}");
    // In the skill it replaces the straight line of the k_distance term: Eq. 11 -2 * 0.04 - 4e-4, then -1 x the way.
    let mut s = skill(TaskKind::NutRound, "assemble");
    if let Skill::Learned(LearnedSkill::Assemble(x)) = &mut s {
        x.k_distance = -1.0;
        x.approach = Some(a);
    }
    let (r, _) = evaluate(&s, &nut_q([0.0; 3], [0.43, 0.10, 0.87], 0.0)).unwrap();
    assert_relative_eq!(r, -2.0 * 0.04 - 4e-4 - ((0.0544f64).sqrt() + 0.14), epsilon = 1e-12);
    if let Skill::Learned(LearnedSkill::Assemble(x)) = &mut s {
        x.k_distance = 0.0;
    }
    assert!(s.validate().unwrap_err().contains("approach"), "without k_distance it would do nothing");
    if let Skill::Learned(LearnedSkill::Assemble(x)) = &mut s {
        x.k_distance = -1.0;
        x.approach = Some(Approach { radius: -0.01, ..a });
    }
    assert!(s.validate().unwrap_err().contains("approach.radius"));
}

#[test]
fn hand_over_facts_measure_the_end_state_against_the_stage_target() {
    use skillchain_tasks::diagnose::facts;
    let s = skill(TaskKind::NutRound, "assemble");
    // Peg at (0.23, 0.10, 0.85): a nut 3 cm off in x, 4 cm in y and 2 cm up, pitched 0.3 rad.
    let mut q = nut_q([0.0; 3], [0.26, 0.14, 0.87], 0.0);
    if let Objects::Nut { nut, .. } = &mut q.objects {
        nut.quat = [(0.15f64).cos(), (0.15f64).sin(), 0.0, 0.0];
    }
    let f: std::collections::HashMap<_, _> = facts(&s, &q).into_iter().collect();
    assert_relative_eq!(f["nut_xy_to_peg_m"], 0.05, epsilon = 1e-12);
    assert_relative_eq!(f["nut_z_above_peg_origin_m"], 0.02, epsilon = 1e-12);
    assert_relative_eq!(f["nut_tilt_rad"], 0.3, epsilon = 1e-9);
    assert_eq!(f["grasping"], 0.0);
    let reach = skill(TaskKind::Door, "reach");
    let f: std::collections::HashMap<_, _> = facts(&reach, &door_q([0.03, 0.04, 1.0], [0.0, 0.0, 0.9], 0.0, 0.0)).into_iter().collect();
    assert_relative_eq!(f["xy_error_m"], 0.05, epsilon = 1e-12);
    assert_relative_eq!(f["z_error_m"], 0.1 - reach_offset_z(&reach), epsilon = 1e-12);
}

fn reach_offset_z(s: &Skill) -> f64 {
    match s {
        Skill::Learned(LearnedSkill::Reach(r)) => r.offset[2],
        _ => 0.0,
    }
}

#[test]
fn every_skill_kind_is_learned_or_scripted_by_its_type_and_round_trips_through_its_config_form() {
    let learned_kinds = ["reach", "turn", "align", "assemble", "staged"];
    let mut seen = std::collections::BTreeSet::new();
    let chains = TaskKind::ALL.into_iter().flat_map(default_chain);
    let extra = [
        Skill::Scripted(ScriptedSkill::Orient(OrientSkill { steps: 5, kp: 100.0, kd: 10.0, joint_margin: 0.1 })),
        Skill::Learned(LearnedSkill::Staged(skillchain_tasks::end_to_end::StagedReward::Door(Default::default()))),
    ];
    for skill in chains.map(|s| s.skill).chain(extra) {
        let value = serde_json::to_value(&skill).unwrap();
        assert_eq!(value["kind"], skill.kind(), "{skill:?}");
        assert_eq!(skill.is_learned(), learned_kinds.contains(&skill.kind()), "{}", skill.kind());
        assert_eq!(serde_json::from_value::<Skill>(value).unwrap(), skill);
        seen.insert(skill.kind());
    }
    assert_eq!(seen.len(), 8, "the default chains and the extras cover eight kinds: {seen:?}");
    let err = serde_json::from_value::<Skill>(serde_json::json!({"kind": "wave"})).unwrap_err().to_string();
    assert!(err.contains("unknown variant `wave`") && err.contains("reach") && err.contains("put"), "{err}");
}

#[test]
fn reward_terms_are_the_named_parts_of_the_reward_and_sum_to_it() {
    let mut s = skill(TaskKind::Door, "reach");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut s {
        r.k_distance = -1.5;
    }
    let Skill::Learned(l) = &s else { panic!("reach is learned") };
    assert_eq!(l.term_names(), ["position", "distance", "tilt", "held_xy"]);
    let q = door_q([0.0; 3], [0.1, 0.2, -0.05], 0.0, 0.0);
    let mut terms = [f64::NAN; 4];
    l.terms(&q, &mut terms);
    // Eq. 9's quadratic -0.095 (above), the linear -1.5 |P_e|, and no tilt cost (weight 0).
    assert_relative_eq!(terms[0], -0.095, epsilon = 1e-12);
    assert_relative_eq!(terms[1], -1.5 * 0.0525f64.sqrt(), epsilon = 1e-12);
    assert_eq!(terms[2..], [0.0, 0.0]);
    assert_relative_eq!(terms.iter().sum::<f64>(), evaluate(&s, &q).unwrap().0, epsilon = 1e-12);

    let mut a = skill(TaskKind::NutRound, "assemble");
    if let Skill::Learned(LearnedSkill::Assemble(x)) = &mut a {
        x.clearance = Some(skillchain_tasks::skills::Clearance { k: -2.0, height: 0.13, radius: 0.01, ramp: None });
        x.k_orientation = -1.0;
    }
    let Skill::Learned(l) = &a else { panic!("assemble is learned") };
    // Nut 10 cm beside the peg, 5 cm above its origin: clearance -2 * (0.13 - 0.05) = -0.16.
    let q = nut_q([0.0; 3], [0.33, 0.10, 0.90], 0.5);
    let mut terms = [f64::NAN; 5];
    l.terms(&q, &mut terms);
    assert_relative_eq!(terms[0], -2.0 * 0.01 - 1.0 * 0.0025, epsilon = 1e-12);
    assert_relative_eq!(terms[1], -0.25, epsilon = 1e-12);
    assert_relative_eq!(terms[4], -0.16, epsilon = 1e-12);
    assert_relative_eq!(terms.iter().sum::<f64>(), evaluate(&a, &q).unwrap().0, epsilon = 1e-12);
}

