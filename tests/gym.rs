//! The gym interface: the checker over every registered env, the action modes, seeding,
//! invalid actions, the vector env against envs stepped one by one, recording, and the
//! learning example.

use reachlab::Error;
use reachlab::gym::{ActionMode, Autoreset, ENVS, Env, EnvConfig, StepInfo, TaskEnv, VecEnv, check_env};
use reachlab::sim::SimConfig;
use reachlab::tasks::ResetOptions;

#[path = "../examples/learn_reach.rs"]
#[allow(dead_code)]
mod learn_reach;

fn env(name: &str, action: ActionMode) -> TaskEnv {
    reachlab::make(name, EnvConfig { action, ..EnvConfig::default() }).unwrap()
}

#[test]
fn every_registered_env_passes_check_env() {
    for &name in ENVS {
        let mut e = env(name, ActionMode::JointVelocity);
        check_env(&mut e, 3, 20).unwrap_or_else(|err| panic!("{name}: {err}"));
    }
    for mode in [ActionMode::hand_velocity(), ActionMode::residual()] {
        let mut e = env("obstacle_pole", mode.clone());
        check_env(&mut e, 3, 20).unwrap_or_else(|err| panic!("{}: {err}", mode.name()));
    }
}

#[test]
fn spaces_and_observation_layout_are_as_documented() {
    let e = env("reach", ActionMode::JointVelocity);
    let names = e.observation_names();
    assert_eq!(e.observation_space().dim(), 13 + 13 + 7 + 7);
    assert_eq!((names[0].as_str(), names[13].as_str()), ("q.torso_yaw_rad", "qd.torso_yaw_rad_s"));
    assert_eq!(&names[26..33], ["hand_x_m", "hand_y_m", "hand_z_m", "hand_qx", "hand_qy", "hand_qz", "hand_qw"]);
    assert_eq!(names[33], "target_x_m");
    assert_eq!(e.action_space().shape(), [13]);
    assert_eq!(e.action_space().dtype(), "float32");
    assert_eq!(env("reach", ActionMode::hand_velocity()).action_space().shape(), [3]);
}

#[test]
fn seeding_follows_gymnasium() {
    let mut e = env("reach", ActionMode::JointVelocity);
    let (first, info) = e.reset(None).unwrap();
    let drawn = info.seed.expect("the first reset without a seed says which seed it drew");
    let (second, info) = e.reset(None).unwrap();
    assert_eq!(info.seed, None, "a later reset without a seed continues the stream");
    assert_ne!(first, second);
    let (again, info) = e.reset(Some(drawn)).unwrap();
    assert_eq!((again, info.seed), (first, Some(drawn)));
    assert_eq!(e.reset(None).unwrap().0, second, "re-seeding replays the stream");
}

#[test]
fn invalid_actions_are_errors_that_say_what_is_valid_and_clipping_is_counted() {
    let mut e = env("reach", ActionMode::JointVelocity);
    let zero = vec![0.0; 13];
    assert!(e.step(&zero).unwrap_err().to_string().contains("reset"), "a step before reset");
    e.reset(Some(0)).unwrap();
    let err = e.step(&zero[..5]).unwrap_err().to_string();
    assert!(err.contains("joint_velocity action") && err.contains('5') && err.contains("13"), "{err}");
    let mut bad = zero.clone();
    bad[4] = f32::NAN;
    let err = e.step(&bad).unwrap_err().to_string();
    assert!(err.contains("action[4]") && err.contains("[-1, 1]"), "{err}");
    bad[4] = 2.0;
    bad[7] = -5.0;
    let s = e.step(&bad).unwrap();
    assert_eq!((s.info.step.clipped, s.info.clipped_total), (2, 2));
    assert_eq!(e.step(&bad).unwrap().info.clipped_total, 4);
    // A clipped action is the same as the clipped one.
    let mut a = env("reach", ActionMode::JointVelocity);
    let mut b = env("reach", ActionMode::JointVelocity);
    a.reset(Some(1)).unwrap();
    b.reset(Some(1)).unwrap();
    let mut clipped = bad.clone();
    clipped.iter_mut().for_each(|v| *v = v.clamp(-1.0, 1.0));
    assert_eq!(a.step(&bad).unwrap().obs, b.step(&clipped).unwrap().obs);
}

