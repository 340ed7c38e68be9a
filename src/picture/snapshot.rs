//! `reachlab snapshot`: the arm, target and obstacles at one moment, in three
//! orthographic views.

use super::silhouette::{convex_hull, surface_points};
use super::{canvas, check_size, drawing_error, episode_title, register_font};
use crate::error::{Error, Result};
use crate::model::{Geometry, RobotModel};
use crate::record::RecordedEpisode;
use crate::scene::SceneObject;
use nalgebra::{Isometry3, Vector3};
use plotters::prelude::*;
use std::path::Path;

/// A direction the scene is seen from (orthographic, z up in the side views).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum View {
    /// From in front of the robot (+x), looking back at it.
    Front,
    /// From the robot's right (−y).
    Side,
    /// From above (+z), the robot's front up the picture.
    Top,
}

impl View {
    /// (right, up, forward) unit axes of the view in world coordinates; `forward`
    /// points away from the viewer.
    fn axes(self) -> [Vector3<f64>; 3] {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        match self {
            View::Front => [y, z, -x],
            View::Side => [x, z, y],
            View::Top => [-y, x, -z],
        }
    }

    fn name(self) -> &'static str {
        match self {
            View::Front => "front (from +x)",
            View::Side => "right side (from −y)",
            View::Top => "top (from +z)",
        }
    }
}

/// One solid to draw.
struct Solid {
    points: Vec<Vector3<f64>>,
    rgba: [f32; 4],
}

/// Draws the recorded state at time `t` (s; the last recorded state at or before it)
/// into a PNG of `size` pixels: front, side and top views of every robot link's visual
/// shapes, the scene (table, target, obstacles, cube) as published at that time, the
/// hand's path so far (green) and the ground line. Fails if `t` is outside the
/// recording.
pub fn snapshot(episode: &RecordedEpisode, t: f64, out: &Path, size: (u32, u32)) -> Result<()> {
    let end = episode.duration_s();
    if !(0.0..=end + 1e-9).contains(&t) {
        return Err(Error::InvalidValue {
            what: "snapshot time --t".into(),
            why: format!("{t} s is outside the recording, which covers 0–{end:.3} s"),
        });
    }
    let state = episode.joints_at(t).ok_or_else(|| Error::InvalidValue {
        what: "snapshot time --t".into(),
        why: "the recording has no joint state".into(),
    })?;
    let model = &episode.model;
    let shapes = episode.scene_at(t).iter().map(|s| (s.id.as_str(), &s.geometry, &s.pose, s.rgba));
    let solids = solids(model, &state.position, shapes)?;
    let mut poses = model.new_link_poses();
    let hand = model.roles().hand;
    let mut path = Vec::new();
    for s in episode.joints.iter().take_while(|s| s.time_ns <= state.time_ns) {
        if model.forward_kinematics(&s.position, &mut poses).is_ok() {
            path.push(poses.get(hand).translation.vector);
        }
    }
    let title = format!("{} · t = {:.2} s", episode_title(episode), state.time_ns as f64 * 1e-9);
    let root = canvas(out, size, &title)?;
    draw_views(&root, &solids, &path).map_err(|e| drawing_error(out, e))?;
    root.present().map_err(|e| drawing_error(out, e))
}

/// An RGB picture in memory: `width × height` pixels, row by row from the top, 3 bytes
/// (red, green, blue) each.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// `width × height × 3` bytes.
    pub data: Vec<u8>,
}

/// The robot at `q` and the scene `objects` (the ground left out) in the
/// three views of [`snapshot`], drawn into memory (what a gym env's `render` returns).
pub fn render(model: &RobotModel, q: &[f64], objects: &[SceneObject], size: (u32, u32)) -> Result<RgbImage> {
    let what = Path::new("render");
    check_size(what, size)?;
    register_font();
    let shapes = objects.iter().map(|o| (o.id.as_str(), &o.geometry, &o.pose, o.rgba));
    let solids = solids(model, q, shapes)?;
    let mut data = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut data, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| drawing_error(what, e))?;
        draw_views(&root, &solids, &[]).map_err(|e| drawing_error(what, e))?;
        root.present().map_err(|e| drawing_error(what, e))?;
    }
    Ok(RgbImage { width: size.0, height: size.1, data })
}

