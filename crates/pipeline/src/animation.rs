//! Rendered rollouts: run a task's chain with the trained policies and write an animation from the scene's
//! fixed `front` camera, captioned with the stage and step. GIF is written directly (one global palette, and
//! per frame only the changed rectangle with its unchanged pixels transparent, which keeps files small);
//! MP4 goes through `ffmpeg` if installed.
use crate::config::RunConfig;
use crate::eval::eval_seed;
use crate::rollout::{run_chain, StageLimits};
use crate::store::{load_trained_prefix, StoreError};
use skillchain_sim::render::{OffscreenRenderer, RenderError};
use skillchain_sim::SimError;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::io::Write;
use std::path::Path;

/// What to render.
#[derive(Debug, Clone)]
pub struct RenderRequest<'a> {
    pub task: TaskKind,
    pub cfg: &'a RunConfig,
    pub policies_dir: &'a Path,
    pub seed: u64,
    pub episodes: usize,
    pub width: i32,
    pub height: i32,
    /// Keep every n-th control step (20 Hz / n frames per second).
    pub frame_every: usize,
}

/// Rendering failures.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("unsupported output '{0}': use .gif, or .mp4 (needs ffmpeg: `apt-get install ffmpeg`)")]
    Format(String),
}

/// Something frames can be streamed into.
trait FrameSink {
    fn push(&mut self, rgb: &[u8]) -> Result<(), String>;
    fn finish(self: Box<Self>) -> Result<(), String>;
}

/// Palette entries used for colours; the last index marks "unchanged since the previous frame".
const GIF_COLORS: usize = 255;
const TRANSPARENT: u8 = 255;

/// Streams frames as GIF with one global palette (NeuQuant over the first frame) and, after the first frame,
/// only the rectangle that changed, its unchanged pixels transparent: small files for a mostly static scene.
struct GifSink {
    /// Created with the first frame, whose NeuQuant palette becomes the file's global palette.
    encoder: Option<gif::Encoder<std::io::BufWriter<std::fs::File>>>,
    file: Option<std::fs::File>,
    palette: Option<color_quant::NeuQuant>,
    previous: Vec<u8>,
    width: usize,
    height: usize,
    delay_cs: u16,
}

impl GifSink {
    /// The bounding box (x0, y0, x1, y1) of pixels that differ from the previous frame.
    fn changed_box(&self, rgb: &[u8]) -> Option<(usize, usize, usize, usize)> {
        if self.previous.is_empty() {
            return Some((0, 0, self.width, self.height));
        }
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for y in 0..self.height {
            for x in 0..self.width {
                let i = (y * self.width + x) * 3;
                if rgb[i..i + 3] != self.previous[i..i + 3] {
                    (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1));
                }
            }
        }
        (x0 != usize::MAX).then_some((x0, y0, x1, y1))
    }

    fn palette_for(&mut self, rgb: &[u8]) -> &color_quant::NeuQuant {
        self.palette.get_or_insert_with(|| {
            let rgba: Vec<u8> = rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
            color_quant::NeuQuant::new(10, GIF_COLORS, &rgba)
        })
    }
}

impl FrameSink for GifSink {
    fn push(&mut self, rgb: &[u8]) -> Result<(), String> {
        let first = self.previous.is_empty();
        let (x0, y0, x1, y1) = self.changed_box(rgb).unwrap_or((0, 0, 1, 1));
        let (w, width) = (x1 - x0, self.width);
        let previous = std::mem::take(&mut self.previous);
        let quant = self.palette_for(rgb);
        let mut indices = Vec::with_capacity(w * (y1 - y0));
        for y in y0..y1 {
            for x in x0..x1 {
                let i = (y * width + x) * 3;
                let p = &rgb[i..i + 3];
                let same = !first && previous[i..i + 3] == *p;
                indices.push(if same { TRANSPARENT } else { quant.index_of(&[p[0], p[1], p[2], 255]) as u8 });
            }
        }
        let mut palette = quant.color_map_rgb();
        palette.resize(3 * (GIF_COLORS + 1), 0);
        if let Some(file) = self.file.take() {
            let mut encoder = gif::Encoder::new(std::io::BufWriter::new(file), width as u16, self.height as u16, &palette).map_err(|e| e.to_string())?;
            encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| e.to_string())?;
            self.encoder = Some(encoder);
        }
        let frame = gif::Frame {
            left: x0 as u16, top: y0 as u16, width: w as u16, height: (y1 - y0) as u16, delay: self.delay_cs,
            transparent: Some(TRANSPARENT), dispose: gif::DisposalMethod::Keep, buffer: indices.into(),
            ..gif::Frame::default()
        };
        self.encoder.as_mut().expect("created above").write_frame(&frame).map_err(|e| e.to_string())?;
        self.previous = rgb.to_vec();
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), String> {
        let encoder = self.encoder.ok_or("no frames were rendered")?;
        let mut writer = encoder.into_inner().map_err(|e| e.to_string())?;
        writer.flush().map_err(|e| e.to_string())
    }
}

struct FfmpegSink {
    child: std::process::Child,
}

impl FrameSink for FfmpegSink {
    fn push(&mut self, rgb: &[u8]) -> Result<(), String> {
        self.child.stdin.as_mut().expect("piped").write_all(rgb).map_err(|e| e.to_string())
    }

