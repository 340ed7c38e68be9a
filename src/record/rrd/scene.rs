//! The task's scene (objects, target, tolerance) and the robot's contacts.

use super::TIMELINE;
use super::geometry::{color, log_solid, transform};
use crate::record::touch::{SCENE_CONTACT_RGBA, SELF_CONTACT_RGBA};
use crate::record::{FORCE_SCALE, RecordedEpisode, Shape};
use ::rerun::{Arrows3D, Clear, EntityPath, Points3D, RecordingStream, RecordingStreamResult};

/// Logs every `/scene` publication up to `until_s` (s): an object's solid when it
/// appears or changes shape or colour, its pose when it moves, a clear when it goes;
/// and every `/contacts` publication (points, and force arrows of |F| ×
/// [`FORCE_SCALE`]). Returns the number of scene entities.
pub(super) fn log(rec: &RecordingStream, episode: &RecordedEpisode, until_s: f64) -> RecordingStreamResult<usize> {
    let mut shown: Vec<(EntityPath, Shape)> = Vec::new();
    for (t, shapes) in episode.scene.iter().take_while(|(t, _)| *t <= until_s + 1e-9) {
        rec.set_duration_secs(TIMELINE, *t);
        let mut present = Vec::with_capacity(shapes.len());
        for (k, shape) in shapes.iter().enumerate() {
            // One object may be several solids; they are told apart by their order.
            let nth = shapes[..k].iter().filter(|s| s.id == shape.id).count();
            let path =
                EntityPath::from_iter(["world", "scene", shape.id.as_str(), &format!("solid{nth}")].map(Into::into));
            let before = shown.iter().position(|(p, _)| *p == path);
            let old = before.map(|i| &shown[i].1);
            if old.is_none_or(|o| o.geometry != shape.geometry || o.rgba != shape.rgba) {
                log_solid(rec, &path, &shape.geometry, shape.rgba, false)?;
            }
            if old.is_none_or(|o| o.pose != shape.pose) {
                rec.log(path.clone(), &transform(&shape.pose))?;
            }
            match before {
                Some(i) => shown[i].1 = shape.clone(),
                None => shown.push((path.clone(), shape.clone())),
            }
            present.push(path);
        }
        for (path, _) in shown.iter().filter(|(p, _)| !present.contains(p)) {
            rec.log(path.clone(), &Clear::recursive())?;
        }
        shown.retain(|(p, _)| present.contains(p));
    }
    let entities = shown.len();
    for (t, contacts) in episode.contacts.iter().take_while(|(t, _)| *t <= until_s + 1e-9) {
        rec.set_duration_secs(TIMELINE, *t);
        if contacts.is_empty() {
            rec.log("world/contacts", &Clear::recursive())?;
            continue;
        }
        let f32s = |v: &nalgebra::Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
        let colors: Vec<_> = contacts
            .iter()
            .map(|c| color(if c.self_contact { SELF_CONTACT_RGBA } else { SCENE_CONTACT_RGBA }))
            .collect();
        let points = contacts.iter().map(|c| f32s(&c.point));
        rec.log(
            "world/contacts/points",
            &Points3D::new(points.clone()).with_colors(colors.clone()).with_radii([0.006]),
        )?;
        let forces = contacts.iter().map(|c| f32s(&(c.force * FORCE_SCALE)));
        rec.log("world/contacts/forces", &Arrows3D::from_vectors(forces).with_origins(points).with_colors(colors))?;
    }
    Ok(entities)
}
