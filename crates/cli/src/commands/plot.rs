//! `skillchain plot`: redraw learning curves from run directories' CSVs, several runs overlaid.
use anyhow::{bail, Context};
use clap::Args;
use skillchain_pipeline::curves::read_csv;
use skillchain_pipeline::plot::{plot_curves, plot_versus_steps, Series, StepSeries};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arguments of `plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// One or more run directories.
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Output directory for `<stage>.png` (default: the first run directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Instead, one figure `success_vs_env_steps.png`: each run's stages in chain order on a cumulative
    /// env-step axis (a decomposed chain against an end-to-end run on the same budget scale).
    #[arg(long)]
    pub versus_steps: bool,
}

/// The learned stages of a run directory in chain order, each with its CSV rows.
fn stages_in_order(run: &std::path::Path) -> anyhow::Result<Vec<Vec<skillchain_pipeline::curves::EpisodeLog>>> {
    let meta: skillchain_pipeline::store::RunMeta = serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).with_context(|| format!("reading {}/run.json", run.display()))?)
        .with_context(|| format!("parsing {}/run.json", run.display()))?;
    let task: skillchain_tasks::TaskKind = meta.task.parse()?;
    let cfg = skillchain_pipeline::store::stored_config(run)?.with_context(|| format!("{} has no config.toml", run.display()))?;
    let mut out = Vec::new();
    for stage in cfg.chains.of(task).iter().filter(|s| s.skill.is_learned()) {
        let csv = run.join(&stage.name).join("train.csv");
        if csv.exists() {
            out.push(read_csv(&csv)?);
        }
    }
    anyhow::ensure!(!out.is_empty(), "no learned stage of {} has a train.csv", run.display());
    Ok(out)
}

fn label(run: &std::path::Path) -> String {
    run.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default()
}

/// Draws `success_vs_env_steps.png` of every run.
fn versus_steps(args: &PlotArgs) -> anyhow::Result<()> {
    let runs = args.runs.iter().map(|r| stages_in_order(r)).collect::<anyhow::Result<Vec<_>>>()?;
    let series: Vec<StepSeries<'_>> = args.runs.iter().zip(&runs).map(|(r, stages)| StepSeries { label: label(r), stages: stages.iter().map(Vec::as_slice).collect() }).collect();
    let out = args.out.clone().unwrap_or_else(|| args.runs[0].clone());
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create the output directory {}", out.display()))?;
    let path = out.join("success_vs_env_steps.png");
    plot_versus_steps(&path, "success of the stage in training vs cumulative env steps", &series).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    println!("{}", path.display());
    Ok(())
}

/// Draws one PNG per stage with every run that has that stage.
pub fn run(args: &PlotArgs) -> anyhow::Result<()> {
    if args.versus_steps {
        return versus_steps(args);
    }
    let mut by_stage: BTreeMap<String, Vec<(String, Vec<_>)>> = BTreeMap::new();
    for run in &args.runs {
        let entries = std::fs::read_dir(run).with_context(|| format!("reading run directory {}", run.display()))?;
        for entry in entries.flatten() {
            let csv = entry.path().join("train.csv");
            if csv.exists() {
                let stage = entry.file_name().to_string_lossy().to_string();
                by_stage.entry(stage).or_default().push((label(run), read_csv(&csv)?));
            }
        }
    }
    if by_stage.is_empty() {
        bail!("no <stage>/train.csv found in {:?}", args.runs);
    }
    let out = args.out.clone().unwrap_or_else(|| args.runs[0].clone());
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create the output directory {}", out.display()))?;
    for (stage, runs) in &by_stage {
        let series: Vec<Series<'_>> = runs.iter().map(|(label, rows)| Series { label: label.clone(), rows }).collect();
        let path = out.join(format!("{stage}.png"));
        // Write-probe first so that an unwritable place is reported with the OS's reason, not the
        // bitmap backend's internal error.
        let probe = path.with_extension("probe");
        std::fs::write(&probe, b"").with_context(|| format!("cannot write {}", path.display()))?;
        let _ = std::fs::remove_file(&probe);
        plot_curves(&path, &format!("stage '{stage}'"), &series).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        println!("{}", path.display());
    }
    Ok(())
}
