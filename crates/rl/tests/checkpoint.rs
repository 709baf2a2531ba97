//! Checkpoint round trips: resume equals uninterrupted training bit for bit; damaged files give
//! named errors; policy export reproduces the actor.

use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::Path;

use safetensors::tensor::TensorView;
use safetensors::SafeTensors;
use skillchain_rl::toy::PointMass;
use skillchain_rl::{CheckpointError, Policy, SacConfig, Trainer, CHECKPOINT_FILE, SEGMENT_DIR};

const HORIZON: usize = 50;
const MAX_STEP: f32 = 0.1;

fn config() -> SacConfig {
    SacConfig { hidden: vec![16, 16], batch: 32, buffer_size: 5000, learning_starts: 200, ..SacConfig::default() }
}

fn env() -> PointMass {
    PointMass::new(MAX_STEP, HORIZON)
}

/// Every parameter of the agent as bits.
fn weights(t: &Trainer) -> Vec<u32> {
    let a = t.agent();
    let mut all = a.actor_params().to_vec();
    for i in 0..2 {
        let (c, tg) = a.critic_params(i);
        all.extend_from_slice(c);
        all.extend_from_slice(tg);
    }
    all.push(a.alpha());
    all.into_iter().map(f32::to_bits).collect()
}

#[test]
fn resume_continues_exactly_like_uninterrupted_training() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut e = env();
    let mut a = Trainer::new(4, 2, &config(), 21).expect("valid");
    a.run_episodes(&mut e, 8).expect("toy env");
    assert!(a.updates() > 0, "updates must have started before the checkpoint");
    a.save_checkpoint(dir.path(), true).expect("save");
    let mut names: Vec<String> = std::fs::read_dir(dir.path()).expect("list").map(|e| e.expect("entry").file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["checkpoint.json", "checkpoint.safetensors", "replay"], "no temporary files may remain");
    let mut b = Trainer::resume(dir.path(), &env()).expect("load");
    assert_eq!(weights(&a), weights(&b));
    assert_eq!(a.rng_states(), b.rng_states());
    assert_eq!((a.env_steps(), a.updates(), a.episodes()), (b.env_steps(), b.updates(), b.episodes()));
    let sa = a.run_episodes(&mut e, 4).expect("toy env");
    let sb = b.run_episodes(&mut env(), 4).expect("toy env");
    assert_eq!(sa, sb, "episode summaries after resume");
    assert_eq!(weights(&a), weights(&b));
    assert_eq!(a.rng_states(), b.rng_states());
}

/// The replay segment files of a checkpoint directory, sorted.
fn segment_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir.join(SEGMENT_DIR)).expect("list").map(|e| e.expect("entry").file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn a_later_checkpoint_appends_only_the_new_transitions_and_resumes_exactly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut e = env();
    let mut a = Trainer::new(4, 2, &config(), 8).expect("valid");
    a.run_episodes(&mut e, 6).expect("toy env");
    a.save_checkpoint(dir.path(), true).expect("save");
    let first_steps = a.env_steps();
    let first = segment_files(dir.path());
    a.run_episodes(&mut e, 3).expect("toy env");
    a.save_checkpoint(dir.path(), true).expect("save");
    let both = segment_files(dir.path());
    assert_eq!(both.len(), 2);
    assert_eq!(both[0], first[0], "the first segment is kept as it was");
    assert_eq!(both[1], format!("replay-{first_steps:012}-{:012}.safetensors", a.env_steps()), "the second holds only the new pushes");
    let ckpt_bytes = std::fs::read(dir.path().join(CHECKPOINT_FILE)).expect("read");
    let names: Vec<String> = SafeTensors::deserialize(&ckpt_bytes).expect("valid").names().into_iter().cloned().collect();
    assert!(!names.iter().any(|n| n.starts_with("buffer")), "the checkpoint file no longer carries the buffer: {names:?}");
    let mut b = Trainer::resume(dir.path(), &env()).expect("load");
    assert_eq!(a.run_episodes(&mut e, 3).expect("toy env"), b.run_episodes(&mut env(), 3).expect("toy env"));
    assert_eq!(weights(&a), weights(&b));
    b.save_checkpoint(dir.path(), true).expect("save after resume");
    assert_eq!(segment_files(dir.path()).len(), 3, "a resumed trainer appends to the segments it loaded");
}

