//! Learning-curve figures (PNG): moving-average reward and success rate per episode, like the paper's
//! Figures 5-7; several runs can be overlaid. The font is embedded (DejaVu Sans), so no system fonts needed.
use crate::curves::EpisodeLog;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
        // Registration only fails for an invalid font file, which the bundled one is not.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// One labelled curve set.
pub struct Series<'a> {
    pub label: String,
    pub rows: &'a [EpisodeLog],
}

/// Error of a plot.
pub type PlotError = Box<dyn std::error::Error + Send + Sync>;

const COLORS: [RGBColor; 6] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189), RGBColor(255, 127, 14), RGBColor(23, 190, 207)];

/// Draws the moving-average return (top) and moving success rate (bottom) of one or more runs.
///
/// # Errors
/// Drawing or file errors.
pub fn plot_curves(path: &Path, title: &str, series: &[Series<'_>]) -> Result<(), PlotError> {
    register_font();
    let tmp = path.with_extension("tmp.png");
    {
        let root = BitMapBackend::new(&tmp, (900, 700)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 22))?;
        let (top, bottom) = root.split_vertically(340);
        let max_ep = series.iter().flat_map(|s| s.rows.last()).map(|r| r.episode + 1).max().unwrap_or(1).max(2) as f64;
        let (lo, hi) = return_range(series);
        draw_panel(&top, "moving-average reward", max_ep, lo..hi, series, |r| r.moving_return)?;
        draw_panel(&bottom, "moving success rate", max_ep, 0.0..1.05, series, |r| r.success_rate)?;
        root.present()?;
    }
    std::fs::rename(&tmp, path)?;
    Ok(())
}

fn return_range(series: &[Series<'_>]) -> (f64, f64) {
    let vals = series.iter().flat_map(|s| s.rows.iter().map(|r| r.moving_return));
    let (lo, hi) = vals.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi { (-1.0, 0.0) } else if (hi - lo).abs() < 1e-9 { (lo - 1.0, hi + 1.0) } else { (lo, hi + 0.05 * (hi - lo)) }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    y_label: &str,
    max_ep: f64,
    y: std::ops::Range<f64>,
    series: &[Series<'_>],
    value: impl Fn(&EpisodeLog) -> f64,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..max_ep, y)?;
    chart.configure_mesh().x_desc("episode").y_desc(y_label).label_style(("sans-serif", 14)).draw()?;
    for (i, s) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(s.rows.iter().map(|r| (r.episode as f64, value(r))), color.stroke_width(2)))?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
    }
    if series.len() > 1 || !series.is_empty() {
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 13)).draw()?;
    }
    Ok(())
}

/// The per-stage figure written during training.
///
/// # Errors
/// Drawing or file errors.
pub fn plot_stage_curves(path: &Path, stage: &str, rows: &[EpisodeLog]) -> Result<(), PlotError> {
    plot_curves(path, &format!("stage '{stage}'"), &[Series { label: stage.to_string(), rows }])
}

/// One run on a cumulative env-step axis: its learned stages' CSVs in chain order.
pub struct StepSeries<'a> {
    pub label: String,
    pub stages: Vec<&'a [EpisodeLog]>,
}

/// The moving training success of the stage in training against the run's cumulative env steps: a chain's
/// stages follow one another on the axis (stage k starts where stage k-1's steps end), so a decomposed
/// chain and an end-to-end run are drawn on the same budget scale. Stage boundaries are marked.
///
/// # Errors
/// Drawing or file errors.
pub fn plot_versus_steps(path: &Path, title: &str, runs: &[StepSeries<'_>]) -> Result<(), PlotError> {
    register_font();
    let tmp = path.with_extension("tmp.png");
    {
        let root = BitMapBackend::new(&tmp, (900, 420)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 20))?;
        let total = |r: &StepSeries<'_>| r.stages.iter().map(|s| s.last().map_or(0, |l| l.env_steps)).sum::<u64>();
        let max_x = runs.iter().map(total).max().unwrap_or(1).max(1) as f64;
        let mut chart = ChartBuilder::on(&root).margin(12).x_label_area_size(36).y_label_area_size(56).build_cartesian_2d(0.0..max_x, 0.0..1.05)?;
        chart.configure_mesh().x_desc("cumulative env steps").y_desc("moving training success").label_style(("sans-serif", 14)).draw()?;
        for (i, run) in runs.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let mut offset = 0u64;
            let mut points = Vec::new();
            for stage in &run.stages {
                points.extend(stage.iter().map(|r| ((offset + r.env_steps) as f64, r.success_rate)));
                offset += stage.last().map_or(0, |l| l.env_steps);
                if run.stages.len() > 1 {
                    chart.draw_series(std::iter::once(PathElement::new(vec![(offset as f64, 0.0), (offset as f64, 1.05)], color.mix(0.3))))?;
                }
            }
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))?
                .label(run.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        }
        chart.configure_series_labels().position(SeriesLabelPosition::UpperLeft).background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 13)).draw()?;
        root.present()?;
    }
    std::fs::rename(&tmp, path)?;
    Ok(())
}