#[test]
fn joint_velocity_actions_move_the_joints_at_the_scaled_limit() {
    let mut e = env("reach", ActionMode::JointVelocity);
    let (obs, _) = e.reset(Some(2)).unwrap();
    let mut action = vec![0.0; 13];
    action[5] = 0.5; // the elbow, limit 3 rad/s
    let mut last = obs;
    for _ in 0..5 {
        last = e.step(&action).unwrap().obs;
    }
    let speed = last[13 + 5];
    assert!((speed - 1.5).abs() < 0.05, "elbow at {speed} rad/s, commanded 1.5");
}

#[test]
fn hand_velocity_moves_the_hand_and_residual_zero_is_the_controller() {
    let mut e = env("reach", ActionMode::hand_velocity());
    let (obs, _) = e.reset(Some(2)).unwrap();
    let mut last = obs.clone();
    for _ in 0..10 {
        last = e.step(&[0.0, 0.0, 0.4]).unwrap().obs; // 0.2 m/s up
    }
    let rise = last[28] - obs[28];
    assert!((rise - 0.2 * 0.2).abs() < 0.002, "the hand rose {rise} m in 0.2 s at 0.2 m/s");
    // Residual 0 reproduces the base controller's own episode.
    let mut r = env("reach", ActionMode::residual());
    r.reset(Some(4)).unwrap();
    let mut steps = 0;
    let success = loop {
        let s = r.step(&[0.0; 13]).unwrap();
        steps += 1;
        if s.terminated || s.truncated {
            break s.info.step.success;
        }
    };
    let model = reachlab::RobotModel::humanoid().unwrap();
    let task = reachlab::tasks::make_task("reach", &model).unwrap();
    let mut engine = reachlab::engine::Engine::new(&model, task, Default::default()).unwrap();
    let mut dls = reachlab::controllers::make_controller("dls", &model).unwrap();
    let m = reachlab::engine::run_episode(&mut engine, dls.as_mut(), 4, None).unwrap();
    assert_eq!((steps, success), (m.steps, m.success));
}

/// What a reference loop over independent envs gives, with autoreset done by hand.
fn reference(n: usize, steps: usize, mode: Autoreset, actions: &dyn Fn(usize, usize) -> Vec<f32>) -> Vec<Vec<f32>> {
    let mut envs: Vec<TaskEnv> = (0..n).map(|_| env("gaze", ActionMode::JointVelocity)).collect();
    let mut pending = vec![false; n];
    let mut out = vec![];
    for (i, e) in envs.iter_mut().enumerate() {
        out.push(e.reset(Some(10 + i as u64)).unwrap().0);
    }
    for t in 0..steps {
        for (i, e) in envs.iter_mut().enumerate() {
            let obs = if pending[i] {
                pending[i] = false;
                e.reset(None).unwrap().0
            } else {
                let s = e.step(&actions(t, i)).unwrap();
                let done = s.terminated || s.truncated;
                match (done, mode) {
                    (true, Autoreset::NextStep) => {
                        pending[i] = true;
                        s.obs
                    }
                    (true, Autoreset::SameStep) => e.reset(None).unwrap().0,
                    _ => s.obs,
                }
            };
            out.push(obs);
        }
    }
    out
}

