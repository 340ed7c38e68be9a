//! What older recordings ran with, in one place: for every setting, task setting and
//! controller parameter added (or whose default changed) after recordings were made
//! without it, the value those recordings ran with. Replay lays a recording's header
//! (its `sim.*`, `task.*` and `controller.*` keys) over these tables, so a key the
//! header lacks takes the value the recording ran with and replay stays bit for bit.
//! The domain types (`SimConfig`, the task configs, the controllers) carry today's
//! defaults only; adding a setting means one row here when it changes what a recording
//! without it would do.

use crate::controllers::Controller;
use crate::sim::SimConfig;
use std::collections::BTreeMap;

/// The simulator settings a recording's missing `sim.*` keys take: the defaults the
/// first recordings ran with (dt 0.01 × 2), every switch added after them off (a
/// recording that lacks one ran without it: hard joint stops, split branches, the whole
/// hand, reset colliders, sampled collision pairs, acceleration limits, the chatter
/// stop), exact hulls, and Rapier's own contact prediction (0.02 m) and recycling (on).
pub fn sim_config() -> SimConfig {
    SimConfig {
        dt: 0.01,
        substeps: 2,
        hard_joint_stops: false,
        split_branches: false,
        whole_hand: false,
        contact_prediction: 0.02,
        contact_recycling: true,
        reset_colliders: false,
        hull_vertices: 0,
        sampled_collision_pairs: false,
        acceleration_limits: false,
        chatter_stop: false,
        ..SimConfig::default()
    }
}

/// Task settings added after recordings were made without them, with the value those
/// recordings ran with: (task, field, JSON value).
pub const TASK_SETTINGS: &[(&str, &str, &str)] = &[
    ("push", "aim_frequency", "0.0"),
    ("push", "hand_clearance", "null"),
    ("reach", "reachable_targets", "false"),
    ("reach_pose", "reachable_targets", "false"),
    ("reach_gaze", "reachable_targets", "false"),
    ("singular_start", "reachable_targets", "false"),
    ("obstacle_wall", "start_searches", "1"),
    ("obstacle_pole", "start_searches", "1"),
    ("obstacle_window", "start_searches", "1"),
    ("obstacle_window", "fit_window", "false"),
    ("obstacle_moving", "start_searches", "1"),
    ("obstacle_moving", "clear_fall", "false"),
    ("press", "standoff", "0.0"),
    ("press", "control_filter", "0.1"),
    ("press", "hold_orientation", "false"),
    ("slide", "standoff", "0.0"),
    ("slide", "control_filter", "0.1"),
    ("slide", "hold_orientation", "false"),
    ("track", "table_clearance", "null"),
    ("reach", "paced", "false"),
    ("reach_pose", "paced", "false"),
    ("reach_gaze", "paced", "false"),
    ("singular_start", "paced", "false"),
    ("obstacle_wall", "paced", "false"),
    ("obstacle_pole", "paced", "false"),
    ("obstacle_window", "paced", "false"),
    ("obstacle_moving", "paced", "false"),
    ("press", "paced", "false"),
    ("slide", "paced", "false"),
    ("push", "paced", "false"),
    ("unreachable", "paced", "false"),
];

/// Controller parameters added after recordings were made without them, with the value
/// those recordings ran with: (controller, parameter, JSON value). A wrapper's recording
/// (minjerk, detour) also takes the rows of the controller it wraps.
pub const CONTROLLER_PARAMETERS: &[(&str, &str, &str)] = &[
    ("dls", "task_acceleration", "0"),
    ("dls_pose", "task_acceleration", "0"),
    ("nullspace", "task_acceleration", "0"),
    ("qp", "smoothing", "0"),
    ("qp", "task_acceleration", "0"),
    ("qp", "clear_task_acceleration", "0"),
    ("minjerk", "max_speed", "0"),
    ("detour", "aim_frequency", "0"),
];

/// Adds to `params` (a recorded header's `task.*` fields) every setting of `task` the
/// recording lacks, with the value it ran with ([`TASK_SETTINGS`]).
pub fn fill_task_settings(task: &str, params: &mut BTreeMap<String, String>) {
    for &(name, field, value) in TASK_SETTINGS {
        if name == task && !params.contains_key(field) {
            params.insert(field.into(), value.into());
        }
    }
}

/// The value `controller`'s parameter `name` takes when a recording lacks it
/// ([`CONTROLLER_PARAMETERS`]: the controller's own rows first, then those of the one it
/// wraps, and so on down, as a minimum-jerk reference around `detour` wraps `qp`);
/// `None` when today's default is what recordings ran with.
pub fn controller_parameter(controller: &dyn Controller, name: &str) -> Option<&'static str> {
    std::iter::successors(Some(controller), |c| c.wrapped())
        .find_map(|c| CONTROLLER_PARAMETERS.iter().find(|&&(of, p, _)| of == c.name() && p == name).map(|r| r.2))
}
