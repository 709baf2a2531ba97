//! Running stages: a learned policy acting deterministically, or the scripted grasp and put; and whole
//! chains stage after stage, each starting from the state the previous one ended in.
use skillchain_rl::Policy;
use skillchain_sim::{ik, math, JointImpedance, SimError};
use skillchain_tasks::chains::{GripperMode, StageConfig};
use skillchain_tasks::objects::ObjectHandles;
use skillchain_tasks::quantities::{Objects, Pose, Quantities};
use skillchain_tasks::skills::{evaluate, put_success, GraspSkill, PutSkill, Skill};
use skillchain_tasks::TaskEnv;

/// How one stage ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StageOutcome {
    pub success: bool,
    /// Control steps used.
    pub steps: usize,
    /// The physics diverged (counted; the stage failed).
    pub unstable: bool,
}

/// How a learned stage runs when chained: its horizon, whether it hands over at success
/// (`training.horizon`, `training.terminate_on_success`), and whether it acts with the policy's mean
/// (deterministic, the default) or samples from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StageLimits {
    pub horizon: usize,
    pub stop_on_success: bool,
    pub deterministic: bool,
}

impl StageLimits {
    /// The limits a run configuration sets, acting deterministically.
    pub fn of(training: &crate::config::TrainingConfig) -> Self {
        Self { horizon: training.horizon, stop_on_success: training.terminate_on_success, deterministic: true }
    }
}

/// Called after every control step with the stage index and the step within the stage (for rendering).
pub type StepHook<'a> = &'a mut dyn FnMut(&mut TaskEnv, usize, usize);

/// Index of the gripper channel in the 8-D action.
pub const GRIPPER: usize = 7;

/// Width of a learned stage's policy output: 8 when it drives the gripper, 7 when the stage holds it.
pub fn policy_action_dim(mode: GripperMode) -> usize {
    if mode == GripperMode::Policy { GRIPPER + 1 } else { GRIPPER }
}

/// Applies a learned stage's gripper mode to the policy's gripper output (ignored unless `Policy`).
pub fn gripper_channel(mode: GripperMode, policy_value: f64) -> f64 {
    match mode {
        GripperMode::Policy => policy_value,
        GripperMode::Open => -1.0,
        GripperMode::Closed => 1.0,
    }
}

fn step_or_unstable(env: &mut TaskEnv, action: &[f64]) -> Result<bool, SimError> {
    match env.step(action) {
        Ok(()) => Ok(true),
        Err(SimError::Unstable { .. }) => Ok(false),
        Err(e) => Err(e),
    }
}

/// Runs a learned stage for at most `limits.horizon` steps, stopping at success when
/// `limits.stop_on_success`.
///
/// # Errors
/// Simulation errors other than instability (which is reported in the outcome).
pub fn run_learned(
    env: &mut TaskEnv,
    stage: &StageConfig,
    policy: &mut Policy,
    limits: StageLimits,
    hook: &mut dyn FnMut(&mut TaskEnv, usize),
) -> Result<StageOutcome, SimError> {
    let StageLimits { horizon, stop_on_success, deterministic } = limits;
    let mut obs = Vec::with_capacity(env.task().obs_dim());
    let mut act = vec![0.0f32; policy.meta().act_dim];
    let mut a = [0.0f64; GRIPPER + 1];
    let mut success = false;
    let mut q = env.quantities();
    for t in 0..horizon {
        env.observe_into(&q, &mut obs);
        policy.act_into(&obs, deterministic, &mut act);
        for (dst, &v) in a.iter_mut().zip(&act) {
            *dst = v as f64;
        }
        let policy_gripper = act.get(GRIPPER).map_or(0.0, |&v| v as f64);
        a[GRIPPER] = gripper_channel(stage.gripper, policy_gripper);
        if !step_or_unstable(env, &a)? {
            return Ok(StageOutcome { success: false, steps: t + 1, unstable: true });
        }
        hook(env, t);
        // Read once per step: for the success check now and for the next observation.
        q = env.quantities();
        success = evaluate(&stage.skill, &q).is_some_and(|(_, s)| s);
        if success && stop_on_success {
            return Ok(StageOutcome { success, steps: t + 1, unstable: false });
        }
    }
    Ok(StageOutcome { success, steps: horizon, unstable: false })
}

