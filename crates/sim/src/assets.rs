//! Embedded MJCF: the Panda model and the shared scene settings, plus a compiler for scenes assembled from
//! embedded parts with `<include>` (MuJoCo resolves the includes through a virtual file system). The task
//! scenes themselves belong to the tasks crate and are passed in as extra files.
use crate::error::SimError;
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::MjVfs;

/// An MJCF file held in memory: (file name, contents).
pub type MjcfFile = (&'static str, &'static str);

/// The robot and the shared scene settings: include them as `panda.xml` and `common.xml`.
pub const ROBOT_FILES: &[MjcfFile] = &[
    ("common.xml", include_str!("../../../assets/mjcf/common.xml")),
    ("panda.xml", include_str!("../../../assets/mjcf/panda.xml")),
];

/// A minimal scene (floor + robot), used by the simulation tests and benchmarks.
pub const ROBOT_ONLY_SCENE: MjcfFile =
    ("robot_only.xml", "<mujoco><include file=\"common.xml\"/><include file=\"panda.xml\"/></mujoco>");

/// Compiles `scene_file`, which must be one of `files` or [`ROBOT_FILES`]/[`ROBOT_ONLY_SCENE`]. The files
/// are (name, contents) pairs; they need not be embedded (a task may write its configured values into one).
///
/// # Errors
/// [`SimError::Compile`] when the file is unknown or MuJoCo rejects it.
pub fn compile_scene(scene_file: &str, files: &[(&str, &str)]) -> Result<MjModel, SimError> {
    let compile_err = |message: String| SimError::Compile { scene: scene_file.to_string(), message };
    let all: Vec<(&str, &str)> = ROBOT_FILES.iter().chain(files).copied().chain([ROBOT_ONLY_SCENE]).collect();
    if !all.iter().any(|(name, _)| *name == scene_file) {
        return Err(compile_err("not an embedded scene file".into()));
    }
    let mut vfs = MjVfs::new();
    for (name, text) in &all {
        vfs.add_from_buffer(name, text.as_bytes()).map_err(|e| compile_err(e.to_string()))?;
    }
    MjModel::from_xml_vfs(scene_file, &vfs).map_err(|e| compile_err(e.to_string()))
}

/// Writes the compiled scene as one self-contained MJCF file (no includes), loadable by MuJoCo's own
/// Python compiler and viewer.
///
/// # Errors
/// [`SimError::Compile`] or [`SimError::Io`].
pub fn export_scene(scene_file: &str, files: &[(&str, &str)], out: &std::path::Path) -> Result<(), SimError> {
    let model = compile_scene(scene_file, files)?;
    let io_err = |source| SimError::Io { path: out.display().to_string(), source };
    let tmp = out.with_extension("xml.tmp");
    // Opened here first so that a missing directory or a permission problem is reported with the OS's
    // own reason (MuJoCo's writer only says "File not found").
    std::fs::File::create(&tmp).map_err(io_err)?;
    let saved = model.save_last_xml(&tmp).map_err(|e| io_err(std::io::Error::other(e.to_string()))).and_then(|()| std::fs::rename(&tmp, out).map_err(io_err));
    if saved.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    saved
}
