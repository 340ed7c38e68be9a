//! `assets/foxglove-layout.json` only names topics, fields, joints and reward terms
//! that recordings have, and its panel tree only names panels it configures.

use reachlab::controllers::make_controller;
use reachlab::engine::Engine;
use reachlab::model::RobotModel;
use reachlab::record::TOPICS;
use reachlab::sim::SimConfig;
use reachlab::tasks::make_task;
use serde_json::Value;
use std::path::Path;

fn panels_in(tree: &Value, out: &mut Vec<String>) {
    match tree {
        Value::String(id) => out.push(id.clone()),
        Value::Object(o) => {
            for side in ["first", "second"] {
                panels_in(&o[side], out);
            }
        }
        other => panic!("not a layout node: {other}"),
    }
}

#[test]
fn the_foxglove_layout_names_only_what_recordings_have() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/foxglove-layout.json")).unwrap();
    let layout: Value = serde_json::from_str(&text).unwrap();
    let configs = layout["configById"].as_object().unwrap();
    let mut ids = Vec::new();
    panels_in(&layout["layout"], &mut ids);
    ids.sort();
    let mut configured: Vec<String> = configs.keys().cloned().collect();
    configured.sort();
    assert_eq!(ids, configured, "the panel tree and configById disagree");

    // A recording's schemas: every field a plot path names must be in its topic's schema.
    let model = RobotModel::humanoid().unwrap();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("layout_reach.mcap");
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller("dls", &model).unwrap();
    reachlab::engine::run_episode(&mut engine, controller.as_mut(), 0, Some(&path)).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let schema_of = |topic: &str| {
        let channel = summary.channels.values().find(|c| c.topic == topic).unwrap_or_else(|| panic!("no {topic}"));
        channel.schema.as_ref().unwrap().data.to_vec()
    };
    let joints: Vec<&str> = model.joint_names().collect();
    let mut plotted = 0;
    for (id, config) in configs {
        if id.starts_with("3D!") {
            for topic in config["topics"].as_object().unwrap().keys() {
                assert!(TOPICS.iter().any(|(t, _)| t == topic), "3D panel shows unknown topic {topic}");
            }
            continue;
        }
        for p in config["paths"].as_array().unwrap() {
            let value = p["value"].as_str().unwrap();
            if value.parse::<f64>().is_ok() {
                continue; // a reference line
            }
            plotted += 1;
            let (topic, rest) = value.split_at(value.find('.').unwrap());
            assert!(TOPICS.iter().any(|(t, _)| *t == topic), "{id}: unknown topic in {value}");
            let field: String = rest[1..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            let schema = schema_of(topic);
            assert!(schema.windows(field.len()).any(|w| w == field.as_bytes()), "{id}: {topic} has no field {field}");
            if let Some(index) = rest.strip_prefix(".limit_fraction[") {
                let i: usize = index.trim_end_matches(']').parse().unwrap();
                assert_eq!(joints[i], p["label"].as_str().unwrap(), "{id}: {value} is not the joint it says");
            }
            if let Some(name) = value.split("name==\"").nth(1) {
                let name = &name[..name.find('"').unwrap()];
                let tasks = ["reach", "obstacle_pole"].map(|t| make_task(t, &model).unwrap());
                assert!(tasks.iter().any(|t| t.reward_terms().contains(&name)), "{id}: no task has reward term {name}");
            }
        }
    }
    assert!(plotted >= 10, "only {plotted} plotted paths");
}