/// What the arm does during a scripted phase (on top of bias compensation).
#[derive(Debug, Clone, Copy)]
enum ArmHold {
    /// Zero torque: the joint damping brakes the arm.
    Free,
    /// One joint (0-based) at a fixed action.
    Joint(usize, f64),
    /// Joint-space PD to a pose: (pose, kp N m/rad, kd N m s/rad), computed once per control step as an
    /// action (what the put's `hold_kp`/`hold_kd` were tuned with); the lowering instead uses the
    /// simulation's per-substep [`JointImpedance`].
    Pose([f64; GRIPPER], f64, f64),
}

/// The 8-D action of one scripted step.
fn hold_action(env: &TaskEnv, arm: ArmHold, gripper: f64) -> [f64; GRIPPER + 1] {
    let mut a = [0.0; GRIPPER + 1];
    a[GRIPPER] = gripper;
    match arm {
        ArmHold::Free => {}
        ArmHold::Joint(j, v) => a[j] = v,
        ArmHold::Pose(q0, kp, kd) => {
            let (q, qd, scale) = (env.sim().arm_q(), env.sim().arm_qd(), &env.config().controller.torque_scale);
            for i in 0..GRIPPER {
                a[i] = ((kp * (q0[i] - q[i]) - kd * qd[i]) / scale[i]).clamp(-1.0, 1.0);
            }
        }
    }
    a
}

/// Runs `arm` with a fixed gripper command for `steps`; `Some(steps run)` if the physics diverged.
fn hold(env: &mut TaskEnv, gripper: f64, arm: ArmHold, steps: usize, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    for t in 0..steps {
        let a = hold_action(env, arm, gripper);
        if !step_or_unstable(env, &a)? {
            return Ok(Some(t0 + t + 1));
        }
        hook(env, t0 + t);
    }
    Ok(None)
}

/// The put's lowering: the grip site goes `lower_distance` straight down over `lower_steps`
/// (`follow_line`); `Some(steps run)` if the physics diverged.
fn lower(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    follow_line(env, [0.0, 0.0, -s.lower_distance], s.lower_steps, (s.lower_kp, s.lower_kd, 1.0), t0, hook)
}

/// The put's centring: over `centre_steps` the hand moves horizontally by the held object's offset from
/// where it is placed (cube B's axis, the peg's), so that the object rather than the grip site is over
/// it; `Some(steps run)` if the physics diverged.
fn centre(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let Some((object, target)) = placed_object(&env.quantities()) else { return Ok(None) };
    follow_line(env, [target[0] - object.pos[0], target[1] - object.pos[1], 0.0], s.centre_steps, (s.lower_kp, s.lower_kd, 1.0), t0, hook)
}

/// The grip site follows the straight line from where it is to `delta` away at a constant rate over
/// `steps`, each step's joint target one damped least-squares IK step from the current pose to the line
/// (orientation kept), tracked by the joint impedance `(kp, kd)` evaluated every substep, with the given
/// gripper command; `Some(steps run)` if the physics diverged.
fn follow_line(env: &mut TaskEnv, delta: [f64; 3], steps: usize, (kp, kd, gripper): (f64, f64, f64), t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let (start, orientation) = (env.sim().grip_pos(), env.sim().grip_mat());
    for t in 0..steps {
        let f = (t + 1) as f64 / steps as f64;
        let (p, rot) = (env.sim().grip_pos(), ik::rotation_error(&orientation, &env.sim().grip_mat()));
        let twist = [start[0] + f * delta[0] - p[0], start[1] + f * delta[1] - p[1], start[2] + f * delta[2] - p[2], rot[0], rot[1], rot[2]];
        if !track_twist(env, &twist, (kp, kd, gripper))? {
            return Ok(Some(t0 + t + 1));
        }
        hook(env, t0 + t);
    }
    Ok(None)
}

