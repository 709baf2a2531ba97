//! The replay buffer on disk as append-only segments: each checkpoint writes only the transitions pushed
//! since the previous one, as one file `replay/replay-<start>-<end>.safetensors` holding the transitions
//! with push indices `start..end`. The checkpoint's metadata lists the segments it needs (those that
//! hold any of the last `capacity` pushes); a segment is written before the checkpoint that references
//! it, and segments no checkpoint references are deleted only after the new checkpoint is in place, so a
//! kill at any point leaves the previous or the new checkpoint complete.
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::io::{io_err, parse_json, read_file, TensorReader, TensorSet};
use crate::buffer::ReplayBuffer;
use crate::error::CheckpointError;

/// Folder of the segments inside a checkpoint directory.
pub const SEGMENT_DIR: &str = "replay";
/// safetensors metadata key of a segment file.
const SEGMENT_META_KEY: &str = "skillchain_replay_segment";

/// Push indices `start..end` of the replay buffer held by one segment file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Segment {
    /// Push index of the first transition.
    pub start: u64,
    /// Push index one past the last.
    pub end: u64,
}

impl Segment {
    fn file_name(self) -> String {
        format!("replay-{:012}-{:012}.safetensors", self.start, self.end)
    }

    /// The segment's file under checkpoint directory `dir`.
    pub fn path(self, dir: &Path) -> PathBuf {
        dir.join(SEGMENT_DIR).join(self.file_name())
    }
}

/// What a segment file says about itself (checked against the checkpoint's list when read).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct SegmentMeta {
    start: u64,
    end: u64,
    obs_dim: usize,
    act_dim: usize,
}

/// The oldest push index still in the buffer.
fn oldest(buffer: &ReplayBuffer) -> u64 {
    buffer.pushed.saturating_sub(buffer.capacity() as u64)
}

/// Writes the segment of the transitions pushed since `have` (the segments already in `dir`, oldest
/// first) and returns the segments the buffer now needs, oldest first. Segments of `have` whose files are
/// missing from `dir` (a checkpoint written to another directory) are written again.
///
/// # Errors
/// File-system failures.
pub fn write_new(buffer: &ReplayBuffer, dir: &Path, have: &[Segment]) -> Result<Vec<Segment>, CheckpointError> {
    let lo = oldest(buffer);
    let mut kept: Vec<Segment> = have.iter().copied().take_while(|s| s.path(dir).exists()).filter(|s| s.end > lo).collect();
    let from = kept.last().map_or(lo, |s| s.end.max(lo));
    if from < buffer.pushed {
        let segment = Segment { start: from, end: buffer.pushed };
        write_segment(buffer, dir, segment)?;
        kept.push(segment);
    }
    Ok(kept)
}

fn write_segment(buffer: &ReplayBuffer, dir: &Path, seg: Segment) -> Result<(), CheckpointError> {
    let folder = dir.join(SEGMENT_DIR);
    std::fs::create_dir_all(&folder).map_err(io_err(&folder))?;
    let (o, a, cap) = (buffer.obs_dim(), buffer.act_dim(), buffer.capacity() as u64);
    let rows = (seg.end - seg.start) as usize;
    let (mut obs, mut action, mut reward, mut next_obs, mut terminated) = (Vec::with_capacity(rows * o), Vec::with_capacity(rows * a), Vec::with_capacity(rows), Vec::with_capacity(rows * o), Vec::with_capacity(rows));
    for g in seg.start..seg.end {
        let i = (g % cap) as usize;
        obs.extend_from_slice(&buffer.obs[i * o..(i + 1) * o]);
        action.extend_from_slice(&buffer.action[i * a..(i + 1) * a]);
        reward.push(buffer.reward[i]);
        next_obs.extend_from_slice(&buffer.next_obs[i * o..(i + 1) * o]);
        terminated.push(buffer.terminated[i]);
    }
    let mut set = TensorSet::default();
    set.f32("obs", vec![rows, o], &obs);
    set.f32("action", vec![rows, a], &action);
    set.f32("reward", vec![rows], &reward);
    set.f32("next_obs", vec![rows, o], &next_obs);
    set.f32("terminated", vec![rows], &terminated);
    let meta = SegmentMeta { start: seg.start, end: seg.end, obs_dim: o, act_dim: a };
    let json = serde_json::to_string(&meta).expect("segment metadata serialises");
    set.write_atomic(SEGMENT_META_KEY, &json, &seg.path(dir))
}

