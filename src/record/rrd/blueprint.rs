//! The layout a viewer opens an exported episode with.

use super::TIMELINE;
use ::rerun::blueprint::components::{LoopMode, PanelState};
use ::rerun::blueprint::{
    Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial3DView, TextLogView, TimePanel, TimeSeriesView,
    Vertical,
};

/// A 3D view of `world` (two thirds of the width) beside, from top to bottom, the
/// task's error and rewards, the joint positions and velocities against their limits,
/// and the log; the time panel on [`TIMELINE`], playing once at `playback_speed` ×
/// real time; the blueprint and selection panels folded away. The 3D view leaves out
/// the 4 m ground slab, whose plane Rerun's own grid draws, so that it frames the robot
/// and the task's objects.
pub(super) fn layout(playback_speed: f64) -> Blueprint {
    let plots = Vertical::new([
        TimeSeriesView::new("task error and reward").with_origin("plots/task").into(),
        TimeSeriesView::new("joint positions (0 = lower limit, 1 = upper)").with_origin("plots/position").into(),
        TimeSeriesView::new("joint velocities (±1 = the limit)").with_origin("plots/velocity").into(),
        TextLogView::new("log").with_origin("log").into(),
    ])
    .with_row_shares([1.0, 1.0, 1.0, 0.6]);
    let scene =
        Spatial3DView::new("episode").with_origin("world").with_contents(["$origin/**", "- /world/scene/ground/**"]);
    let root = Horizontal::new([scene.into(), plots.into()]).with_column_shares([2.0, 1.0]);
    Blueprint::new(root)
        .with_time_panel(
            TimePanel::new().with_timeline(TIMELINE).with_playback_speed(playback_speed).with_loop_mode(LoopMode::Off),
        )
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
}