#[test]
fn a_format_2_checkpoint_with_the_buffer_inside_still_resumes_exactly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut e = env();
    let mut a = Trainer::new(4, 2, &config(), 12).expect("valid");
    a.run_episodes(&mut e, 6).expect("toy env");
    a.save_checkpoint(dir.path(), true).expect("save");
    // Rebuild the file as format 2 wrote it: the segment's tensors inside as `buffer.*`, no segment list.
    let path = dir.path().join(CHECKPOINT_FILE);
    let bytes = std::fs::read(&path).expect("read");
    let seg_path = dir.path().join(SEGMENT_DIR).join(&segment_files(dir.path())[0]);
    let seg_bytes = std::fs::read(&seg_path).expect("read segment");
    let seg = SafeTensors::deserialize(&seg_bytes).expect("segment");
    let extra: Vec<(String, Vec<usize>, Vec<u8>)> = seg.tensors().into_iter().map(|(n, v)| (format!("buffer.{n}"), v.shape().to_vec(), v.data().to_vec())).collect();
    rewrite_adding(&path, &bytes, extra, |meta| {
        meta["format_version"] = 2.into();
        let buffer = meta["buffer"].as_object_mut().expect("buffer meta");
        buffer.remove("segments");
        buffer.remove("pushed");
    });
    std::fs::remove_dir_all(dir.path().join(SEGMENT_DIR)).expect("rm");
    let mut b = Trainer::resume(dir.path(), &env()).expect("a format-2 checkpoint loads");
    assert_eq!(a.run_episodes(&mut e, 3).expect("toy env"), b.run_episodes(&mut env(), 3).expect("toy env"));
    assert_eq!(weights(&a), weights(&b));
}

#[test]
fn checkpoint_without_buffer_restores_weights() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut a = Trainer::new(4, 2, &config(), 3).expect("valid");
    a.run_episodes(&mut env(), 6).expect("toy env");
    a.save_checkpoint(dir.path(), false).expect("save");
    let b = Trainer::load_checkpoint(dir.path()).expect("load");
    assert_eq!(weights(&a), weights(&b));
    assert_eq!(b.buffer().len(), 0);
}

#[test]
fn mid_episode_checkpoint_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut a = Trainer::new(4, 2, &config(), 3).expect("valid");
    a.step(&mut env()).expect("toy env");
    assert!(matches!(a.save_checkpoint(dir.path(), true), Err(CheckpointError::MidEpisode)));
}

/// A saved checkpoint directory and its file bytes.
fn saved() -> (tempfile::TempDir, Vec<u8>) {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut a = Trainer::new(4, 2, &config(), 5).expect("valid");
    a.run_episodes(&mut env(), 5).expect("toy env");
    a.save_checkpoint(dir.path(), true).expect("save");
    let bytes = std::fs::read(dir.path().join(CHECKPOINT_FILE)).expect("read");
    (dir, bytes)
}

/// Rewrites a safetensors file, letting `edit` drop or replace tensors, with a content hash that matches the
/// edited tensors (a consistent file with wrong contents, as a buggy writer would make).
fn rewrite(path: &Path, bytes: &[u8], edit: impl Fn(&str, &[usize], &[u8]) -> Option<(Vec<usize>, Vec<u8>)>) {
    let st = SafeTensors::deserialize(bytes).expect("valid file");
    let owned: Vec<(String, Vec<usize>, Vec<u8>)> =
        st.tensors().into_iter().filter_map(|(n, v)| edit(&n, v.shape(), v.data()).map(|(s, d)| (n, s, d))).collect();
    write_hashed(path, bytes, owned, |_| {});
}