#[test]
fn the_vector_env_equals_envs_stepped_one_by_one_in_both_autoreset_modes_on_any_threads() {
    let (n, steps) = (3, 210); // gaze episodes last 200 steps: every env resets once
    let actions = scripted;
    for (mode, threads) in
        [(Autoreset::NextStep, 0), (Autoreset::SameStep, 0), (Autoreset::NextStep, 5), (Autoreset::SameStep, 1)]
    {
        let want = reference(n, steps, mode, &actions);
        let envs = (0..n).map(|_| reachlab::make("gaze", EnvConfig::default()).unwrap()).collect();
        let mut vec = VecEnv::with_threads(envs, mode, threads).unwrap();
        assert_eq!(vec.threads(), threads.min(n - 1), "worker threads for {threads} asked");
        let dim = vec.obs_dim();
        let mut got: Vec<Vec<f32>> = vec.reset(Some(10)).unwrap().chunks(dim).map(<[f32]>::to_vec).collect();
        let (mut finals, mut idle, mut was_done) = (0, 0, vec![false; n]);
        for t in 0..steps {
            let flat: Vec<f32> = (0..n).flat_map(|i| actions(t, i)).collect();
            let s = vec.step(&flat).unwrap();
            got.extend(s.obs.chunks(s.obs.len() / n).map(<[f32]>::to_vec));
            for (i, o) in s.outcomes.iter().enumerate() {
                let done = o.terminated() || o.truncated();
                assert_eq!(s.has_final[i], mode == Autoreset::SameStep && done);
                finals += usize::from(s.has_final[i]);
                assert_eq!(s.reset_only[i], mode == Autoreset::NextStep && was_done[i], "env {i} step {t}");
                if mode == Autoreset::NextStep && was_done[i] {
                    let blank = StepInfo { reward: 0.0, outcome: reachlab::tasks::Outcome::Running, ..*o };
                    assert_eq!(*o, blank, "the step after the end only resets");
                    idle += 1;
                }
                was_done[i] = done;
            }
        }
        assert_eq!(got, want, "{mode:?}, {threads} threads");
        match mode {
            Autoreset::SameStep => assert_eq!(finals, n, "each env ended once and kept its final observation"),
            Autoreset::NextStep => assert_eq!(idle, n, "each env spent one step resetting"),
            Autoreset::Disabled => unreachable!(),
        }
    }
}

/// Scripted `joint_velocity` actions in [−1, 1]: env i's at step t.
fn scripted(t: usize, i: usize) -> Vec<f32> {
    (0..13).map(|j| (((t * 7 + i * 3 + j) % 11) as f32 / 5.0) - 1.0).collect()
}

#[test]
fn a_rollout_gives_every_env_the_steps_it_would_get_stepped_one_by_one() {
    let (n, steps) = (3, 210);
    for (mode, threads) in [(Autoreset::NextStep, 0), (Autoreset::SameStep, 2), (Autoreset::NextStep, 1)] {
        let want = reference(n, steps + 1, mode, &scripted);
        let envs = (0..n).map(|_| reachlab::make("gaze", EnvConfig::default()).unwrap()).collect();
        let mut vec = VecEnv::with_threads(envs, mode, threads).unwrap();
        let dim = vec.obs_dim();
        vec.reset(Some(10)).unwrap();
        // The policy sees each env's observation before each step.
        let seen = std::sync::Arc::new(std::sync::Mutex::new(vec![vec![]; n * steps]));
        let log = seen.clone();
        let r = vec
            .rollout(steps, move |i, t, obs, a| {
                log.lock().unwrap()[i * steps + t] = obs.to_vec();
                a.copy_from_slice(&scripted(t, i));
            })
            .unwrap();
        assert_eq!((r.steps, r.obs.len(), r.outcomes.len()), (steps, n * steps * dim, n * steps));
        let seen = seen.lock().unwrap();
        for i in 0..n {
            for t in 0..steps {
                let row = i * steps + t;
                assert_eq!(r.obs[row * dim..(row + 1) * dim], want[n * (t + 1) + i][..], "{mode:?} env {i} step {t}");
                assert_eq!(seen[row], want[n * t + i], "{mode:?}: the policy's observation, env {i} step {t}");
                assert_eq!(r.actions[row * 13..(row + 1) * 13], scripted(t, i)[..]);
            }
        }
        let ends = r.outcomes.iter().filter(|o| o.terminated() || o.truncated()).count();
        assert_eq!(ends, n, "{mode:?}: every gaze episode (200 steps) ended once");
        assert_eq!(r.has_final.iter().filter(|&&f| f).count(), if mode == Autoreset::SameStep { n } else { 0 });
        // The vector env goes on from the rollout's last step.
        let next: Vec<f32> = (0..n).flat_map(|i| scripted(steps, i)).collect();
        let s = vec.step(&next).unwrap();
        for i in 0..n {
            assert_eq!(s.obs[i * dim..(i + 1) * dim], want[n * (steps + 1) + i][..], "{mode:?}: the step after");
        }
    }
}

