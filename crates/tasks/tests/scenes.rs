//! Scene-level physics and observation checks for the four tasks.
use skillchain_tasks::task::ObjectHandles;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};
use std::f64::consts::PI;

fn env(task: TaskKind) -> TaskEnv {
    let mut env = TaskEnv::new(task, EnvConfig::default()).unwrap();
    env.reset(7);
    env
}

#[test]
fn every_scene_compiles_holds_still_and_stays_finite() {
    for task in TaskKind::ALL {
        let mut env = env(task);
        let start = env.sim().grip_pos();
        for _ in 0..100 {
            env.step(&[0.0; 8]).unwrap();
        }
        let end = env.sim().grip_pos();
        let drift = (0..3).map(|i| (start[i] - end[i]).powi(2)).sum::<f64>().sqrt();
        assert!(drift < 0.01, "{task}: arm drifted {drift} m in 5 s of zero action");
        assert!(env.observation().iter().all(|v| v.is_finite()), "{task}: non-finite observation");
    }
}

#[test]
fn observation_sizes_match_table_1() {
    let expected = [(TaskKind::Door, 46), (TaskKind::Stack, 51), (TaskKind::NutSquare, 57), (TaskKind::NutRound, 57)];
    for (task, dim) in expected {
        assert_eq!(task.obs_dim(), dim);
        assert_eq!(env(task).observation().len(), dim, "{task}");
    }
}

#[test]
fn observation_layout_slices_hold_the_named_quantities() {
    let env = env(TaskKind::Door);
    let obs = env.observation();
    let l = TaskKind::Door.obs_layout();
    let q = env.quantities();
    let Objects::Door { handle_pos, hinge, latch, .. } = q.objects else { panic!("door objects") };
    let p_ee = &obs[l.range("p_ee").unwrap()];
    let p_h = &obs[l.range("p_handle").unwrap()];
    let diff = &obs[l.range("ee_minus_handle").unwrap()];
    for i in 0..3 {
        assert_eq!(p_h[i], handle_pos[i] as f32);
        assert!((diff[i] - (p_ee[i] - p_h[i])).abs() < 1e-6);
    }
    assert_eq!(obs[l.range("hinge_angle").unwrap()][0], hinge as f32);
    assert_eq!(obs[l.range("handle_angle").unwrap()][0], latch as f32);
    let joints = env.sim().arm_q();
    assert_eq!(obs[l.range("joint_cos").unwrap()][3], joints[3].cos() as f32);
    let quat = &obs[l.range("q_ee").unwrap()];
    let norm: f32 = quat.iter().map(|v| v * v).sum();
    assert!((norm - 1.0).abs() < 1e-5);
}

#[test]
fn same_seed_gives_bit_identical_trajectories_and_different_seeds_differ() {
    let run = |seed: u64| {
        let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
        env.reset(seed);
        for t in 0..20 {
            let a: Vec<f64> = (0..8).map(|j| ((t * 8 + j) as f64 * 0.91).sin()).collect();
            env.step(&a).unwrap();
        }
        env.observation()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
}

#[test]
fn resets_randomise_within_the_configured_ranges() {
    let cfg = EnvConfig::default();
    let mut env = TaskEnv::new(TaskKind::Stack, cfg.clone()).unwrap();
    let mut xs = Vec::new();
    for seed in 0..50 {
        env.reset(seed);
        let Objects::Stack { block, base } = env.quantities().objects else { panic!() };
        for p in [&block.pos, &base.pos] {
            assert!(p[0] >= cfg.stack.xy[0] && p[0] <= cfg.stack.xy[1]);
            assert!(p[1] >= cfg.stack.xy[0] && p[1] <= cfg.stack.xy[1]);
        }
        let sep = (block.pos[0] - base.pos[0]).hypot(block.pos[1] - base.pos[1]);
        assert!(sep >= cfg.stack.min_separation);
        xs.push(block.pos[0]);
    }
    let spread = xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 0.1, "placements barely vary: {spread}");
}

fn door_angles(env: &TaskEnv) -> (f64, f64) {
    let Objects::Door { hinge, latch, .. } = env.quantities().objects else { panic!() };
    (hinge, latch)
}

