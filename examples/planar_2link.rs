//! The planar two-link arm in closed form (the seeds' first example), checked against
//! the batch numerical solver on the same URDF.
//!
//! Links l₁, l₂ rotating about z; the tip at (x, y):
//!   cos θ₂ = (x² + y² − l₁² − l₂²) / (2 l₁ l₂),   θ₂ = ±acos(…)  (elbow down / up),
//!   θ₁ = atan2(y, x) − atan2(l₂ sin θ₂, l₁ + l₂ cos θ₂).
//! Out of reach when |cos θ₂| > 1.
//!
//! ```sh
//! cargo run --example planar_2link
//! ```

use reachlab::RobotModel;
use reachlab::ik::{Chain, IkOptions, IkSolver};

const L1: f64 = 0.5;
const L2: f64 = 0.3;

/// Both closed-form solutions (θ₁, θ₂) for the tip at (x, y), or none out of reach.
fn planar_ik(x: f64, y: f64) -> Vec<[f64; 2]> {
    let c2 = (x * x + y * y - L1 * L1 - L2 * L2) / (2.0 * L1 * L2);
    if !(-1.0..=1.0).contains(&c2) {
        return Vec::new();
    }
    [c2.acos(), -c2.acos()].into_iter().map(|t2| [y.atan2(x) - (L2 * t2.sin()).atan2(L1 + L2 * t2.cos()), t2]).collect()
}

fn urdf() -> String {
    format!(
        r#"<robot name="planar">
  <link name="base"/>
  <link name="upper"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="fore"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="1" velocity="1"/></joint>
  <joint name="tip" type="fixed"><parent link="fore"/><child link="tip"/><origin xyz="{L2} 0 0"/></joint>
</robot>"#
    )
}

pub fn main() -> reachlab::Result<()> {
    let model = RobotModel::from_urdf_str(&urdf())?;
    let chain = Chain::new(&model, "base", "tip")?;
    let mut solver = IkSolver::new(chain.clone(), IkOptions { tol: 1e-20, ..Default::default() })?;
    for (x, y) in [(0.6, 0.2), (0.1, 0.5), (-0.4, -0.3), (0.9, 0.0)] {
        let closed = planar_ik(x, y);
        println!("tip at ({x}, {y}):");
        if closed.is_empty() {
            println!("  out of reach (|x, y| = {:.3} > l₁ + l₂ = {})", (x * x + y * y).sqrt(), L1 + L2);
            continue;
        }
        for [t1, t2] in &closed {
            let p = chain.pose(&[*t1, *t2]).translation.vector;
            println!("  closed form θ = ({t1:+.6}, {t2:+.6}) rad → FK ({:.6}, {:.6})", p.x, p.y);
        }
        // The numerical solver on the pose of the first branch finds one of the two.
        let target = chain.pose(&closed[0]);
        let r = solver.solve(&target, &[vec![0.3, 0.3]])?;
        let nearest = closed.iter().map(|c| (c[0] - r.q[0]).abs().max((c[1] - r.q[1]).abs())).fold(f64::MAX, f64::min);
        assert!(r.success && nearest < 1e-6, "the numerical solution is not a closed-form branch");
        println!(
            "  numerical (LM Chan, from (0.3, 0.3)): θ = ({:+.6}, {:+.6}) in {} iterations, {:.1e} rad from a closed-form branch",
            r.q[0], r.q[1], r.iterations, nearest
        );
    }
    Ok(())
}
