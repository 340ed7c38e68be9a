//! Batch IK: every method round-trips q → FK → IK → FK on seeded random problems, limits
//! hold when enforced, unreachable targets fail cleanly with their best residual, and
//! malformed inputs get clear errors.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::{RngExt, SeedableRng};
use reachlab::RobotModel;
use reachlab::ik::{Chain, IkOptions, IkSolver, IkStatus, METHODS, Method, pose_error};
use std::path::Path;
use std::process::Command;

fn ur5() -> (RobotModel, Chain) {
    let model = RobotModel::from_urdf_file(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/ur5.urdf")).unwrap();
    let chain = Chain::new(&model, "base_link", "ee_link").unwrap();
    (model, chain)
}

fn panda() -> Chain {
    let model = RobotModel::from_urdf_file(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/panda.urdf")).unwrap();
    Chain::new(&model, "panda_link0", "panda_hand").unwrap()
}

fn random_q(chain: &Chain, rng: &mut rand::rngs::ChaCha8Rng) -> Vec<f64> {
    (0..chain.dof())
        .map(|i| {
            let (lo, hi) = chain.sampling_range(i);
            rng.random_range(lo.max(-3.1)..=hi.min(3.1))
        })
        .collect()
}

fn energy(chain: &Chain, q: &[f64], target: &Isometry3<f64>) -> f64 {
    0.5 * pose_error(&chain.pose(q), target).iter().map(|e| e * e).sum::<f64>()
}

#[test]
fn every_method_round_trips_seeded_problems_on_the_ur5() {
    let (_, chain) = ur5();
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
    let targets: Vec<Isometry3<f64>> = (0..40).map(|_| chain.pose(&random_q(&chain, &mut rng))).collect();
    for &name in METHODS {
        let options = IkOptions { method: Method::parse(name, None).unwrap(), ..Default::default() };
        let mut solver = IkSolver::new(chain.clone(), options).unwrap();
        let mut solved = 0;
        for target in &targets {
            let r = solver.solve(target, &[]).unwrap();
            let e = energy(&chain, &r.q, target);
            assert!((e - r.residual).abs() <= 1e-12 + 1e-9 * e, "{name}: reported {} but FK gives {e}", r.residual);
            if r.success {
                solved += 1;
                assert!(e < 1e-6 && r.status == IkStatus::Converged, "{name}: success with E = {e}");
                assert!(r.iterations >= 1 && r.searches >= 1 && r.searches <= 100);
            }
        }
        assert!(solved >= 39, "{name}: only {solved}/40 solved with 100 searches");
    }
}

#[test]
fn limits_hold_when_enforced_on_the_panda() {
    let chain = panda();
    assert_eq!(chain.dof(), 7);
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(2);
    let options = IkOptions { method: Method::parse("lm-chan", None).unwrap(), limits: true, ..Default::default() };
    let mut solver = IkSolver::new(chain.clone(), options).unwrap();
    let mut solved = 0;
    for _ in 0..30 {
        let q: Vec<f64> = (0..7)
            .map(|i| {
                let l = &chain.limits()[i];
                rng.random_range(l.lower..=l.upper)
            })
            .collect();
        let r = solver.solve(&chain.pose(&q), &[]).unwrap();
        for (qi, l) in r.q.iter().zip(chain.limits()) {
            assert!(*qi >= l.lower && *qi <= l.upper, "{qi} outside [{}, {}]", l.lower, l.upper);
        }
        solved += usize::from(r.success);
    }
    assert!(solved >= 28, "{solved}/30 solved within limits");
    // NR without pseudoinverse needs a square Jacobian.
    let nr = IkOptions { method: Method::parse("nr", None).unwrap(), ..Default::default() };
    let e = IkSolver::new(chain, nr).err().unwrap().to_string();
    assert!(e.contains("nr-pinv"), "{e}");
}

#[test]
fn an_unreachable_target_fails_with_its_best_residual_and_no_nan() {
    let (_, chain) = ur5();
    let far = Isometry3::from_parts(Translation3::new(3.0, 0.0, 0.5), UnitQuaternion::identity());
    for &name in METHODS {
        let options = IkOptions { method: Method::parse(name, None).unwrap(), searches: 5, ..Default::default() };
        let r = IkSolver::new(chain.clone(), options).unwrap().solve(&far, &[]).unwrap();
        assert!(!r.success && r.status == IkStatus::NotConverged, "{name}");
        assert!(r.residual.is_finite() && r.q.iter().all(|x| x.is_finite()), "{name}: {r:?}");
        // The best residual is about ½ (3 − reach)², reach < 1 m.
        assert!(r.residual > 0.5 && r.residual < 0.5 * 3.0f64.powi(2), "{name}: {}", r.residual);
        assert_eq!(r.searches, 5);
    }
}

#[test]
fn bad_inputs_get_clear_errors() {
    let (model, chain) = ur5();
    let e = Chain::new(&model, "ee_link", "base_link").unwrap_err().to_string();
    assert!(e.contains("not below"), "{e}");
    assert!(Chain::new(&model, "base_link", "nope").is_err());
    let e = Method::parse("lm-fast", None).unwrap_err().to_string();
    assert!(e.contains("lm-chan") && e.contains("lm-fast"), "{e}");
    assert!(Method::parse("gn", Some(0.1)).is_err(), "a damping for an undamped method");
    let mut solver = IkSolver::new(chain.clone(), IkOptions::default()).unwrap();
    let e = solver.solve(&Isometry3::identity(), &[vec![0.0; 5]]).unwrap_err().to_string();
    assert!(e.contains("q0[0]") && e.contains('6'), "{e}");

    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ik_cli");
    std::fs::create_dir_all(&d).unwrap();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/ur5.urdf");
    let run = |problems: &str| {
        let file = d.join("problems.json");
        std::fs::write(&file, problems).unwrap();
        Command::new(env!("CARGO_BIN_EXE_reachlab"))
            .args(["ik", "--base", "base_link", "--tip", "ee_link", "--searches", "10", "--urdf"])
            .arg(&urdf)
            .arg("--problems")
            .arg(&file)
            .arg("--out")
            .arg(d.join("results.json"))
            .output()
            .unwrap()
    };
    for (problems, expected) in [
        ("{\"targets\": [[1, 0, 0]]}", "3 numbers"),
        ("{\"q0\": []}", "missing field `targets`"),
        ("{\"targets\": [[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,2]]}", "not a rigid transform"),
        ("{\"targets\": [[2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]]}", "not a rigid transform"),
        ("not json", "expected"),
    ] {
        let out = run(problems);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && stderr.contains(expected), "{problems}: {stderr}");
    }
    // A good file: results and summary with the documented keys.
    let q = [0.3, -1.0, 1.2, -0.5, 0.8, 0.1];
    let t = chain.pose(&q).to_homogeneous();
    let flat: Vec<f64> = (0..4).flat_map(|r| (0..4).map(move |c| t[(r, c)])).collect();
    let out = run(&serde_json::json!({ "targets": [flat], "q0": [vec![0.0; 6]] }).to_string());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("results.json")).unwrap()).unwrap();
    let r = &results["results"][0];
    assert_eq!(r["success"], true);
    for key in ["iterations", "searches", "residual", "q"] {
        assert!(!r[key].is_null(), "{key}");
    }
    for key in ["success_rate", "mean_iterations", "median_iterations", "mean_searches", "max_searches", "mean_time_us"]
    {
        assert!(results["summary"][key].is_number(), "{key}: {}", results["summary"]);
    }
}