/// Pulls the door with a hinge torque (and optionally turns the handle with a latch torque) for `steps`.
fn pull_door(env: &mut TaskEnv, hinge_torque: f64, latch_torque: f64, steps: usize) {
    let ObjectHandles::Door(h) = env.objects().clone() else { panic!() };
    for _ in 0..steps {
        let f = env.sim_mut().data_mut().qfrc_applied_mut();
        f[h.hinge.1] = hinge_torque;
        f[h.latch.1] = latch_torque;
        env.step(&[0.0; 8]).unwrap();
    }
}

#[test]
fn latched_door_does_not_open_and_turned_handle_unlocks_it() {
    let mut env = env(TaskKind::Door);
    pull_door(&mut env, 5.0, 0.0, 40);
    let (hinge, _) = door_angles(&env);
    assert!(hinge < 3f64.to_radians(), "latched door opened to {hinge} rad");
    // 2.5 N.m beats the 0.5 N.m/rad latch spring: the handle turns to its stop (pi/2), past the unlock angle.
    pull_door(&mut env, 0.0, 2.5, 20);
    let (_, latch) = door_angles(&env);
    assert!(latch > 5.0 * PI / 12.0 - 0.05, "handle only reached {latch}");
    pull_door(&mut env, 5.0, 2.5, 60);
    let (hinge, _) = door_angles(&env);
    assert!(hinge > PI / 6.0, "unlocked door only opened to {hinge} rad");
}

#[test]
fn handle_turned_below_the_unlock_angle_keeps_the_door_shut() {
    let mut env = env(TaskKind::Door);
    let ObjectHandles::Door(h) = env.objects().clone() else { panic!() };
    // 0.4 N.m holds the 0.5 N.m/rad latch spring at about 0.8 rad: short of the ~1.15 rad unlock angle.
    // Let the handle settle first (a sudden torque makes it overshoot past the unlock angle), then pull.
    pull_door(&mut env, 0.0, 0.4, 40);
    pull_door(&mut env, 5.0, 0.4, 60);
    let (hinge, latch) = door_angles(&env);
    assert!(latch > 0.5 && latch < 1.0, "latch at {latch}");
    assert!(hinge < 3f64.to_radians(), "door opened to {hinge} with handle at {latch}");
    let _ = h;
}

/// robosuite's nut material (100 kg/m^3, friction 0.95 / 0.3 / 0.1).
fn robosuite_nut() -> EnvConfig {
    let mut config = EnvConfig::default();
    config.nut.density = 100.0;
    config.nut.friction = [0.95, 0.3, 0.1];
    config
}

/// Both nut tasks, each with the default material and robosuite's.
fn nut_scenes() -> impl Iterator<Item = (TaskKind, EnvConfig)> {
    [TaskKind::NutSquare, TaskKind::NutRound].into_iter().flat_map(|t| [(t, EnvConfig::default()), (t, robosuite_nut())])
}

fn nut_rest(task: TaskKind, offset_x: f64, config: &EnvConfig) -> ([f64; 3], [f64; 3]) {
    let mut env = TaskEnv::new(task, config.clone()).unwrap();
    env.reset(7);
    let ObjectHandles::Nut(h) = env.objects().clone() else { panic!() };
    let start = [h.peg_pos[0] + offset_x, h.peg_pos[1], 0.97];
    env.set_free_pose(&h.nut, start, 0.3);
    env.sim_mut().forward();
    for _ in 0..40 {
        env.step(&[0.0; 8]).unwrap();
    }
    let Objects::Nut { nut, peg_pos, .. } = env.quantities().objects else { panic!() };
    (nut.pos, peg_pos)
}

#[test]
fn nuts_dropped_over_their_peg_slide_down_and_seat() {
    for (task, config) in nut_scenes() {
        let (nut, peg) = nut_rest(task, 0.0, &config);
        let xy = (nut[0] - peg[0]).hypot(nut[1] - peg[1]);
        let table = config.nut.table_z;
        assert!(xy < 0.012, "{task} ({} kg/m^3): nut {xy} m off the peg axis", config.nut.density);
        assert!(nut[2] < table + 0.015, "{task} ({} kg/m^3): nut stuck at z = {}", config.nut.density, nut[2]);
    }
}