#[test]
fn finish_episodes_stops_each_env_at_the_end_of_its_own_episode() {
    // obstacle_wall episodes end at the first collision, after different numbers of steps
    // (the wild actions reach the wall only without the acceleration limits).
    let n = 3;
    let free =
        EnvConfig { sim: SimConfig { acceleration_limits: false, ..SimConfig::default() }, ..EnvConfig::default() };
    let wild = |t: usize, i: usize| -> Vec<f32> {
        (0..13).map(|j| ((t * 7919 + i * 104_729 + j * 31_337) % 2003) as f32 / 1001.5 - 1.0).collect()
    };
    let mut want = vec![];
    for i in 0..n {
        let mut e = reachlab::make("obstacle_wall", free.clone()).unwrap();
        let mut obs = vec![e.reset(Some(20 + i as u64)).unwrap().0];
        loop {
            let s = e.step(&wild(obs.len() - 1, i)).unwrap();
            obs.push(s.obs);
            if s.terminated || s.truncated {
                break;
            }
        }
        want.push(obs);
    }
    let lengths: Vec<usize> = want.iter().map(|o| o.len() - 1).collect();
    assert!(lengths.iter().any(|&l| l != lengths[0]), "episodes of different lengths: {lengths:?}");
    let max = 400;
    assert!(lengths.iter().all(|&l| l < max), "{lengths:?}");
    let mut vec = VecEnv::make("obstacle_wall", n, free.clone(), Autoreset::NextStep).unwrap();
    let dim = vec.obs_dim();
    vec.reset(Some(20)).unwrap();
    let r = vec.finish_episodes(max, move |i, t, _, a| a.copy_from_slice(&wild(t, i))).unwrap();
    assert_eq!(r.lengths, &lengths[..]);
    for i in 0..n {
        for t in 0..lengths[i] {
            let row = i * max + t;
            assert_eq!(r.obs[row * dim..(row + 1) * dim], want[i][t + 1][..], "env {i} step {t}");
        }
        let last = r.outcomes[i * max + lengths[i] - 1];
        assert!(last.terminated() || last.truncated(), "env {i} ends at its last step");
    }
    // A plain rollout takes all its steps; each env's next step is then its reset.
    assert!(vec.rollout(5, |_, _, _, a| a.fill(0.0)).unwrap().lengths.iter().all(|&l| l == 5));
    let mut fresh = VecEnv::make("obstacle_wall", n, free.clone(), Autoreset::NextStep).unwrap();
    fresh.reset(Some(20)).unwrap();
    fresh.finish_episodes(max, move |i, t, _, a| a.copy_from_slice(&wild(t, i))).unwrap();
    let s = fresh.step(&vec![0.0; n * 13]).unwrap();
    assert!(s.outcomes.iter().all(|o| o.time_s == 0.0), "every env resets at the step after its end");
}

#[test]
fn a_rollout_reports_a_bad_action_and_a_panicking_policy_by_env() {
    let mut vec = VecEnv::make("reach", 2, EnvConfig::default(), Autoreset::NextStep).unwrap();
    vec.reset(Some(0)).unwrap();
    let err = vec.rollout(10, |i, t, _, a| a.fill(if i == 1 && t == 4 { f32::NAN } else { 0.1 })).unwrap_err();
    assert!(err.to_string().contains("NaN") || err.to_string().contains("finite"), "{err}");
    vec.reset(Some(0)).unwrap();
    let err = vec
        .rollout(10, |i, t, _, a| {
            assert!(!(i == 0 && t == 3), "policy bug");
            a.fill(0.1)
        })
        .unwrap_err();
    assert!(err.to_string().contains("env 0 panicked"), "{err}");
    // Both envs still reset and roll out.
    vec.reset(Some(0)).unwrap();
    assert_eq!(vec.rollout(5, |_, _, _, a| a.fill(0.0)).unwrap().outcomes.len(), 10);
}

