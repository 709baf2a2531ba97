//! The task scenes, embedded in the binary (they `<include>` the robot files of the sim crate).
use skillchain_sim::assets::MjcfFile;

/// Task MJCF files: (file name, contents).
pub const TASK_FILES: &[MjcfFile] = &[
    ("pegs.xml", include_str!("../../../assets/mjcf/pegs.xml")),
    ("door.xml", include_str!("../../../assets/mjcf/door.xml")),
    ("stack.xml", include_str!("../../../assets/mjcf/stack.xml")),
    ("nut_square.xml", include_str!("../../../assets/mjcf/nut_square.xml")),
    ("nut_round.xml", include_str!("../../../assets/mjcf/nut_round.xml")),
];