#[test]
fn nuts_dropped_beside_their_peg_do_not_seat() {
    for (task, config) in nut_scenes() {
        let (nut, peg) = nut_rest(task, 0.06, &config);
        let xy = (nut[0] - peg[0]).hypot(nut[1] - peg[1]);
        let seated = xy < 0.012 && nut[2] < config.nut.table_z + 0.015;
        assert!(!seated, "{task} ({} kg/m^3): nut seated from an off-peg drop ({nut:?})", config.nut.density);
    }
}

/// A 1 cm drop reaches 0.44 m/s; with too few line-search iterations (ls_iterations 10 at impratio 10) the
/// yawed box-box contact injected energy and threw the cube at up to 17 m/s.
#[test]
fn cube_dropped_off_centre_onto_the_base_cube_lands_without_gaining_energy() {
    let mut env = env(TaskKind::Stack);
    for k in 0..6 {
        env.reset(100 + k);
        let ObjectHandles::Stack(h) = env.objects().clone() else { panic!() };
        let Objects::Stack { base, .. } = env.quantities().objects else { panic!() };
        let ang = k as f64 * PI / 3.0;
        let start = [base.pos[0] + 0.01 * ang.cos(), base.pos[1] + 0.01 * ang.sin(), base.pos[2] + h.half_a + h.half_b + 0.011];
        env.set_free_pose(&h.cube_a, start, 0.37 * k as f64);
        let mut fastest = 0.0f64;
        for _ in 0..30 {
            env.step(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
            let v = &env.sim().data().qvel()[h.cube_a.dof..h.cube_a.dof + 3];
            fastest = fastest.max(v.iter().map(|x| x * x).sum::<f64>().sqrt());
        }
        let Objects::Stack { block, base } = env.quantities().objects else { panic!() };
        assert!(fastest < 0.6, "seed {k}: cube A reached {fastest} m/s");
        assert!((block.pos[2] - base.pos[2] - h.half_a - h.half_b).abs() < 0.003, "seed {k}: A not resting on B: {:?}", block.pos);
    }
}

#[test]
fn raw_replay_of_recorded_controls_follows_the_same_trajectory() {
    // The env benchmark's reference replays the recorded controls with plain mj_step; it must reproduce the
    // env's own trajectory exactly for the comparison to be fair.
    let mut env = env(TaskKind::Stack);
    let start = env.snapshot();
    env.sim_mut().record_ctrl(true);
    for t in 0..20 {
        let a: Vec<f64> = (0..8).map(|j| ((t * 8 + j) as f64 * 0.61).cos()).collect();
        env.step(&a).unwrap();
    }
    let trace = env.sim_mut().record_ctrl(false).unwrap();
    assert_eq!(trace.len(), 20 * 25 * env.sim().data().ctrl().len());
    let after_env = env.sim().data().qpos().to_vec();
    env.restore(&start).unwrap();
    env.sim_mut().replay_raw(&trace);
    assert_eq!(env.sim().data().qpos(), &after_env[..]);
}

#[test]
fn difference_scale_multiplies_only_the_difference_fields() {
    let plain = env(TaskKind::Stack).observation();
    let mut scaled_env = TaskEnv::new(TaskKind::Stack, EnvConfig { difference_scale: 10.0, ..EnvConfig::default() }).unwrap();
    scaled_env.reset(7);
    let scaled = scaled_env.observation();
    let l = TaskKind::Stack.obs_layout();
    for name in ["ee_minus_block", "ee_minus_base", "block_minus_base"] {
        for i in l.range(name).unwrap() {
            assert!((scaled[i] - 10.0 * plain[i]).abs() < 1e-5, "{name}[{i}]: {} vs 10 x {}", scaled[i], plain[i]);
        }
    }
    for name in ["p_ee", "q_ee", "p_block", "p_base"] {
        for i in l.range(name).unwrap() {
            assert_eq!(scaled[i], plain[i], "{name} must not be scaled");
        }
    }
}

#[test]
fn the_nut_quaternion_modulo_a_quarter_turn_changes_only_q_nut() {
    let quarter = std::f64::consts::FRAC_PI_2;
    let l = TaskKind::NutSquare.obs_layout();
    let q_nut = l.range("q_nut").unwrap();
    let mut seen_reduced = false;
    for seed in 0..12 {
        let mut plain_env = TaskEnv::new(TaskKind::NutSquare, EnvConfig::default()).unwrap();
        plain_env.reset(seed);
        let plain = plain_env.observation();
        let mut env = TaskEnv::new(TaskKind::NutSquare, EnvConfig { nut_quaternion_symmetry: quarter, ..EnvConfig::default() }).unwrap();
        env.reset(seed);
        let reduced = env.observation();
        for i in 0..plain.len() {
            if !q_nut.contains(&i) {
                assert_eq!(plain[i], reduced[i], "[{i}] must not change");
            }
        }
        // The reported yaw is within an eighth turn: |z| <= sin(pi/8) with w >= 0 for a level nut.
        let q = &reduced[q_nut.clone()];
        assert!(q[0] >= 0.0 && f64::from(q[3]).abs() <= (std::f64::consts::PI / 8.0).sin() + 1e-4, "seed {seed}: {q:?}");
        seen_reduced |= (plain[q_nut.start + 3] - q[3]).abs() > 1e-3;
    }
    assert!(seen_reduced, "some start yaw lies outside an eighth turn and is reduced");
    let bad = EnvConfig { nut_quaternion_symmetry: -1.0, ..EnvConfig::default() };
    assert!(bad.validate().unwrap_err().to_string().contains("env.nut_quaternion_symmetry"));
}

#[test]
fn every_task_module_registers_a_scene_a_layout_and_a_chain_that_fit_each_other() {
    for task in TaskKind::ALL {
        let spec = task.spec();
        assert_eq!(spec.name.parse::<TaskKind>().unwrap(), task);
        assert!(skillchain_tasks::task::TASK_FILES.iter().any(|(file, _)| *file == task.scene_file()), "{task}");
        let env = env(task);
        assert_eq!(env.observation().len(), task.obs_dim(), "{task}");
        let q = env.quantities();
        for stage in task.default_chain() {
            assert!(stage.skill.applies_to(&q), "{task} {}", stage.name);
        }
        let point = q.objects.grasp_point();
        assert!(point.iter().all(|v| v.is_finite()), "{task}");
        assert_eq!(q.objects.placed_object().is_some(), task != TaskKind::Door, "{task}");
    }
}

/// `env.nut.density` and `env.nut.friction` reach the compiled nut: robosuite's 100 kg/m^3 gives its masses
/// (15.807 and 19.407 g), a third of the default's, and every nut box carries the configured friction;
/// the default material compiles the embedded files unchanged.
#[test]
fn the_nut_material_from_config_sets_the_nut_mass_and_friction() {
    let defaults = skillchain_tasks::task::scene_files(&EnvConfig::default().nut);
    assert!(defaults.iter().zip(skillchain_tasks::task::TASK_FILES).all(|((n, t), (en, et))| n == en && t == et));
    for (task, robosuite_mass) in [(TaskKind::NutSquare, 0.015807), (TaskKind::NutRound, 0.019407)] {
        let light = TaskEnv::new(task, robosuite_nut()).unwrap();
        let heavy = TaskEnv::new(task, EnvConfig::default()).unwrap();
        let ObjectHandles::Nut(h) = light.objects().clone() else { panic!() };
        let mass = |env: &TaskEnv| env.sim().model().body_mass()[h.nut.body];
        assert!((mass(&light) - robosuite_mass).abs() < 2e-5, "{task}: {} kg", mass(&light));
        assert!((mass(&heavy) - 3.0 * mass(&light)).abs() < 1e-9, "{task}");
        for &g in &h.nut.geoms {
            assert_eq!(light.sim().model().geom_friction()[g], [0.95, 0.3, 0.1], "{task} geom {g}");
            assert_eq!(heavy.sim().model().geom_friction()[g], [0.95, 0.02, 0.0001], "{task} geom {g}");
        }
    }
}

#[test]
fn a_nut_material_out_of_range_is_rejected_naming_its_key() {
    for (density, friction, key) in [(0.0, [0.95, 0.3, 0.1], "env.nut.density"), (100.0, [0.95, f64::NAN, 0.1], "env.nut.friction"), (100.0, [-1.0, 0.3, 0.1], "env.nut.friction")] {
        let mut config = EnvConfig::default();
        config.nut.density = density;
        config.nut.friction = friction;
        assert_eq!(config.validate().unwrap_err().key, key);
    }
}