#[test]
fn reset_mask_resets_only_the_masked_envs() {
    let mut vec = VecEnv::make("reach", 2, EnvConfig::default(), Autoreset::NextStep).unwrap();
    vec.reset(Some(0)).unwrap();
    let before = vec.step(&[0.5; 26]).unwrap().obs.to_vec();
    let after = vec.reset_mask(&[false, true], Some(0)).unwrap().to_vec();
    let dim = vec.obs_dim();
    assert_eq!(after[..dim], before[..dim], "env 0 untouched");
    let fresh = env("reach", ActionMode::JointVelocity).reset(Some(1)).unwrap().0;
    assert_eq!(after[dim..], fresh[..], "env 1 reset with seed 0 + 1");
    assert!(vec.reset_mask(&[true], None).is_err());
}

#[test]
fn gym_episodes_can_be_recorded() {
    let dir = std::env::temp_dir().join(format!("reachlab-gym-{}", std::process::id()));
    let config = EnvConfig { record: Some(dir.clone()), action: ActionMode::residual(), ..EnvConfig::default() };
    let mut e = reachlab::make("reach", config).unwrap();
    for seed in 0..2 {
        e.reset(Some(seed)).unwrap();
        loop {
            let s = e.step(&[0.0; 13]).unwrap();
            if s.terminated || s.truncated {
                break;
            }
        }
    }
    e.close().unwrap();
    for k in 0..2 {
        let info = reachlab::record::inspect(&dir.join(format!("reach_residual_ep{k}.mcap"))).unwrap();
        assert!(info.complete && info.count("/joint_states") > 10, "{info:?}");
        let header = info.header().unwrap();
        assert_eq!(header.get("gym.action_mode").map(String::as_str), Some("residual"));
        assert_eq!(header.get("seed").map(String::as_str), Some(k.to_string().as_str()));
        assert_eq!(info.summary().and_then(|s| s.get("success")).map(String::as_str), Some("true"));
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_recording_vector_env_gives_each_env_its_folder_and_reports_entropy_seeds() {
    let dir = std::env::temp_dir().join(format!("reachlab-vec-{}", std::process::id()));
    let config = EnvConfig { record: Some(dir.clone()), ..EnvConfig::default() };
    let mut vec = VecEnv::make("gaze", 2, config, Autoreset::NextStep).unwrap();
    vec.reset(None).unwrap();
    let seeds = vec.seeds().to_vec();
    assert!(seeds.iter().all(Option::is_some) && seeds[0] != seeds[1], "{seeds:?}");
    for _ in 0..3 {
        vec.step(&[0.0; 26]).unwrap();
    }
    vec.close().unwrap();
    for (i, seed) in seeds.iter().enumerate() {
        let info = reachlab::record::inspect(&dir.join(format!("env{i}/gaze_joint_velocity_ep0.mcap"))).unwrap();
        assert!(info.complete && info.count("/joint_states") == 4, "{info:?}");
        let header = info.header().unwrap();
        assert_eq!(header.get("seed").and_then(|s| s.parse().ok()), *seed);
        assert!(info.count("/scene") > 1, "the moving gaze target is republished");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn the_learned_reaching_policy_beats_random_actions_on_held_out_seeds() {
    let budget = learn_reach::Budget {
        iterations: 2,
        population: 4,
        elite: 2,
        episodes: 4,
        test_episodes: 8,
        explore_steps: 25,
    };
    let r = learn_reach::train(budget, 1);
    assert!(
        r.learned_success >= 0.75 && r.random_success <= 0.125,
        "learned {} vs random {}",
        r.learned_success,
        r.random_success
    );
}

#[test]
fn reset_options_fix_the_target_and_the_start_posture_and_replay_bit_for_bit() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gym_reset_options");
    let _ = std::fs::remove_dir_all(&out);
    let config = EnvConfig { record: Some(out.clone()), ..EnvConfig::default() };
    let mut e = reachlab::make("reach", config).unwrap();
    let model = reachlab::RobotModel::humanoid().unwrap();
    let mut posture = model.roles().rest.clone();
    posture[5] = 0.9; // r_elbow
    let options = ResetOptions { target: Some([0.45, -0.25, 1.05]), start_posture: Some(posture.clone()) };
    let (obs, _) = e.reset_with(Some(3), &options).unwrap();
    let q: Vec<f64> = obs[..13].iter().map(|&v| f64::from(v)).collect();
    let target: Vec<f32> = obs[33..36].to_vec();
    assert_eq!(target, [0.45f32, -0.25, 1.05], "the observed target is the one given");
    for (got, want) in q.iter().zip(&posture) {
        assert!((got - want).abs() < 1e-6, "start posture {q:?} against {posture:?}");
    }
    // The drawn episode of seed 3 starts elsewhere.
    let (drawn, _) = reachlab::make("reach", EnvConfig::default()).unwrap().reset(Some(3)).unwrap();
    assert_ne!(drawn[33..36], obs[33..36]);
    for _ in 0..30 {
        e.step(&[0.2; 13]).unwrap();
    }
    e.close().unwrap();
    let file = out.join("reach_joint_velocity_ep0.mcap");
    let header = reachlab::record::inspect(&file).unwrap().header().cloned().unwrap();
    assert!(header["reset_options"].contains("start_posture"), "{header:?}");
    let verdict = reachlab::engine::replay::verify(&file).unwrap();
    assert_eq!(verdict, reachlab::engine::replay::Verdict::Identical { steps: 30 });
    // What a task cannot take, and a posture outside the limits, are errors.
    let mut push = reachlab::make("push", EnvConfig::default()).unwrap();
    let err = push.reset_with(Some(0), &options).unwrap_err().to_string();
    assert!(err.contains("push") && err.contains("no reset options"), "{err}");
    posture[5] = 9.0;
    let bad = ResetOptions { start_posture: Some(posture), ..ResetOptions::default() };
    let err = e.reset_with(Some(0), &bad).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(err.contains("closed"), "a closed env refuses even good options: {err}");
    let mut fresh = reachlab::make("reach", EnvConfig::default()).unwrap();
    let err = fresh.reset_with(Some(0), &bad).unwrap_err().to_string();
    assert!(err.contains("r_elbow") && err.contains("outside its limits"), "{err}");
}

#[test]
fn errors_are_variants_a_caller_can_match() {
    let mut e = env("reach", ActionMode::JointVelocity);
    assert!(matches!(e.step(&[0.0; 13]), Err(Error::EpisodeOver)), "a step before reset");
    e.reset(Some(0)).unwrap();
    assert!(matches!(e.step(&[0.0; 12]), Err(Error::InvalidAction { mode: "joint_velocity", .. })));
    assert!(matches!(e.step(&[f32::NAN; 13]), Err(Error::InvalidAction { .. })));
    while !matches!(e.step(&[0.0; 13]), Ok(s) if s.terminated || s.truncated) {}
    assert!(matches!(e.step(&[0.0; 13]), Err(Error::EpisodeOver)), "a step after the end");
    e.close().unwrap();
    assert!(matches!(e.reset(Some(0)), Err(Error::Closed)));
    assert!(matches!(e.step(&[0.0; 13]), Err(Error::Closed)));
}

#[test]
fn max_episode_steps_is_the_time_limit_over_the_control_period() {
    let e = env("reach", ActionMode::JointVelocity);
    let limit = e.task().time_limit();
    assert_eq!(e.max_episode_steps(), (limit / 0.02).round() as usize);
    let vec = VecEnv::make("reach", 2, EnvConfig::default(), Autoreset::NextStep).unwrap();
    assert_eq!(vec.max_episode_steps(), e.max_episode_steps());
    assert_eq!(vec.single_observation_space(), e.observation_space());
    assert_eq!(vec.single_action_space(), e.action_space());
}

#[test]
fn with_autoreset_disabled_a_finished_env_waits_for_reset_mask() {
    let (n, dim) = (2, 13);
    let mut vec = VecEnv::make("reach", n, EnvConfig::default(), Autoreset::Disabled).unwrap();
    vec.reset(Some(1)).unwrap();
    // Env 0 runs to its time limit or success; env 1 is reset every step so it never ends.
    let mut ended = None;
    for t in 0..vec.max_episode_steps() {
        let s = vec.step(&vec![0.0; n * dim]).unwrap();
        if s.outcomes[0].terminated() || s.outcomes[0].truncated() {
            ended = Some(t);
            break;
        }
        vec.reset_mask(&[false, true], None).unwrap();
    }
    assert!(ended.is_some(), "env 0 never ended");
    let err = vec.step(&vec![0.0; n * dim]).unwrap_err();
    assert!(matches!(err, Error::EpisodeOver), "{err}");
    vec.reset_mask(&[true, false], None).unwrap();
    let s = vec.step(&vec![0.0; n * dim]).unwrap();
    assert!(!s.reset_only[0] && s.outcomes[0].time_s > 0.0, "a reset env steps again");
}

#[test]
fn render_draws_the_robot_and_scene_as_an_rgb_array() {
    let mut e = env("obstacle_wall", ActionMode::JointVelocity);
    e.reset(Some(0)).unwrap();
    let a = e.render().unwrap();
    assert_eq!((a.width, a.height, a.data.len()), (960, 320, 960 * 320 * 3));
    let coloured = a.data.chunks(3).filter(|p| p != &[255, 255, 255]).count();
    assert!(coloured > 960 * 320 / 20, "only {coloured} pixels drawn");
    for _ in 0..20 {
        e.step(&[1.0; 13]).unwrap();
    }
    assert_ne!(e.render().unwrap(), a, "the picture follows the state");
}

/// Any robot in the gym: `EnvConfig::robot` builds the env on it, the spaces follow its
/// joints (prismatic ones in m and m/s), and the envs pass the checker.
#[test]
fn envs_run_on_any_robot() {
    use reachlab::model::RobotChoice;
    for (robot, n) in [("panda", 7), ("ur5", 6)] {
        for (task, mode) in [("reach", ActionMode::JointVelocity), ("obstacle_pole", ActionMode::residual())] {
            let config = EnvConfig { robot: RobotChoice::named(robot), action: mode, ..EnvConfig::default() };
            let mut e = reachlab::make(task, config).unwrap();
            assert_eq!(e.action_space().dim(), n, "{robot} {task}");
            check_env(&mut e, 2, 20).unwrap_or_else(|err| panic!("{robot} {task}: {err}"));
        }
    }
    let urdf = r#"<robot name="slider"><link name="base"/>
        <link name="carriage"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
        <link name="arm"><inertial><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
        <link name="tip"/>
        <joint name="slide" type="prismatic"><parent link="base"/><child link="carriage"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-0.3" upper="0.3" effort="100" velocity="0.5"/></joint>
        <joint name="turn" type="revolute"><parent link="carriage"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
        <joint name="tip" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="0.3 0 0"/></joint></robot>"#;
    let model = reachlab::RobotModel::from_urdf_str(urdf).unwrap();
    let task = reachlab::tasks::make_task("reach", &model).unwrap();
    let e = TaskEnv::new(model, task, EnvConfig::default()).unwrap();
    let names = e.observation_names();
    assert_eq!(&names[..4], ["q.slide_m", "q.turn_rad", "qd.slide_m_s", "qd.turn_rad_s"]);
}

#[test]
fn an_env_given_another_envs_stream_draws_the_same_next_episodes() {
    use reachlab::gym::{Env, EnvConfig};
    let mut a = reachlab::make("reach", EnvConfig::default()).unwrap();
    a.reset(Some(5)).unwrap();
    a.reset(None).unwrap();
    let mut b = reachlab::make("reach", EnvConfig::default()).unwrap();
    b.set_stream(a.stream()).unwrap();
    assert_eq!(b.stream(), a.stream());
    for _ in 0..2 {
        let (oa, ia) = a.reset(None).unwrap();
        let (ob, ib) = b.reset(None).unwrap();
        assert_eq!((oa, ia), (ob, ib));
        let action = vec![0.3; a.action_space().dim()];
        assert_eq!(a.step(&action).unwrap(), b.step(&action).unwrap());
    }
}