/// One control step towards the grip-site `twist` (linear m, rotation vector rad): a damped least-squares
/// IK step gives the joint target, which the joint impedance `(kp, kd)` tracks every substep with the
/// given gripper command; false if the physics diverged.
fn track_twist(env: &mut TaskEnv, twist: &[f64; 6], (kp, kd, gripper): (f64, f64, f64)) -> Result<bool, SimError> {
    let (q, dq) = (env.sim().arm_q(), ik::dls_step(&env.sim().grip_jacobian(), twist, ik::DAMPING));
    match env.step_impedance(JointImpedance { target: std::array::from_fn(|i| q[i] + dq[i]), kp, kd }, gripper) {
        Ok(()) => Ok(true),
        Err(SimError::Unstable { .. }) => Ok(false),
        Err(e) => Err(e),
    }
}

/// The put's levelling: over `level_steps` the hand turns, rigidly with the object it holds, about the
/// object's centre by the rotation that brings the object's z axis to vertical; each step's joint target
/// is one damped least-squares IK step to the interpolated hand pose, tracked by the lowering's
/// impedance; `Some(steps run)` if the physics diverged. Does nothing for an object already level.
fn level(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let Some((object, _)) = placed_object(&env.quantities()) else { return Ok(None) };
    let (hand_pos, hand_mat, object_mat) = (env.sim().grip_pos(), env.sim().grip_mat(), math::quat_to_mat(&object.quat));
    let up = [object_mat[2], object_mat[5], object_mat[8]];
    let axis = [up[1], -up[0], 0.0]; // up x world z
    let norm = axis[0].hypot(axis[1]);
    if s.level_steps == 0 || norm < 1e-9 {
        return Ok(None);
    }
    let (axis, angle) = ([axis[0] / norm, axis[1] / norm, 0.0], up[2].clamp(-1.0, 1.0).acos());
    let arm = std::array::from_fn(|i| hand_pos[i] - object.pos[i]);
    for t in 0..s.level_steps {
        let turn = math::axis_angle_mat(&axis, angle * (t + 1) as f64 / s.level_steps as f64);
        let (goal_mat, lever) = (math::mat_mul(&turn, &hand_mat), math::mat_vec(&turn, &arm));
        let (p, rot) = (env.sim().grip_pos(), ik::rotation_error(&goal_mat, &env.sim().grip_mat()));
        let twist = [object.pos[0] + lever[0] - p[0], object.pos[1] + lever[1] - p[1], object.pos[2] + lever[2] - p[2], rot[0], rot[1], rot[2]];
        if !track_twist(env, &twist, (s.lower_kp, s.lower_kd, 1.0))? {
            return Ok(Some(t0 + t + 1));
        }
        hook(env, t0 + t);
    }
    Ok(None)
}

/// The object a put places (the nut, or cube A) and where it goes (the peg's centre, cube B's); `None`
/// for the door.
fn placed_object(q: &Quantities) -> Option<(Pose, [f64; 3])> {
    match &q.objects {
        Objects::Nut { nut, peg_pos, .. } => Some((nut.clone(), *peg_pos)),
        Objects::Stack { block, base } => Some((block.clone(), base.pos)),
        Objects::Door { .. } => None,
    }
}

