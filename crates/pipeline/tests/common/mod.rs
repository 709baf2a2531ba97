//! Scene set-ups shared by the pipeline tests.
use skillchain_tasks::task::ObjectHandles;
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

/// The stack scene at reset seed 3 with cube A (4 cm) floating level between the half-open fingers at the
/// reset pose, each pad 1 mm from it; also returns cube A's handles.
pub fn cube_between_the_fingers() -> (TaskEnv, skillchain_tasks::task::StackHandles) {
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    env.reset(3);
    env.sim_mut().set_gripper(0.021);
    let ObjectHandles::Stack(h) = env.objects().clone() else { panic!("stack scene") };
    let p = env.sim().grip_pos();
    env.sim_mut().data_mut().qpos_mut()[h.cube_a.qpos..h.cube_a.qpos + 7].copy_from_slice(&[p[0], p[1], p[2], 1.0, 0.0, 0.0, 0.0]);
    env.sim_mut().forward();
    (env, h)
}
