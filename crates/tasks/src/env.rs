//! A task scene with seeded resets: the Panda, the task's objects, their placement and the observation.
//! Rewards and success are per subtask (see the pipeline); this type only simulates and measures.
use crate::config::EnvConfig;
use crate::observation::push;
use crate::quantities::{self, Objects, Quantities};
use crate::task::{with_scene_files, FreeBody, ObjectHandles, TaskKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use skillchain_sim::{SimError, SimState, Simulation};

/// A task environment: simulation, object handles and configuration.
pub struct TaskEnv {
    task: TaskKind,
    config: EnvConfig,
    sim: Simulation,
    objects: ObjectHandles,
}

impl TaskEnv {
    /// Builds the scene of `task`. The configuration is validated by the caller (config loading).
    ///
    /// # Errors
    /// Scene compilation or missing names.
    pub fn new(task: TaskKind, config: EnvConfig) -> Result<Self, SimError> {
        let sim = with_scene_files(&config.nut, |files| Simulation::new(task.scene_file(), files, config.controller.clone(), config.substeps))?;
        let objects = ObjectHandles::resolve(task, sim.model())?;
        Ok(Self { task, config, sim, objects })
    }

    /// The task.
    pub fn task(&self) -> TaskKind {
        self.task
    }
    /// The configuration in use.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }
    /// The simulation (read access).
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }
    /// The simulation (write access, for tests and scripted set-ups).
    pub fn sim_mut(&mut self) -> &mut Simulation {
        &mut self.sim
    }
    /// The resolved object handles.
    pub fn objects(&self) -> &ObjectHandles {
        &self.objects
    }

    /// The arm's nominal start pose for this task (`env.init_qpos`, or the door's own), rad.
    pub fn home_qpos(&self) -> [f64; 7] {
        self.objects.scene().home_qpos(&self.config)
    }

    /// Starts a new episode: robot at the nominal pose plus seeded joint noise, objects at seeded placements.
    /// The same seed always gives the same state, bit for bit.
    pub fn reset(&mut self, seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        self.sim.reset_data();
        let noise = Normal::new(0.0, self.config.init_noise_std.max(0.0)).expect("validated std");
        let nominal = self.home_qpos();
        let q: [f64; 7] = std::array::from_fn(|i| nominal[i] + noise.sample(&mut rng));
        self.sim.set_arm_q(&q);
        self.sim.set_gripper(self.config.init_finger_opening);
        self.objects.scene().place(&mut self.sim, &self.config, &mut rng);
        self.sim.forward();
    }

    /// Places a free body at `pos` with heading `yaw`, at rest.
    pub fn set_free_pose(&mut self, body: &FreeBody, pos: [f64; 3], yaw: f64) {
        body.place(&mut self.sim, pos, yaw);
    }

    /// Applies one action (see [`Simulation::step`]).
    ///
    /// # Errors
    /// Invalid actions or unstable physics.
    pub fn step(&mut self, action: &[f64]) -> Result<(), SimError> {
        self.sim.step(action)
    }

    /// One control step under a joint impedance (see [`Simulation::step_impedance`]), for scripted phases.
    ///
    /// # Errors
    /// Non-finite targets or gains, or physics instability.
    pub fn step_impedance(&mut self, impedance: skillchain_sim::JointImpedance, gripper_action: f64) -> Result<(), SimError> {
        self.sim.step_impedance(impedance, gripper_action)
    }

    /// The task quantities of the current state.
    pub fn quantities(&self) -> Quantities {
        self.objects.read_quantities(&self.sim, quantities::end_effector(&self.sim), quantities::force_abs_sum(&self.sim))
    }

    /// Writes the observation of the current state into `out` (cleared first), in the task's Table-1 layout
    /// (`TaskKind::obs_layout`): the robot part, then the objects'; every positional difference is
    /// multiplied by `env.difference_scale` (1 = paper).
    pub fn observe_into(&self, q: &Quantities, out: &mut Vec<f32>) {
        out.clear();
        let ee = &q.ee;
        push(out, &ee.pos);
        push(out, &ee.quat);
        let joints = self.sim.arm_q();
        push(out, &joints.map(f64::cos));
        push(out, &joints.map(f64::sin));
        push(out, &self.sim.arm_qd());
        push(out, &self.sim.gripper_state());
        Objects::observe(q, &self.config, out);
    }

    /// The observation of the current state.
    pub fn observation(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.task.obs_dim());
        self.observe_into(&self.quantities(), &mut out);
        out
    }

    /// True when a loose object has left the table (knocked off, or launched by a collision): the episode
    /// can no longer succeed. `slack` is how far below the table top still counts as on it (m).
    pub fn object_off_table(&self, slack: f64) -> bool {
        self.objects.scene().off_table(&self.sim, slack)
    }

    /// Full state snapshot.
    pub fn snapshot(&self) -> SimState {
        self.sim.snapshot()
    }

    /// Restores a snapshot of this scene.
    ///
    /// # Errors
    /// [`SimError::SnapshotMismatch`].
    pub fn restore(&mut self, state: &SimState) -> Result<(), SimError> {
        self.sim.restore(state)
    }
}