/// Every link's visual shapes at `q` and every scene shape but the ground, as solids.
fn solids<'a>(
    model: &RobotModel,
    q: &[f64],
    shapes: impl Iterator<Item = (&'a str, &'a Geometry, &'a Isometry3<f64>, [f32; 4])>,
) -> Result<Vec<Solid>> {
    let poses = model.link_poses(q)?;
    let mut solids = Vec::new();
    for (link, pose) in model.links().iter().zip(poses.as_slice()) {
        for visual in &link.visuals {
            solids.push(solid(&visual.geometry, &(pose * visual.origin), visual.rgba));
        }
    }
    for (_, geometry, pose, rgba) in shapes.filter(|(id, ..)| *id != "ground") {
        solids.push(solid(geometry, pose, rgba));
    }
    solids.retain(|s| !s.points.is_empty());
    Ok(solids)
}

/// The front, side and top views side by side on `root`.
fn draw_views<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    solids: &[Solid],
    path: &[Vector3<f64>],
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for (area, view) in root.split_evenly((1, 3)).iter().zip([View::Front, View::Side, View::Top]) {
        draw_view(area, view, solids, path)?;
    }
    Ok(())
}

fn solid(geometry: &Geometry, pose: &Isometry3<f64>, rgba: [f32; 4]) -> Solid {
    let mut points = Vec::new();
    surface_points(geometry, pose, &mut points);
    Solid { points, rgba }
}

fn color(rgba: [f32; 4], scale: f32) -> RGBAColor {
    let c = |x: f32| (x * scale * 255.0).clamp(0.0, 255.0) as u8;
    RGBAColor(c(rgba[0]), c(rgba[1]), c(rgba[2]), rgba[3].clamp(0.15, 1.0) as f64)
}

fn draw_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    view: View,
    solids: &[Solid],
    path: &[Vector3<f64>],
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let [right, up, forward] = view.axes();
    let project = |p: &Vector3<f64>| (p.dot(&right), p.dot(&up));
    // Frame every solid, with equal scales on both axes.
    let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
    for p in solids.iter().flat_map(|s| &s.points) {
        let (x, y) = project(p);
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    if view != View::Top {
        lo.1 = lo.1.min(0.0); // show the ground
    }
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (f64::from(w.max(1)), f64::from(h.saturating_sub(60).max(1)));
    let centre = (0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1));
    let scale = ((hi.0 - lo.0) / w).max((hi.1 - lo.1) / h).max(1e-6) * 1.1; // m per pixel
    let (half_w, half_h) = (0.5 * w * scale, 0.5 * h * scale);
    let mut chart = ChartBuilder::on(area)
        .caption(view.name(), ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(25)
        .y_label_area_size(35)
        .build_cartesian_2d(centre.0 - half_w..centre.0 + half_w, centre.1 - half_h..centre.1 + half_h)?;
    chart.configure_mesh().light_line_style(WHITE).label_style(("sans-serif", 12)).draw()?;
    if view != View::Top {
        let ground = [(centre.0 - half_w, 0.0), (centre.0 + half_w, 0.0)];
        chart.draw_series(LineSeries::new(ground, BLACK.stroke_width(2)))?;
    }
    // Painter's order: the farthest solid first.
    let depth = |s: &Solid| s.points.iter().map(|p| p.dot(&forward)).sum::<f64>() / s.points.len() as f64;
    let mut order: Vec<&Solid> = solids.iter().collect();
    order.sort_by(|a, b| depth(b).total_cmp(&depth(a)));
    for s in order {
        let mut flat: Vec<(f64, f64)> = s.points.iter().map(project).collect();
        let hull = convex_hull(&mut flat);
        chart.draw_series([Polygon::new(hull.clone(), color(s.rgba, 1.0).filled())])?;
        let mut outline = hull;
        outline.extend(outline.first().copied());
        chart.draw_series([PathElement::new(outline, color(s.rgba, 0.6).stroke_width(1))])?;
    }
    chart.draw_series(LineSeries::new(path.iter().map(project), GREEN.stroke_width(2)))?;
    Ok(())
}
