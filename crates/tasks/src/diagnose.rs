//! Hand-over facts: the few numbers that say how close a stage's end state came to its success test, named,
//! for `eval --json` to summarise over the episodes in which the stage failed.
use crate::quantities::{Objects, Quantities};
use crate::skills::{align_errors_sq, up_axis_cosine, LearnedSkill, Skill};

/// Named facts of the state `q` as stage `skill` sees it (distances in m, angles in rad, flags 0/1).
pub fn facts(skill: &Skill, q: &Quantities) -> Vec<(&'static str, f64)> {
    let grasping = ("grasping", f64::from(u8::from(q.grasping)));
    match (skill, &q.objects) {
        (Skill::Learned(LearnedSkill::Reach(s)), _) => match s.target_point(q) {
            Some(t) => vec![
                ("xy_error_m", (q.ee.pos[0] - t[0]).hypot(q.ee.pos[1] - t[1])),
                ("z_error_m", q.ee.pos[2] - t[2]),
                ("hand_speed_m_s", q.ee.speed),
                grasping,
            ],
            None => vec![],
        },
        (Skill::Learned(LearnedSkill::Turn(s)), Objects::Door { hinge, latch, .. }) => vec![("hinge_rad", *hinge), ("latch_rad", *latch), ("target_rad", s.target), grasping],
        (Skill::Learned(LearnedSkill::Align(s)), _) => {
            let Some([p, y]) = align_errors_sq(q) else { return vec![] };
            let mut facts = vec![("pitch_error_rad", p.sqrt()), ("yaw_error_rad", y.sqrt())];
            facts.extend(s.hold.and_then(|h| h.distance(q)).map(|d| ("hold_distance_m", d)));
            facts
        }
        (_, Objects::Nut { nut, peg_pos, .. }) => vec![
            ("nut_xy_to_peg_m", (nut.pos[0] - peg_pos[0]).hypot(nut.pos[1] - peg_pos[1])),
            ("nut_z_above_peg_origin_m", nut.pos[2] - peg_pos[2]),
            ("nut_tilt_rad", up_axis_cosine(&nut.quat).clamp(-1.0, 1.0).acos()),
            grasping,
        ],
        (_, Objects::Stack { block, base }) => vec![
            ("block_xy_to_base_m", (block.pos[0] - base.pos[0]).hypot(block.pos[1] - base.pos[1])),
            ("block_z_above_base_m", block.pos[2] - base.pos[2]),
            grasping,
        ],
        (_, Objects::Door { hinge, latch, .. }) => vec![("hinge_rad", *hinge), ("latch_rad", *latch), grasping],
    }
}
