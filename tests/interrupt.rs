//! A stop request (what Ctrl-C sends) ends the work under way, from the command line's
//! loop and from the gym alike, and only that: the next episode of the same process runs
//! normally. (Its own test binary: requests are process-wide.)

use reachlab::Error;
use reachlab::controllers::make_controller;
use reachlab::engine::{Engine, request_stop, run_episode};
use reachlab::gym::{Env, EnvConfig};
use reachlab::sim::SimConfig;
use reachlab::tasks::make_task;

#[test]
fn a_stop_ends_the_episodes_under_way_and_the_next_one_runs() {
    let model = reachlab::RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut dls = make_controller("dls", &model).unwrap();
    // A request before an episode starts does not touch it: it stops work under way.
    request_stop();
    assert!(run_episode(&mut engine, dls.as_mut(), 0, None).unwrap().success);
    let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(0);
    engine.reset(&mut rng, 0, 0, dls.as_mut(), &mut ()).unwrap();
    engine.step(dls.as_mut(), &mut ()).unwrap();
    request_stop();
    let err = engine.step(dls.as_mut(), &mut ()).unwrap_err();
    assert!(matches!(err, Error::Interrupted { time_s } if time_s > 0.0), "{err}");
    assert!(!engine.is_running(), "the interrupted episode is over");
    assert!(run_episode(&mut engine, dls.as_mut(), 0, None).unwrap().success, "the next episode ran");

    // The gym's steps stop too.
    let mut env = reachlab::make("reach", EnvConfig::default()).unwrap();
    env.reset(Some(1)).unwrap();
    env.step(&[0.0; 13]).unwrap();
    request_stop();
    assert!(matches!(env.step(&[0.0; 13]), Err(Error::Interrupted { .. })));
    assert!(matches!(env.step(&[0.0; 13]), Err(Error::EpisodeOver)), "the interrupted episode is over");
    env.reset(Some(1)).unwrap();
    env.step(&[0.0; 13]).unwrap();

    // Every env of a vector env stops, not only the first to step.
    let mut vec =
        reachlab::gym::VecEnv::make("reach", 2, EnvConfig::default(), reachlab::gym::Autoreset::NextStep).unwrap();
    vec.reset(Some(0)).unwrap();
    vec.step(&[0.0; 26]).unwrap();
    request_stop();
    assert!(matches!(vec.step(&[0.0; 26]), Err(Error::Interrupted { .. })));
    for i in 0..2 {
        assert_eq!(vec.with_env(i, |e| e.engine().is_running()), Some(false), "env {i} still runs");
    }
}
