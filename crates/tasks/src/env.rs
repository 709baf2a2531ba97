//! A task scene with seeded resets: the Panda, the task's objects, their placement and the observation.
//! Rewards and success are per subtask (see the pipeline); this type only simulates and measures.
use crate::config::{EnvConfig, Range};
use crate::objects::{FreeBody, ObjectHandles};
use crate::quantities::{self, Quantities};
use crate::scenes::TASK_FILES;
use crate::task::TaskKind;
use crate::observation;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use skillchain_sim::math::yaw_quat;
use skillchain_sim::{SimError, SimState, Simulation};

/// A task environment: simulation, object handles and configuration.
pub struct TaskEnv {
    task: TaskKind,
    config: EnvConfig,
    sim: Simulation,
    objects: ObjectHandles,
}

fn uniform(rng: &mut ChaCha8Rng, r: Range) -> f64 {
    if r[1] > r[0] { rng.gen_range(r[0]..=r[1]) } else { r[0] }
}

impl TaskEnv {
    /// Builds the scene of `task`. The configuration is validated by the caller (config loading).
    ///
    /// # Errors
    /// Scene compilation or missing names.
    pub fn new(task: TaskKind, config: EnvConfig) -> Result<Self, SimError> {
        let sim = Simulation::new(task.scene_file(), TASK_FILES, config.controller.clone(), config.substeps)?;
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
        match self.task {
            TaskKind::Door => self.config.door.init_qpos.unwrap_or(self.config.init_qpos),
            _ => self.config.init_qpos,
        }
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
        self.place_objects(&mut rng);
        self.sim.forward();
    }

    fn place_objects(&mut self, rng: &mut ChaCha8Rng) {
        match self.objects.clone() {
            ObjectHandles::Door(h) => {
                let p = &self.config.door;
                let pos = [h.nominal_pos[0] + uniform(rng, p.dx), h.nominal_pos[1] + uniform(rng, p.dy), h.nominal_pos[2]];
                let quat = yaw_quat(uniform(rng, p.yaw));
                let d = self.sim.data_mut();
                d.mocap_pos_mut()[h.mocap] = pos;
                d.mocap_quat_mut()[h.mocap] = quat;
            }
            ObjectHandles::Stack(h) => {
                let p = self.config.stack.clone();
                let a = [uniform(rng, p.xy), uniform(rng, p.xy)];
                let b = loop {
                    let b = [uniform(rng, p.xy), uniform(rng, p.xy)];
                    if (a[0] - b[0]).hypot(a[1] - b[1]) >= p.min_separation {
                        break b;
                    }
                };
                self.set_free_pose(&h.cube_a, [a[0], a[1], p.table_z + h.half_a], uniform(rng, p.yaw));
                self.set_free_pose(&h.cube_b, [b[0], b[1], p.table_z + h.half_b], uniform(rng, p.yaw));
            }
            ObjectHandles::Nut(h) => {
                let p = self.config.nut.clone();
                let y = if self.task == TaskKind::NutSquare { p.y_square } else { p.y_round };
                let pos = [uniform(rng, p.x), uniform(rng, y), p.table_z + h.half_thickness];
                self.set_free_pose(&h.nut, pos, uniform(rng, p.yaw));
            }
        }
    }

    /// Places a free body at `pos` with heading `yaw`, at rest.
    pub fn set_free_pose(&mut self, body: &FreeBody, pos: [f64; 3], yaw: f64) {
        let q = yaw_quat(yaw);
        let d = self.sim.data_mut();
        d.qpos_mut()[body.qpos..body.qpos + 7].copy_from_slice(&[pos[0], pos[1], pos[2], q[0], q[1], q[2], q[3]]);
        d.qvel_mut()[body.dof..body.dof + 6].fill(0.0);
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
        quantities::read(&self.sim, &self.objects)
    }

    /// Writes the observation of the current state (Table 1 layout) into `out`.
    pub fn observe_into(&self, q: &Quantities, out: &mut Vec<f32>) {
        observation::write(&self.sim, q, self.config.difference_scale, out);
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
        let pos = |b: &FreeBody| {
            let q = &self.sim.data().qpos()[b.qpos..b.qpos + 3];
            [q[0], q[1], q[2]]
        };
        match &self.objects {
            ObjectHandles::Door(_) => false,
            ObjectHandles::Stack(h) => h.table.excludes(&pos(&h.cube_a), slack) || h.table.excludes(&pos(&h.cube_b), slack),
            ObjectHandles::Nut(h) => h.table.excludes(&pos(&h.nut), slack),
        }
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