/// Rewrites a safetensors file with `extra` tensors added and its metadata JSON edited by `edit_meta`.
fn rewrite_adding(path: &Path, bytes: &[u8], extra: Vec<(String, Vec<usize>, Vec<u8>)>, edit_meta: impl Fn(&mut serde_json::Value)) {
    let st = SafeTensors::deserialize(bytes).expect("valid file");
    let mut owned: Vec<(String, Vec<usize>, Vec<u8>)> = st.tensors().into_iter().map(|(n, v)| (n, v.shape().to_vec(), v.data().to_vec())).collect();
    owned.extend(extra);
    write_hashed(path, bytes, owned, edit_meta);
}

/// Writes `owned` tensors to `path` with the metadata of the file `bytes`, edited, and a matching hash.
fn write_hashed(path: &Path, bytes: &[u8], mut owned: Vec<(String, Vec<usize>, Vec<u8>)>, edit_meta: impl Fn(&mut serde_json::Value)) {
    let (_, meta) = SafeTensors::read_metadata(bytes).expect("valid header");
    owned.sort_by(|a, b| a.0.cmp(&b.0));
    let views: Vec<(String, TensorView<'_>)> = owned.iter().map(|(n, s, d)| (n.clone(), TensorView::new(v_dtype(n), s.clone(), d).expect("view"))).collect();
    let mut meta: HashMap<String, String> = meta.metadata().clone().expect("metadata");
    let mut h = Sha256::new();
    for (n, _, d) in &owned {
        h.update(n.as_bytes());
        h.update([0u8]);
        h.update(d);
    }
    let hash: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    for v in meta.values_mut() {
        let mut inner: serde_json::Value = serde_json::from_str(v).expect("metadata JSON");
        edit_meta(&mut inner);
        inner["content_sha256"] = serde_json::Value::String(hash.clone());
        *v = inner.to_string();
    }
    std::fs::write(path, safetensors::serialize(views, &Some(meta)).expect("serialise")).expect("write");
}

/// Flips `len` bytes in the middle of a file's tensor data, leaving its header and hash as they were.
fn flip_bytes(path: &Path, len: usize) {
    let mut bytes = std::fs::read(path).expect("read");
    let header = 8 + u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) as usize;
    let start = header + (bytes.len() - header - len) / 2;
    for b in &mut bytes[start..start + len] {
        *b ^= 0x5a;
    }
    std::fs::write(path, bytes).expect("write");
}

#[test]
fn damaged_weights_fail_the_content_hash_naming_policy_or_checkpoint() {
    let (dir, _) = saved();
    let ckpt = dir.path().join(CHECKPOINT_FILE);
    flip_bytes(&ckpt, 4096);
    let e = Trainer::load_checkpoint(dir.path()).unwrap_err().to_string();
    assert!(e.contains("corrupt checkpoint") && e.contains("content hash"), "{e}");
    let mut t = Trainer::new(4, 2, &config(), 9).expect("valid");
    t.run_episodes(&mut env(), 2).expect("toy env");
    let policy = dir.path().join("policy.safetensors");
    t.agent().export_policy(&policy).expect("export");
    flip_bytes(&policy, 64);
    let e = Policy::load(&policy, 0).unwrap_err().to_string();
    assert!(e.contains("corrupt policy") && e.contains("content hash"), "{e}");
}

fn v_dtype(name: &str) -> safetensors::Dtype {
    if name.starts_with("rng.") || name.starts_with("stats.") { safetensors::Dtype::U8 } else { safetensors::Dtype::F32 }
}

