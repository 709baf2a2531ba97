//! Offscreen rendering through MuJoCo's renderer and OSMesa: frames are not blank and show the robot move.
use skillchain_sim::assets::ROBOT_ONLY_SCENE;
use skillchain_sim::render::OffscreenRenderer;
use skillchain_sim::{ControllerConfig, Simulation};

fn variance(rgb: &[u8]) -> f64 {
    let mean = rgb.iter().map(|&v| v as f64).sum::<f64>() / rgb.len() as f64;
    rgb.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / rgb.len() as f64
}

#[test]
fn rendered_frames_are_not_blank_and_show_motion() {
    let mut sim = Simulation::new(ROBOT_ONLY_SCENE.0, &[], ControllerConfig::default(), 25).unwrap();
    sim.set_arm_q(&[0.0, 0.2, 0.0, -2.6, 0.0, 2.9, 0.8]);
    sim.forward();
    let mut renderer = OffscreenRenderer::new(sim.model(), 160, 120, "front")
        .unwrap_or_else(|e| panic!("{e} (scripts/setup.sh installs it)"));
    let first = renderer.render(sim.data_mut(), "step 0").to_vec();
    assert_eq!(first.len(), 160 * 120 * 3);
    assert!(variance(&first) > 100.0, "frame looks blank (variance {})", variance(&first));
    for _ in 0..10 {
        sim.step(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    }
    let moved = renderer.render(sim.data_mut(), "step 10").to_vec();
    let changed = first.iter().zip(&moved).filter(|(a, b)| a != b).count();
    assert!(changed > 500, "only {changed} pixels changed after the arm turned");
    let again = renderer.render(sim.data_mut(), "step 10").to_vec();
    assert_eq!(moved, again, "rendering the same state twice must give the same image");
}

#[test]
fn oversized_frames_are_refused() {
    let sim = Simulation::new(ROBOT_ONLY_SCENE.0, &[], ControllerConfig::default(), 25).unwrap();
    let err = OffscreenRenderer::new(sim.model(), 4000, 3000, "front").err().expect("too large");
    assert!(err.to_string().contains("offscreen buffer"), "{err}");
}
