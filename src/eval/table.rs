//! The cells of an evaluation as text: a Markdown table, a success grid, CSV, JSON.

use super::Cell;
use crate::error::{Error, Result};

/// How [`render`] writes the cells (`reachlab eval --format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Format {
    /// One Markdown row per task × controller with every figure.
    #[cfg_attr(feature = "cli", value(name = "md"))]
    Markdown,
    /// Success rates only, tasks × controllers.
    Grid,
    /// One CSV line per task × controller with every figure.
    Csv,
    /// {"cells": [...], "episodes": N, "seed": S}.
    Json,
}

impl Format {
    /// The format named `md`, `grid`, `csv` or `json`, as `reachlab eval --format` takes it.
    pub fn named(name: &str) -> Result<Self> {
        match name {
            "md" => Ok(Self::Markdown),
            "grid" => Ok(Self::Grid),
            "csv" => Ok(Self::Csv),
            "json" => Ok(Self::Json),
            other => {
                Err(Error::UnknownName { kind: "eval format", name: other.into(), valid: "md, grid, csv, json".into() })
            }
        }
    }
}

/// The cells of an evaluation of `episodes` episodes per cell from seed `seed`, in
/// `format`, without a trailing newline: what `reachlab eval` prints.
pub fn render(cells: &[Cell], format: Format, episodes: u64, seed: u64) -> String {
    let text = match format {
        Format::Markdown => markdown(cells),
        Format::Grid => success_grid(cells),
        Format::Csv => csv(cells),
        Format::Json => serde_json::json!({ "cells": cells, "episodes": episodes, "seed": seed }).to_string(),
    };
    text.trim_end().to_string()
}

/// The cells as a Markdown table (one row per task × controller).
pub fn markdown(cells: &[Cell]) -> String {
    let mut out = String::from(
        "| task | controller | success | median t (s) | median final error | scene contact | self contact | max pen. (mm) | max limit viol. (mrad) | max stop corr. (mrad) | path (m) | saturated | peak cmd accel. (rad/s²) | of limit | reversals (/joint/s) | chatter stops |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cells {
        if c.infeasible.is_some() {
            out.push_str(&format!("| {} | {} | infeasible |{}\n", c.task, c.controller, " – |".repeat(13)));
            continue;
        }
        out.push_str(&format!(
            "| {} | {} | {:.0} % | {} | {} {} | {:.0} % | {:.0} % | {:.1} | {:.2} | {:.2} | {:.2} | {:.0} % | {:.0} | {:.2} | {:.0} | {:.0} % |\n",
            c.task,
            c.controller,
            100.0 * c.success_rate,
            c.median_time_to_success_s.map_or("–".into(), |t| format!("{t:.2}")),
            significant(c.median_final_error),
            c.error_unit,
            100.0 * c.collision_rate,
            100.0 * c.self_contact_rate,
            1e3 * c.max_penetration_m,
            1e3 * c.max_limit_violation_rad,
            1e3 * c.max_stop_correction_rad,
            c.mean_path_length_m,
            100.0 * c.mean_saturated_fraction,
            c.max_command_acceleration,
            c.max_command_acceleration_ratio,
            c.max_chatter_per_s,
            100.0 * c.chatter_stop_rate,
        ));
    }
    for c in cells {
        if let Some(why) = &c.infeasible {
            out.push_str(&format!("\n{} × {}: infeasible: {why}", c.task, c.controller));
        }
    }
    out
}

/// Success rates as a Markdown grid: one row per task, one column per controller (in
/// the order they first appear).
pub fn success_grid(cells: &[Cell]) -> String {
    let tasks = first_seen(cells.iter().map(|c| c.task.as_str()));
    let controllers = first_seen(cells.iter().map(|c| c.controller.as_str()));
    let mut out = format!("| task | {} |\n|---|{}\n", controllers.join(" | "), "---|".repeat(controllers.len()));
    for t in tasks {
        out.push_str(&format!("| {t} |"));
        for c in &controllers {
            out.push_str(&match cells.iter().find(|x| x.task == t && x.controller == *c) {
                None => " – |".into(),
                Some(x) if x.infeasible.is_some() => " infeasible |".into(),
                Some(x) => format!(" {:.0} |", 100.0 * x.success_rate),
            });
        }
        out.push('\n');
    }
    out
}

/// The cells as CSV with a header line.
pub fn csv(cells: &[Cell]) -> String {
    let mut out = String::from(
        "task,controller,episodes,success_rate,median_time_to_success_s,median_final_error,error_unit,collision_rate,self_contact_rate,max_penetration_m,max_limit_violation_rad,max_stop_correction_rad,mean_path_length_m,mean_saturated_fraction,max_command_acceleration,max_command_acceleration_ratio,max_chatter_per_s,chatter_stop_rate,infeasible\n",
    );
    for c in cells {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            c.task,
            c.controller,
            c.episodes,
            c.success_rate,
            c.median_time_to_success_s.map_or(String::new(), |t| t.to_string()),
            c.median_final_error,
            c.error_unit,
            c.collision_rate,
            c.self_contact_rate,
            c.max_penetration_m,
            c.max_limit_violation_rad,
            c.max_stop_correction_rad,
            c.mean_path_length_m,
            c.mean_saturated_fraction,
            c.max_command_acceleration,
            c.max_command_acceleration_ratio,
            c.max_chatter_per_s,
            c.chatter_stop_rate,
            c.infeasible.as_deref().map_or(String::new(), quoted)
        ));
    }
    out
}

/// The distinct names, in the order they first appear.
pub(super) fn first_seen<'a>(names: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut seen: Vec<&str> = vec![];
    for name in names {
        if !seen.contains(&name) {
            seen.push(name);
        }
    }
    seen
}

/// A CSV field quoted, since a reason has commas; quotes inside doubled (RFC 4180).
pub(super) fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\""))
}

/// Three significant digits.
fn significant(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}
