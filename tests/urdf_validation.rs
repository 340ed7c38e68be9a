//! Every broken URDF is rejected with a message that names the problem.

use reachlab::{Error, RobotModel};

const LINK: &str = r#"<link name="NAME"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"#;

fn link(name: &str) -> String {
    LINK.replace("NAME", name)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/>{extra}</joint>"#
    )
}

const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="10" velocity="2"/>"#;

fn robot(body: &str) -> String {
    format!(r#"<robot name="r">{body}</robot>"#)
}

fn rejects(urdf: &str, expected: &[&str]) {
    match RobotModel::from_urdf_str(urdf) {
        Ok(_) => panic!("accepted a broken URDF:\n{urdf}"),
        Err(e) => {
            let msg = e.to_string();
            for part in expected {
                assert!(msg.contains(part), "message '{msg}' lacks '{part}'");
            }
        }
    }
}

#[test]
fn a_valid_two_link_robot_loads() {
    let urdf = robot(&format!("{}{}{}", link("a"), link("b"), joint("j", "revolute", "a", "b", LIMIT)));
    let m = RobotModel::from_urdf_str(&urdf).unwrap();
    assert_eq!(m.dof(), 1);
    assert_eq!(m.joint_names().collect::<Vec<_>>(), ["j"]);
}

#[test]
fn broken_urdfs_are_rejected_with_specific_messages() {
    let a = link("a");
    let b = link("b");
    let c = link("c");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("not xml", "<robot><link".into(), vec!["does not parse"]),
        ("no links", robot(""), vec!["no <link>"]),
        ("duplicate link", robot(&format!("{a}{a}")), vec!["two links are named 'a'"]),
        (
            "duplicate joint",
            robot(&format!("{a}{b}{c}{}{}", joint("j", "fixed", "a", "b", ""), joint("j", "fixed", "b", "c", ""))),
            vec!["two joints are named 'j'"],
        ),
        (
            "unknown child link",
            robot(&format!("{a}{}", joint("j", "fixed", "a", "zz", ""))),
            vec!["child link 'zz'", "links: [a]"],
        ),
        ("unknown parent link", robot(&format!("{a}{}", joint("j", "fixed", "zz", "a", ""))), vec!["parent link 'zz'"]),
        ("two roots", robot(&format!("{a}{b}")), vec!["2 root links [a, b]"]),
        (
            "cycle",
            robot(&format!("{a}{b}{}{}", joint("j1", "fixed", "a", "b", ""), joint("j2", "fixed", "b", "a", ""))),
            vec!["no root link"],
        ),
        (
            "two parents",
            robot(&format!("{a}{b}{c}{}{}", joint("j1", "fixed", "a", "c", ""), joint("j2", "fixed", "b", "c", ""))),
            vec!["child of two joints", "'j1'", "'j2'"],
        ),
        (
            "cycle beside a root",
            robot(&format!("{a}{b}{c}{}{}", joint("j1", "fixed", "b", "c", ""), joint("j2", "fixed", "c", "b", ""))),
            vec!["not connected to the root 'a'"],
        ),
        (
            "unsupported type",
            robot(&format!("{a}{b}{}", joint("j", "floating", "a", "b", ""))),
            vec!["joint 'j' has type 'floating'", "supported: revolute, continuous, prismatic, fixed"],
        ),
        (
            "zero axis",
            robot(&format!("{a}{b}{}", joint("j", "revolute", "a", "b", LIMIT).replace("0 0 1", "0 0 0"))),
            vec!["joint 'j' has axis", "zero length"],
        ),
        (
            "lower above upper",
            robot(&format!("{a}{b}{}", joint("j", "revolute", "a", "b", &LIMIT.replace("-1", "2")))),
            vec!["lower limit 2 above upper limit 1"],
        ),
        (
            "zero velocity limit",
            robot(&format!(
                "{a}{b}{}",
                joint("j", "revolute", "a", "b", &LIMIT.replace("velocity=\"2\"", "velocity=\"0\""))
            )),
            vec!["velocity", "positive"],
        ),
        (
            "zero effort",
            robot(&format!(
                "{a}{b}{}",
                joint("j", "prismatic", "a", "b", &LIMIT.replace("effort=\"10\"", "effort=\"0\""))
            )),
            vec!["effort", "positive"],
        ),
        (
            "massless moving link",
            robot(&format!(r#"{a}<link name="b"/>{}"#, joint("j", "revolute", "a", "b", LIMIT))),
            vec!["link 'b' is moved by a joint but has no mass"],
        ),
        (
            "inertia not positive definite",
            robot(&format!(
                "{a}{}{}",
                link("b").replace(r#"izz="0.01""#, r#"izz="-0.01""#),
                joint("j", "revolute", "a", "b", LIMIT)
            )),
            vec!["link 'b'", "not positive definite"],
        ),
        (
            "inertia violates triangle inequality",
            robot(&format!(
                "{a}{}{}",
                link("b").replace(r#"izz="0.01""#, r#"izz="0.05""#),
                joint("j", "revolute", "a", "b", LIMIT)
            )),
            vec!["link 'b'", "triangle inequality"],
        ),
        (
            "negative box size",
            robot(r#"<link name="a"><collision><geometry><box size="1 -1 1"/></geometry></collision></link>"#),
            vec!["link 'a'", "box size y", "positive"],
        ),
    ];
    for (name, urdf, expected) in cases {
        eprintln!("case: {name}");
        rejects(&urdf, &expected);
    }
}

#[test]
fn a_missing_file_says_which_path() {
    let err = RobotModel::from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/robot.urdf"), "{err}");
}

#[test]
fn unknown_names_list_the_valid_ones() {
    let m = RobotModel::humanoid().unwrap();
    let err = m.link_id("palm").unwrap_err().to_string();
    assert!(err.contains("frame 'palm' not found") && err.contains("hand") && err.contains("gaze"), "{err}");
    let err = m.joint_id("elbow").unwrap_err().to_string();
    assert!(err.contains("joint 'elbow' not found") && err.contains("r_elbow"), "{err}");
}

#[test]
fn the_humanoid_has_thirteen_joints_and_its_frames() {
    let m = RobotModel::humanoid().unwrap();
    assert_eq!(m.dof(), 13);
    for f in ["hand", "gaze", "torso", "head", "r_upper_arm", "r_forearm"] {
        m.link_id(f).unwrap();
    }
}

/// Deeply nested XML is refused before parsing (20,000 levels used to overflow the XML
/// parser's stack and abort the process; 200,000 spun for minutes first).
#[test]
fn deeply_nested_xml_is_a_clear_error_not_a_crash() {
    for levels in [150, 20_000, 200_000] {
        let urdf =
            format!("<robot name=\"deep\">{}{}</robot>", "<link name=\"a\">".repeat(levels), "</link>".repeat(levels));
        let err = RobotModel::from_urdf_str(&urdf).unwrap_err().to_string();
        assert!(err.contains("nested more than 100 deep"), "{levels}: {err}");
    }
    // Comments, declarations and self-closing tags do not count as levels.
    let flat = "<?xml version=\"1.0\"?><!-- c --><robot name=\"flat\"><link name=\"l\"/></robot>";
    assert!(RobotModel::from_urdf_str(flat).is_ok());
}

/// A value that is not a number names its element and attribute (the XML parser only
/// said "invalid float literal").
#[test]
fn a_value_that_is_not_a_number_names_its_element() {
    let urdf = r#"<robot name="r"><link name="a"><inertial><mass value="heavy"/></inertial></link></robot>"#;
    let err = RobotModel::from_urdf_str(urdf).unwrap_err().to_string();
    assert!(err.contains(r#"<mass value="heavy">"#) && err.contains("not a number"), "{err}");
    let urdf = r#"<robot name="r"><link name="a"><visual><origin xyz="0 0 x"/><geometry><sphere radius="0.1"/></geometry></visual></link></robot>"#;
    let err = RobotModel::from_urdf_str(urdf).unwrap_err().to_string();
    assert!(err.contains(r#"<origin xyz="0 0 x">"#), "{err}");
}