/// Fills `buffer` (fresh, of the checkpoint's capacity) with the last `capacity` of `pushed` transitions
/// from `segments` under `dir`.
///
/// # Errors
/// A missing, damaged or mismatched segment file, or segments that do not cover the needed pushes.
pub fn read_into(buffer: &mut ReplayBuffer, dir: &Path, segments: &[Segment], pushed: u64) -> Result<(), CheckpointError> {
    buffer.pushed = pushed;
    let lo = oldest(buffer);
    let mut covered = lo;
    for &seg in segments {
        let path = seg.path(dir);
        let gap = |reason: String| CheckpointError::Corrupt { path: path.clone(), reason };
        if seg.start > covered || seg.end > pushed || seg.end <= seg.start {
            return Err(gap(format!("replay segments do not cover pushes {lo}..{pushed} (segment {}..{} after {covered})", seg.start, seg.end)));
        }
        read_segment(buffer, &path, seg, lo)?;
        covered = covered.max(seg.end);
    }
    if covered < pushed {
        return Err(CheckpointError::Corrupt { path: dir.join(SEGMENT_DIR), reason: format!("replay segments end at push {covered}, the checkpoint has {pushed}") });
    }
    let cap = buffer.capacity() as u64;
    buffer.len = pushed.min(cap) as usize;
    buffer.next = (pushed % cap) as usize;
    Ok(())
}

fn read_segment(buffer: &mut ReplayBuffer, path: &Path, seg: Segment, lo: u64) -> Result<(), CheckpointError> {
    let bytes = read_file(path)?;
    let reader = TensorReader::parse(&bytes, path, SEGMENT_META_KEY)?;
    let meta: SegmentMeta = parse_json(reader.meta(SEGMENT_META_KEY, path)?, path)?;
    let (o, a, cap) = (buffer.obs_dim(), buffer.act_dim(), buffer.capacity() as u64);
    if meta != (SegmentMeta { start: seg.start, end: seg.end, obs_dim: o, act_dim: a }) {
        return Err(CheckpointError::Corrupt { path: path.to_path_buf(), reason: format!("segment says {meta:?}, the checkpoint expects pushes {}..{} of {o}/{a}-wide transitions", seg.start, seg.end) });
    }
    let rows = (seg.end - seg.start) as usize;
    let (mut obs, mut action, mut reward, mut next_obs, mut terminated) = (vec![0.0; rows * o], vec![0.0; rows * a], vec![0.0; rows], vec![0.0; rows * o], vec![0.0; rows]);
    reader.f32_into("obs", &[rows, o], &mut obs)?;
    reader.f32_into("action", &[rows, a], &mut action)?;
    reader.f32_into("reward", &[rows], &mut reward)?;
    reader.f32_into("next_obs", &[rows, o], &mut next_obs)?;
    reader.f32_into("terminated", &[rows], &mut terminated)?;
    for g in seg.start.max(lo)..seg.end {
        let (r, i) = ((g - seg.start) as usize, (g % cap) as usize);
        buffer.obs[i * o..(i + 1) * o].copy_from_slice(&obs[r * o..(r + 1) * o]);
        buffer.action[i * a..(i + 1) * a].copy_from_slice(&action[r * a..(r + 1) * a]);
        buffer.reward[i] = reward[r];
        buffer.next_obs[i * o..(i + 1) * o].copy_from_slice(&next_obs[r * o..(r + 1) * o]);
        buffer.terminated[i] = terminated[r];
    }
    Ok(())
}