#[test]
fn the_srs_closed_form_finds_every_branch_and_agrees_with_the_numerical_solver() {
    use reachlab::ik::SrsArm;
    let model = RobotModel::humanoid().unwrap();
    let arm = SrsArm::right_arm(&model).unwrap();
    let chain = arm.chain().clone();
    assert_eq!(chain.dof(), 7);
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
    let options = IkOptions { limits: true, tol: 1e-16, ..Default::default() };
    let mut numerical = IkSolver::new(chain.clone(), options).unwrap();
    let (mut found, mut cross_checked) = (0, 0);
    for _ in 0..200 {
        let q: Vec<f64> = chain.limits().iter().map(|l| rng.random_range(l.lower..=l.upper)).collect();
        let target = chain.pose(&q);
        // At q's own swivel angle, q is one of the branches, and every branch reaches the target.
        let solutions = arm.solve(&target, arm.swivel(&q));
        for s in &solutions {
            assert!(energy(&chain, s, &target) < 1e-18, "a branch misses the target");
            for (x, l) in s.iter().zip(chain.limits()) {
                assert!(*x >= l.lower - 1e-12 && *x <= l.upper + 1e-12);
            }
        }
        if solutions.iter().any(|s| s.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-7)) {
            found += 1;
        }
        // A numerical solution, read back at its own swivel angle, is a closed-form branch.
        // (Skipped when it sits on a limit, where the exact branch may lie a rounding error outside.)
        let r = numerical.solve(&target, &[]).unwrap();
        let on_limit =
            r.q.iter().zip(chain.limits()).any(|(x, l)| (x - l.lower).abs() < 1e-6 || (x - l.upper).abs() < 1e-6);
        if r.success && !on_limit {
            let closed = arm.solve(&target, arm.swivel(&r.q));
            let near = closed.iter().any(|s| s.iter().zip(&r.q).all(|(a, b)| (a - b).abs() < 1e-5));
            assert!(near, "numerical {:?} is not among {closed:?}", r.q);
            cross_checked += 1;
        }
    }
    // q's elbow angle could be at a branch boundary (q₄ = 0) only with probability 0.
    assert_eq!(found, 200, "the closed form missed the configuration it came from");
    assert!(cross_checked >= 150, "{cross_checked}");
    // Out of reach: no solution, no NaN.
    let far = Isometry3::from_parts(Translation3::new(2.0, -0.2, 1.0), UnitQuaternion::identity());
    assert!(arm.solve(&far, 0.0).is_empty());
    // The UR5 is not S-R-S: a clear error.
    let ur5 = ur5().0;
    assert!(SrsArm::right_arm(&ur5).is_err());
}

#[path = "../examples/planar_2link.rs"]
mod planar_2link;

#[test]
fn the_planar_two_link_example_matches_the_numerical_solver() {
    planar_2link::main().unwrap();
}

/// A target a thousand kilometres away or more is refused by name: its error overflowed
/// and the solver reported `"residual": null`.
#[test]
fn a_target_beyond_any_reach_is_refused() {
    let far = [1.0, 0.0, 0.0, 1e300, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let err = reachlab::ik::pose_from_rows("target 0", &far).unwrap_err().to_string();
    assert!(err.contains("target 0") && err.contains("m from the base"), "{err}");
    let near = [1.0, 0.0, 0.0, 1e5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let target = reachlab::ik::pose_from_rows("target 1", &near).unwrap();
    let (_, chain) = ur5();
    let result = IkSolver::new(chain, IkOptions { searches: 1, iters: 5, ..Default::default() })
        .unwrap()
        .solve(&target, &[])
        .unwrap();
    assert!(result.residual.is_finite() && !result.success, "{result:?}");
}