/// Scripted grasp: close the gripper while holding the arm; success when both pads touch the object.
///
/// # Errors
/// Simulation errors other than instability.
pub fn run_grasp(env: &mut TaskEnv, s: &GraspSkill, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<StageOutcome, SimError> {
    let unstable = |steps| Ok(StageOutcome { success: false, steps, unstable: true });
    if let Some(steps) = hold(env, -1.0, ArmHold::Free, s.settle_steps, 0, hook)? {
        return unstable(steps);
    }
    if s.centre_steps > 0 {
        let (point, p) = (grasp_point(&env.quantities()), env.sim().grip_pos());
        let delta = [point[0] - p[0], point[1] - p[1], point[2] - p[2]];
        if let Some(steps) = follow_line(env, delta, s.centre_steps, (s.centre_kp, s.centre_kd, -1.0), s.settle_steps, hook)? {
            return unstable(steps);
        }
    }
    let closing = s.settle_steps + s.centre_steps;
    if let Some(steps) = hold(env, 1.0, ArmHold::Free, s.close_steps, closing, hook)? {
        return unstable(steps);
    }
    Ok(StageOutcome { success: env.quantities().grasping, steps: closing + s.close_steps, unstable: false })
}

/// Where a grasp closes: the door handle, cube A's centre, the nut handle.
fn grasp_point(q: &Quantities) -> [f64; 3] {
    match &q.objects {
        Objects::Door { handle_pos, .. } | Objects::Nut { handle_pos, .. } => *handle_pos,
        Objects::Stack { block, .. } => block.pos,
    }
}

/// Scripted put: hold still (gripper closed), level the object, centre it over its target, lower straight
/// down, open, back away with one joint, then check the placed state.
///
/// # Errors
/// Simulation errors other than instability.
pub fn run_put(env: &mut TaskEnv, s: &PutSkill, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<StageOutcome, SimError> {
    let total = s.settle_steps + s.level_steps + s.centre_steps + s.lower_steps + s.open_steps + s.retreat_steps;
    let unstable = |steps| Ok(StageOutcome { success: false, steps, unstable: true });
    let held = s.hold_kp > 0.0 || s.hold_kd > 0.0;
    let still = |env: &TaskEnv| if held { ArmHold::Pose(env.sim().arm_q(), s.hold_kp, s.hold_kd) } else { ArmHold::Free };
    if let Some(steps) = hold(env, 1.0, still(env), s.settle_steps, 0, hook)? {
        return unstable(steps);
    }
    if let Some(steps) = level(env, s, s.settle_steps, hook)? {
        return unstable(steps);
    }
    let levelled = s.settle_steps + s.level_steps;
    if let Some(steps) = centre(env, s, levelled, hook)? {
        return unstable(steps);
    }
    let centred = levelled + s.centre_steps;
    if let Some(steps) = lower(env, s, centred, hook)? {
        return unstable(steps);
    }
    let (lowered, opened) = (centred + s.lower_steps, centred + s.lower_steps + s.open_steps);
    let retreat = ArmHold::Joint(s.retreat_joint - 1, s.retreat_action);
    for (gripper, arm, steps, t0) in [(-1.0, still(env), s.open_steps, lowered), (-1.0, retreat, s.retreat_steps, opened)] {
        if let Some(steps) = hold(env, gripper, arm, steps, t0, hook)? {
            return unstable(steps);
        }
    }
    let (table_z, halves) = match env.objects() {
        ObjectHandles::Stack(h) => (env.config().stack.table_z, (h.half_a, h.half_b)),
        _ => (env.config().nut.table_z, (0.0, 0.0)),
    };
    let success = put_success(s, &env.quantities(), table_z, halves);
    Ok(StageOutcome { success, steps: total, unstable: false })
}

/// The trained policies of a chain's learned stages, in chain order (`None` for scripted stages).
pub type ChainPolicies = Vec<Option<Policy>>;

/// Runs one stage of any kind.
///
/// # Errors
/// Simulation errors; a learned stage without a policy is a programming error reported as `MissingName`.
pub fn run_stage(
    env: &mut TaskEnv,
    stage: &StageConfig,
    policy: Option<&mut Policy>,
    limits: StageLimits,
    hook: &mut dyn FnMut(&mut TaskEnv, usize),
) -> Result<StageOutcome, SimError> {
    match (&stage.skill, policy) {
        (Skill::Grasp(g), _) => run_grasp(env, g, hook),
        (Skill::Put(p), _) => run_put(env, p, hook),
        (_, Some(policy)) => run_learned(env, stage, policy, limits, hook),
        (_, None) => Err(SimError::MissingName { kind: "policy for stage", name: stage.name.clone() }),
    }
}

/// Runs `stages[..end]` in order from the env's current state, stopping at the first failure. Returns the
/// outcome of every stage that ran.
///
/// # Errors
/// Simulation errors.
pub fn run_chain(
    env: &mut TaskEnv,
    stages: &[StageConfig],
    policies: &mut ChainPolicies,
    end: usize,
    limits: StageLimits,
    hook: StepHook<'_>,
) -> Result<Vec<StageOutcome>, SimError> {
    let mut outcomes = Vec::with_capacity(end);
    for (k, stage) in stages[..end].iter().enumerate() {
        let out = run_stage(env, stage, policies[k].as_mut(), limits, &mut |e: &mut TaskEnv, t| hook(e, k, t))?;
        outcomes.push(out);
        if !out.success {
            break;
        }
    }
    Ok(outcomes)
}
