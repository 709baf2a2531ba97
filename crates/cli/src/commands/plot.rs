//! `skillchain plot`: redraw learning curves from run directories' CSVs, several runs overlaid.
use anyhow::{bail, Context};
use clap::Args;
use skillchain_pipeline::curves::read_csv;
use skillchain_pipeline::plot::{plot_curves, Series};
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
}

/// Draws one PNG per stage with every run that has that stage.
pub fn run(args: &PlotArgs) -> anyhow::Result<()> {
    let mut by_stage: BTreeMap<String, Vec<(String, Vec<_>)>> = BTreeMap::new();
    for run in &args.runs {
        let entries = std::fs::read_dir(run).with_context(|| format!("reading run directory {}", run.display()))?;
        for entry in entries.flatten() {
            let csv = entry.path().join("train.csv");
            if csv.exists() {
                let stage = entry.file_name().to_string_lossy().to_string();
                let label = run.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
                by_stage.entry(stage).or_default().push((label, read_csv(&csv)?));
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