/// Deletes the segment files (and leftover temporary files) of `dir` that `keep` does not list. Failures
/// are left for the next checkpoint: an extra file costs disk space only.
pub fn remove_unreferenced(dir: &Path, keep: &[Segment]) {
    let names: Vec<String> = keep.iter().map(|s| s.file_name()).collect();
    let Ok(entries) = std::fs::read_dir(dir.join(SEGMENT_DIR)) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !names.contains(&name) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pushes transitions whose every entry encodes their push index.
    fn push_marked(b: &mut ReplayBuffer, n: u64) {
        for _ in 0..n {
            let g = b.pushed as f32;
            b.push(&[g, g + 0.5], &[-g], g * 2.0, &[g + 1.0, g + 1.5], b.pushed.is_multiple_of(3));
        }
    }

    fn same_contents(a: &ReplayBuffer, b: &ReplayBuffer) {
        assert_eq!((a.len, a.next, a.pushed), (b.len, b.next, b.pushed));
        assert_eq!((&a.obs, &a.action, &a.reward, &a.next_obs, &a.terminated), (&b.obs, &b.action, &b.reward, &b.next_obs, &b.terminated));
    }

    fn files(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir.join(SEGMENT_DIR)).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names
    }

    #[test]
    fn each_checkpoint_writes_only_the_new_pushes_and_the_buffer_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let mut b = ReplayBuffer::new(2, 1, 100);
        push_marked(&mut b, 30);
        let first = write_new(&b, dir.path(), &[]).unwrap();
        assert_eq!(first, [Segment { start: 0, end: 30 }]);
        push_marked(&mut b, 25);
        let second = write_new(&b, dir.path(), &first).unwrap();
        assert_eq!(second, [Segment { start: 0, end: 30 }, Segment { start: 30, end: 55 }]);
        assert_eq!(write_new(&b, dir.path(), &second).unwrap(), second, "nothing new: nothing written");
        let mut back = ReplayBuffer::new(2, 1, 100);
        read_into(&mut back, dir.path(), &second, b.pushed).unwrap();
        same_contents(&b, &back);
    }

    #[test]
    fn once_the_ring_wraps_old_segments_drop_out_and_the_ring_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let mut b = ReplayBuffer::new(2, 1, 50);
        let mut segs = Vec::new();
        for chunk in [20, 20, 20, 37, 5] {
            push_marked(&mut b, chunk);
            segs = write_new(&b, dir.path(), &segs).unwrap();
            remove_unreferenced(dir.path(), &segs);
            let mut back = ReplayBuffer::new(2, 1, 50);
            read_into(&mut back, dir.path(), &segs, b.pushed).unwrap();
            same_contents(&b, &back);
        }
        // 102 pushes, capacity 50: pushes 52..102 live in [40, 60), [60, 97), [97, 102).
        assert_eq!(segs.first().map(|s| s.start), Some(40));
        assert_eq!(files(dir.path()).len(), 3, "segments wholly overwritten are deleted");
    }

    #[test]
    fn a_segment_longer_than_the_ring_keeps_only_the_last_capacity_pushes() {
        let dir = tempfile::tempdir().unwrap();
        let mut b = ReplayBuffer::new(2, 1, 10);
        push_marked(&mut b, 35);
        assert_eq!(write_new(&b, dir.path(), &[]).unwrap(), [Segment { start: 25, end: 35 }]);
    }

    #[test]
    fn a_kill_after_a_segment_but_before_its_checkpoint_leaves_the_previous_checkpoint_readable() {
        let dir = tempfile::tempdir().unwrap();
        let mut b = ReplayBuffer::new(2, 1, 100);
        push_marked(&mut b, 40);
        let committed = write_new(&b, dir.path(), &[]).unwrap();
        let at_commit = b.clone();
        push_marked(&mut b, 10);
        write_new(&b, dir.path(), &committed).unwrap();
        std::fs::write(dir.path().join(SEGMENT_DIR).join(".replay-x.tmp"), b"half a file").unwrap();
        let mut back = ReplayBuffer::new(2, 1, 100);
        read_into(&mut back, dir.path(), &committed, 40).unwrap();
        same_contents(&at_commit, &back);
        remove_unreferenced(dir.path(), &committed);
        assert_eq!(files(dir.path()), [committed[0].file_name()], "the next checkpoint clears what no checkpoint lists");
    }

    #[test]
    fn missing_damaged_or_gapped_segments_are_named_errors() {
        let dir = tempfile::tempdir().unwrap();
        let mut b = ReplayBuffer::new(2, 1, 100);
        push_marked(&mut b, 20);
        let segs = write_new(&b, dir.path(), &[]).unwrap();
        let fresh = || ReplayBuffer::new(2, 1, 100);
        let gap = [Segment { start: 5, end: 20 }];
        assert!(matches!(read_into(&mut fresh(), dir.path(), &gap, 20), Err(CheckpointError::Corrupt { .. })));
        assert!(matches!(read_into(&mut fresh(), dir.path(), &segs, 25), Err(CheckpointError::Corrupt { .. })), "pushes past the last segment");
        let path = segs[0].path(dir.path());
        let mut bytes = std::fs::read(&path).unwrap();
        let last = bytes.len() - 1;
        bytes[last] ^= 0xff;
        std::fs::write(&path, &bytes).unwrap();
        assert!(matches!(read_into(&mut fresh(), dir.path(), &segs, 20), Err(CheckpointError::Corrupt { .. })), "damaged data fails its hash");
        std::fs::remove_file(&path).unwrap();
        assert!(matches!(read_into(&mut fresh(), dir.path(), &segs, 20), Err(CheckpointError::Io { .. })));
    }
}
