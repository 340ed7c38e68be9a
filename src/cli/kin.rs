//! `reachlab kin`: world pose and world-aligned 6×n Jacobian of a frame, as JSON.

use clap::Args;
use nalgebra::Vector3;
use reachlab::{Error, Result, RobotModel};
use serde_json::{Value, json};
use std::path::PathBuf;

#[derive(Args)]
pub struct KinArgs {
    /// The robot's URDF.
    #[arg(long)]
    urdf: PathBuf,
    /// Frame (link) name.
    #[arg(long)]
    frame: String,
    /// JSON list of configurations: each a list of n numbers in model order, or an
    /// object {joint_name: value} (joints not named are 0).
    #[arg(long)]
    q_file: PathBuf,
}

pub fn run(args: KinArgs) -> Result<()> {
    let model = RobotModel::load(&args.urdf, &reachlab::model::UrdfOptions::kinematics())?;
    let link = model.link_id(&args.frame)?;
    let text = std::fs::read_to_string(&args.q_file).map_err(|source| Error::Io {
        action: "cannot read",
        path: args.q_file.clone(),
        source,
    })?;
    let bad = |why: String| Error::InvalidValue { what: format!("configurations in '{}'", args.q_file.display()), why };
    let value: Value = serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let list = value.as_array().ok_or_else(|| bad("expected a JSON list of configurations".into()))?;
    let mut poses = model.new_link_poses();
    let mut jac = model.new_jacobian();
    let mut results = Vec::with_capacity(list.len());
    for (i, entry) in list.iter().enumerate() {
        let q = configuration(&model, entry).map_err(|why| bad(format!("entry {i}: {why}")))?;
        model.check_joint_vector(&format!("configuration {i}"), &q)?;
        model.forward_kinematics(&q, &mut poses)?;
        model.jacobian_into(&poses, link, &Vector3::zeros(), &mut jac)?;
        let pose = poses.get(link);
        let r = pose.rotation;
        let rows: Vec<Vec<f64>> = (0..6).map(|row| jac.row(row).iter().copied().collect()).collect();
        results.push(json!({
            "position": pose.translation.vector.as_slice(),
            "quat_xyzw": [r.i, r.j, r.k, r.w],
            "jacobian": rows,
        }));
    }
    let joints: Vec<&str> = model.joint_names().collect();
    out!("{}", json!({ "joints": joints, "frame": args.frame, "results": results }));
    Ok(())
}

fn configuration(model: &RobotModel, entry: &Value) -> std::result::Result<Vec<f64>, String> {
    match entry {
        Value::Array(values) => {
            values.iter().map(|v| v.as_f64().ok_or_else(|| format!("{v} is not a number"))).collect()
        }
        Value::Object(map) => {
            let mut q = vec![0.0; model.dof()];
            for (name, v) in map {
                let id = model.joint_id(name).map_err(|e| e.to_string())?;
                q[id.0] = v.as_f64().ok_or_else(|| format!("{name}: {v} is not a number"))?;
            }
            Ok(q)
        }
        other => Err(format!("expected a list of numbers or an object of joint values, got {other}")),
    }
}
