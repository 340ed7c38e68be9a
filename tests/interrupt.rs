//! A stop request (what Ctrl-C sends) ends the running episode, from the command line's
//! loop and from the gym alike, and is taken by it: the next episode of the same process
//! runs normally. (Its own test binary: the request is process-wide.)

use reachlab::Error;
use reachlab::controllers::make_controller;
use reachlab::engine::{Engine, request_stop, run_episode, stop_requested};
use reachlab::gym::{Env, EnvConfig};
use reachlab::sim::SimConfig;
use reachlab::tasks::make_task;

#[test]
fn a_stop_ends_one_episode_and_the_next_one_runs() {
    let model = reachlab::RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut dls = make_controller("dls", &model).unwrap();
    request_stop();
    let err = run_episode(&mut engine, dls.as_mut(), 0, None).unwrap_err();
    assert!(matches!(err, Error::Interrupted { time_s } if time_s == 0.0), "{err}");
    assert!(!stop_requested(), "the interrupted episode took the request");
    assert!(run_episode(&mut engine, dls.as_mut(), 0, None).unwrap().success, "the next episode ran");

    // The gym's steps take it too.
    let mut env = reachlab::make("reach", EnvConfig::default()).unwrap();
    env.reset(Some(1)).unwrap();
    env.step(&[0.0; 13]).unwrap();
    request_stop();
    assert!(matches!(env.step(&[0.0; 13]), Err(Error::Interrupted { .. })));
    assert!(matches!(env.step(&[0.0; 13]), Err(Error::EpisodeOver)), "the interrupted episode is over");
    env.reset(Some(1)).unwrap();
    env.step(&[0.0; 13]).unwrap();
}