    fn finish(mut self: Box<Self>) -> Result<(), String> {
        drop(self.child.stdin.take());
        let status = self.child.wait().map_err(|e| e.to_string())?;
        if status.success() { Ok(()) } else { Err(format!("ffmpeg exited with {status}")) }
    }
}

fn open_sink(path: &Path, width: i32, height: i32, fps: f64) -> Result<Box<dyn FrameSink>, AnimationError> {
    let write_err = |message: String| AnimationError::Write { path: path.display().to_string(), message };
    match path.extension().and_then(|e| e.to_str()) {
        Some("gif") => {
            let file = std::fs::File::create(path).map_err(|e| write_err(e.to_string()))?;
            let delay_cs = (100.0 / fps).round() as u16;
            Ok(Box::new(GifSink { encoder: None, file: Some(file), palette: None, previous: Vec::new(), width: width as usize, height: height as usize, delay_cs }))
        }
        Some("mp4") => {
            let child = std::process::Command::new("ffmpeg")
                .args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", &format!("{width}x{height}")])
                .args(["-r", &format!("{fps}"), "-i", "-", "-pix_fmt", "yuv420p", "-vcodec", "libx264"])
                .arg(path)
                .stdin(std::process::Stdio::piped())
                .spawn()
                .map_err(|e| match e.kind() {
                    std::io::ErrorKind::NotFound => write_err("writing .mp4 needs ffmpeg, which is not installed (`apt-get install ffmpeg`); or write a .gif".into()),
                    _ => write_err(format!("cannot start ffmpeg: {e}")),
                })?;
            Ok(Box::new(FfmpegSink { child }))
        }
        _ => Err(AnimationError::Format(path.display().to_string())),
    }
}

/// Summary of a rendered animation.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RenderSummary {
    pub frames: usize,
    /// Per episode: whether the whole chain succeeded.
    pub chain_success: Vec<bool>,
}

/// Runs the chain `episodes` times from fresh resets and writes the animation to `out`.
///
/// # Errors
/// Missing OpenGL (with the package to install), missing policies, simulation or write failures.
pub fn render_chain(req: &RenderRequest<'_>, out: &Path) -> Result<RenderSummary, AnimationError> {
    let all = req.cfg.chains.of(req.task);
    let (available, mut policies) = load_trained_prefix(req.policies_dir, req.task, all, req.seed)?;
    let stages = &all[..available];
    let names: Vec<String> = stages.iter().map(|s| s.name.clone()).collect();
    let mut env = TaskEnv::new(req.task, req.cfg.env.clone())?;
    let mut renderer = OffscreenRenderer::new(env.sim().model(), req.width, req.height, "front")?;
    let fps = 20.0 / req.frame_every.max(1) as f64;
    // Frames go to a temporary file beside `out`, renamed over it only when the animation is complete: a
    // failed render leaves an existing file as it was.
    let tmp = temporary_path(out);
    let mut sink = open_sink(&tmp, req.width, req.height, fps).map_err(|e| rename_in_error(e, &tmp, out))?;
    let (mut frames, mut chain_success, mut failure) = (0, Vec::new(), None::<String>);
    for e in 0..req.episodes {
        env.reset(eval_seed(req.seed, 0, e));
        let run = run_chain(&mut env, stages, &mut policies, stages.len(), StageLimits::of(&req.cfg.training), &mut |env, k, t| {
            if t % req.frame_every.max(1) != 0 || failure.is_some() {
                return;
            }
            let caption = format!("{}  episode {}  stage {} ({}/{})  step {}", req.task, e + 1, names[k], k + 1, names.len(), t);
            let rgb = renderer.render(env.sim_mut().data_mut(), &caption);
            match sink.push(rgb) {
                Ok(()) => frames += 1,
                Err(err) => failure = Some(err),
            }
        })?;
        chain_success.push(run.passed(stages, stages.len()));
    }
    let write_err = |message: String| AnimationError::Write { path: out.display().to_string(), message };
    let finished = match failure {
        Some(message) => Err(write_err(message)),
        None => sink.finish().map_err(write_err).and_then(|()| std::fs::rename(&tmp, out).map_err(|e| write_err(e.to_string()))),
    };
    if finished.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    finished.map(|()| RenderSummary { frames, chain_success })
}

/// `dir/.name.tmp.ext` for `dir/name.ext` (the extension kept: ffmpeg picks the format from it).
fn temporary_path(out: &Path) -> std::path::PathBuf {
    let name = out.file_name().map_or_else(|| "animation".into(), |n| n.to_string_lossy().into_owned());
    let ext = out.extension().map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    out.with_file_name(format!(".{name}.tmp{ext}"))
}

/// An error about the temporary file, reported with the path the user gave.
fn rename_in_error(e: AnimationError, tmp: &Path, out: &Path) -> AnimationError {
    match e {
        AnimationError::Write { message, .. } => AnimationError::Write { path: out.display().to_string(), message: message.replace(&tmp.display().to_string(), &out.display().to_string()) },
        AnimationError::Format(_) => AnimationError::Format(out.display().to_string()),
        other => other,
    }
}
