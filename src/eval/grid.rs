//! Which tasks and controllers an evaluation runs, from the lists a user gives.

use crate::controllers::{CONTROLLERS, make_controller};
use crate::error::{Error, Result};
use crate::model::RobotModel;
use crate::tasks::{TASKS, make_task};

/// The tasks × controllers of an evaluation on one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Task names, in the order given (every task's, for `all`).
    pub tasks: Vec<String>,
    /// Controller names, in the order given.
    pub controllers: Vec<String>,
    /// Why each task or controller of `all` that `model` cannot run was left out
    /// (`task gaze: …`).
    pub skipped: Vec<String>,
}

/// The grid of the comma-separated `tasks` and `controllers` (or `all`: every one that
/// `model` can run, the others listed in [`Grid::skipped`]). An empty list, an empty
/// entry, a name given twice, an unknown name or one the robot cannot run is an error
/// saying what is valid.
pub fn grid(model: &RobotModel, tasks: &str, controllers: &str) -> Result<Grid> {
    grid_of(model, tasks, controllers, false)
}

/// [`grid`] for one of several robots compared (`reachlab eval --robots`): a listed
/// name this robot cannot run is left out as `all` leaves it out, with why in
/// [`Grid::skipped`]; an unknown name is still an error.
pub fn grid_for_comparison(model: &RobotModel, tasks: &str, controllers: &str) -> Result<Grid> {
    grid_of(model, tasks, controllers, true)
}

fn grid_of(model: &RobotModel, tasks: &str, controllers: &str, lenient: bool) -> Result<Grid> {
    let mut skipped = vec![];
    let tasks_ = runnable("task", tasks, TASKS, lenient, &mut skipped, |t| make_task(t, model).map(drop))?;
    let controllers_ = runnable("controller", controllers, CONTROLLERS, lenient, &mut skipped, |c| {
        make_controller(c, model).map(drop)
    })?;
    Ok(Grid { tasks: tasks_, controllers: controllers_, skipped })
}

/// The names of `list` that `make` accepts: of `all` (or of any list, `lenient`), those
/// it accepts (why each other one is not goes to `skipped`); of a list, every one, or
/// the first refusal.
fn runnable(
    kind: &'static str,
    list: &str,
    all: &[&str],
    lenient: bool,
    skipped: &mut Vec<String>,
    make: impl Fn(&str) -> Result<()>,
) -> Result<Vec<String>> {
    let mut names = names(&format!("{kind}s"), list, all)?;
    if lenient {
        if let Some(unknown) = names.iter().find(|n| !all.contains(&n.as_str())) {
            return Err(Error::UnknownName { kind, name: unknown.clone(), valid: all.join(", ") });
        }
    }
    if list == "all" || lenient {
        keep_possible(kind, &mut names, skipped, make);
    } else {
        names.iter().try_for_each(|n| make(n))?;
    }
    Ok(names)
}

/// The names of a comma-separated list, or every name for `all`.
fn names(flag: &str, list: &str, all: &[&str]) -> Result<Vec<String>> {
    if list == "all" {
        return Ok(all.iter().map(|s| s.to_string()).collect());
    }
    let invalid = |why: String| Error::InvalidValue {
        what: format!("--{flag}"),
        why: format!("{why}; give names separated by commas, from: {}, or all", all.join(", ")),
    };
    let mut names: Vec<String> = vec![];
    for name in list.split(',').map(str::trim) {
        if name.is_empty() {
            return Err(invalid(format!("'{list}' has an empty name")));
        }
        if names.iter().any(|n| n == name) {
            return Err(invalid(format!("'{name}' is given twice")));
        }
        names.push(name.to_string());
    }
    Ok(names)
}

/// Keeps the names `make` accepts, noting in `skipped` why each other one is left out.
fn keep_possible(kind: &str, names: &mut Vec<String>, skipped: &mut Vec<String>, make: impl Fn(&str) -> Result<()>) {
    names.retain(|name| match make(name) {
        Ok(()) => true,
        Err(e) => {
            skipped.push(format!("{kind} {name}: {e}"));
            false
        }
    });
}