#[test]
fn truncated_or_garbage_checkpoint_is_corrupt() {
    let (dir, bytes) = saved();
    let path = dir.path().join(CHECKPOINT_FILE);
    std::fs::write(&path, &bytes[..bytes.len() / 2]).expect("write");
    match Trainer::load_checkpoint(dir.path()) {
        Err(CheckpointError::Corrupt { path: p, .. }) => assert_eq!(p, path),
        other => panic!("expected Corrupt, got {other:?}"),
    }
    std::fs::write(&path, b"not a checkpoint").expect("write");
    assert!(matches!(Trainer::load_checkpoint(dir.path()), Err(CheckpointError::Corrupt { .. })));
    let missing = tempfile::tempdir().expect("tempdir");
    assert!(matches!(Trainer::load_checkpoint(missing.path()), Err(CheckpointError::Io { .. })));
}

#[test]
fn wrong_shape_and_missing_tensor_are_named() {
    let (dir, bytes) = saved();
    let path = dir.path().join(CHECKPOINT_FILE);
    rewrite(&path, &bytes, |n, s, d| if n == "critic1.layer0.bias" { Some((vec![4, 4], d[..64].to_vec())) } else { Some((s.to_vec(), d.to_vec())) });
    match Trainer::load_checkpoint(dir.path()) {
        Err(CheckpointError::ShapeMismatch { name, expected, got }) => {
            assert_eq!((name.as_str(), expected, got), ("critic1.layer0.bias", vec![16], vec![4, 4]));
        }
        other => panic!("expected ShapeMismatch, got {other:?}"),
    }
    rewrite(&path, &bytes, |n, s, d| (n != "target0.layer1.weight").then(|| (s.to_vec(), d.to_vec())));
    match Trainer::load_checkpoint(dir.path()) {
        Err(CheckpointError::MissingTensor { name }) => assert_eq!(name, "target0.layer1.weight"),
        other => panic!("expected MissingTensor, got {other:?}"),
    }
}

#[test]
fn exported_policy_reproduces_the_actor_and_rejects_damage() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut t = Trainer::new(4, 2, &config(), 9).expect("valid");
    t.run_episodes(&mut env(), 6).expect("toy env");
    let path = dir.path().join("policy.safetensors");
    t.agent().export_policy(&path).expect("export");
    let mut policy = Policy::load(&path, 0).expect("load");
    assert_eq!((policy.meta().obs_dim, policy.meta().act_dim, policy.meta().hidden.clone()), (4, 2, vec![16, 16]));
    for k in 0..10 {
        let obs = [k as f32 * 0.1, -0.3, 0.5, k as f32 * -0.05];
        assert_eq!(policy.act(&obs, true), t.agent_mut().act(&obs, true));
        assert!(policy.act(&obs, false).iter().all(|a| (-1.0..=1.0).contains(a)));
    }
    let bytes = std::fs::read(&path).expect("read");
    assert!(bytes.len() < 8 * 1024, "policy file should be small, is {} bytes", bytes.len());
    std::fs::write(&path, &bytes[..bytes.len() - 10]).expect("write");
    assert!(matches!(Policy::load(&path, 0), Err(CheckpointError::Corrupt { .. })));
    rewrite(&path, &bytes, |n, s, d| if n == "actor.layer2.weight" { Some((vec![16, 2], d[..128].to_vec())) } else { Some((s.to_vec(), d.to_vec())) });
    match Policy::load(&path, 0) {
        Err(CheckpointError::ShapeMismatch { name, expected, .. }) => assert_eq!((name.as_str(), expected), ("actor.layer2.weight", vec![16, 4])),
        other => panic!("expected ShapeMismatch, got {other:?}"),
    }
    // A NaN in a bias (the right shape and size) is refused, naming the tensor.
    rewrite(&path, &bytes, |n, s, d| {
        let mut d = d.to_vec();
        if n == "actor.layer1.bias" {
            d[4..8].copy_from_slice(&f32::NAN.to_le_bytes());
        }
        Some((s.to_vec(), d))
    });
    match Policy::load(&path, 0) {
        Err(e @ CheckpointError::NonFinite { .. }) => assert!(e.to_string().contains("actor.layer1.bias"), "{e}"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
}
