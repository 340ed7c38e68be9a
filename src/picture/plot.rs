//! `reachlab plot`: an episode's time series in five panels.

use super::{canvas, drawing_error, episode_title};
use crate::error::Result;
use crate::record::RecordedEpisode;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Draws five panels of a recorded episode into a PNG of `size` pixels: the task's error
/// (for reaching tasks the hand's distance to its target, m) against its success
/// tolerance; every joint position scaled to its limits, (q − lower)/(upper − lower), so
/// 0 and 1 are the limits; commanded (dashed) and achieved (solid) joint velocities
/// (rad/s); each joint's commanded acceleration over its limit, (q̇ᶜₖ − q̇ᶜₖ₋₁)/(Δt a),
/// so ±1 are the limits; and the reward terms with their sum. Time (s, simulated) on
/// every x axis.
pub fn plot(episode: &RecordedEpisode, out: &Path, size: (u32, u32)) -> Result<()> {
    let root = canvas(out, size, &episode_title(episode))?;
    let panels = root.split_evenly((3, 2));
    let t_end = episode.duration_s().max(1e-3);
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error + '_>> {
        error_panel(&panels[0], episode, t_end)?;
        limits_panel(&panels[1], episode, t_end)?;
        velocity_panel(&panels[2], episode, t_end)?;
        acceleration_panel(&panels[3], episode, t_end)?;
        reward_panel(&panels[4], episode, t_end)?;
        Ok(())
    };
    draw().map_err(|e| drawing_error(out, e))?;
    root.present().map_err(|e| drawing_error(out, e))
}

/// A y range covering `values` with 5 % margin (and never empty).
fn span(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    lo - pad..hi + pad
}

fn joint_color(i: usize) -> RGBColor {
    let c = Palette99::pick(i).to_rgba();
    RGBColor(c.0, c.1, c.2)
}

fn seconds(ns: u64) -> f64 {
    ns as f64 * 1e-9
}

fn error_panel(area: &Area, e: &RecordedEpisode, t_end: f64) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let unit = e.header().get("task_error_unit").map_or("", String::as_str);
    let tolerance: Option<f64> = e.header().get("task.tolerance").and_then(|t| t.parse().ok());
    let y = span(e.rewards.iter().map(|r| r.error).chain(tolerance).chain([0.0]));
    let mut chart = ChartBuilder::on(area)
        .caption(format!("task error ({unit}) and success tolerance"), ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, y)?;
    chart.configure_mesh().light_line_style(WHITE).x_desc("time (s)").y_desc(format!("error ({unit})")).draw()?;
    chart
        .draw_series(LineSeries::new(e.rewards.iter().map(|r| (r.time_s, r.error)), BLUE.stroke_width(2)))?
        .label("error")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    if let Some(tol) = tolerance {
        chart
            .draw_series(DashedLineSeries::new([(0.0, tol), (t_end, tol)], 8, 5, RED.stroke_width(2)))?
            .label(format!("tolerance {tol} {unit}"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    Ok(())
}

fn limits_panel(area: &Area, e: &RecordedEpisode, t_end: f64) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .caption("joint positions against their limits", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, -0.05..1.05)?;
    chart.configure_mesh().light_line_style(WHITE).x_desc("time (s)").y_desc("(q − lower) / (upper − lower)").draw()?;
    for bound in [0.0, 1.0] {
        chart.draw_series(DashedLineSeries::new([(0.0, bound), (t_end, bound)], 8, 5, RED.stroke_width(2)))?;
    }
    for (i, (name, limits)) in e.model.joint_names().zip(e.model.limits()).enumerate() {
        let range = (limits.upper - limits.lower).max(1e-12);
        let points = e.joints.iter().filter_map(|s| {
            s.position.get(i).map(|q| (seconds(s.time_ns), ((q - limits.lower) / range).clamp(-0.05, 1.05)))
        });
        let color = joint_color(i);
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))?
            .label(name.to_string())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 12))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn velocity_panel(area: &Area, e: &RecordedEpisode, t_end: f64) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let y = span(e.joints.iter().flat_map(|s| s.velocity.iter().chain(&s.command).copied()));
    let mut chart = ChartBuilder::on(area)
        .caption("joint velocity: commanded (dashed) and achieved (solid)", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, y)?;
    chart.configure_mesh().light_line_style(WHITE).x_desc("time (s)").y_desc("q̇ (rad/s)").draw()?;
    for i in 0..e.model.dof() {
        let color = joint_color(i);
        let series = |field: fn(&crate::record::JointSample) -> &Vec<f64>| {
            e.joints.iter().filter_map(move |s| field(s).get(i).map(|v| (seconds(s.time_ns), *v))).collect::<Vec<_>>()
        };
        chart.draw_series(LineSeries::new(series(|s| &s.velocity), color.stroke_width(2)))?;
        chart.draw_series(DashedLineSeries::new(series(|s| &s.command), 6, 4, color.stroke_width(1)))?;
    }
    Ok(())
}

fn acceleration_panel(
    area: &Area,
    e: &RecordedEpisode,
    t_end: f64,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    // Per joint: (time, commanded acceleration over the joint's limit) at every tick.
    let series: Vec<Vec<(f64, f64)>> = (e.model.roles().acceleration.iter().enumerate())
        .map(|(i, limit)| {
            e.joints
                .windows(2)
                .filter_map(|w| {
                    let dt = seconds(w[1].time_ns.saturating_sub(w[0].time_ns));
                    let change = w[1].command.get(i)? - w[0].command.get(i)?;
                    (dt > 0.0).then(|| (seconds(w[1].time_ns), change / dt / limit))
                })
                .collect()
        })
        .collect();
    let y = span(series.iter().flatten().map(|&(_, a)| a).chain([-1.0, 1.0]));
    let mut chart = ChartBuilder::on(area)
        .caption("commanded acceleration over its limit", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, y)?;
    chart.configure_mesh().light_line_style(WHITE).x_desc("time (s)").y_desc("Δq̇ᶜ / (Δt · a_max)").draw()?;
    for bound in [-1.0, 1.0] {
        chart.draw_series(DashedLineSeries::new([(0.0, bound), (t_end, bound)], 8, 5, RED.stroke_width(2)))?;
    }
    for (i, points) in series.into_iter().enumerate() {
        chart.draw_series(LineSeries::new(points, joint_color(i).stroke_width(2)))?;
    }
    Ok(())
}

fn reward_panel(area: &Area, e: &RecordedEpisode, t_end: f64) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let y = span(e.rewards.iter().flat_map(|r| r.values.iter().copied().chain([r.total])));
    let mut chart = ChartBuilder::on(area)
        .caption("reward terms", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..t_end, y)?;
    chart.configure_mesh().light_line_style(WHITE).x_desc("time (s)").y_desc("reward per step").draw()?;
    for (i, name) in e.reward_names.iter().enumerate() {
        let color = joint_color(i + 3);
        let points = e.rewards.iter().map(|r| (r.time_s, r.values.get(i).copied().unwrap_or(0.0)));
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    chart
        .draw_series(LineSeries::new(e.rewards.iter().map(|r| (r.time_s, r.total)), BLACK.stroke_width(2)))?
        .label("total")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    Ok(())
}
