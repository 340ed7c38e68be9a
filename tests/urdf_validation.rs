//! Every broken URDF is rejected with a message that names the problem.

use reachlab::model::UrdfOptions;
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
    rejects_with(urdf, &UrdfOptions::default(), expected)
}

fn rejects_with(urdf: &str, options: &UrdfOptions, expected: &[&str]) {
    match RobotModel::from_urdf_str_with(urdf, options) {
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

/// What real URDFs get wrong and MuJoCo repairs is repaired, each repair listed with
/// the element it changed; strict mode refuses each with the same words.
#[test]
fn repairable_urdfs_are_repaired_and_listed_or_refused_in_strict_mode() {
    let a = link("a");
    let b = link("b");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "zero velocity limit",
            robot(&format!(
                "{a}{b}{}",
                joint("j", "revolute", "a", "b", &LIMIT.replace("velocity=\"2\"", "velocity=\"0\""))
            )),
            vec!["joint 'j'", "velocity=\"0\"", "2 rad/s"],
        ),
        (
            "zero effort",
            robot(&format!(
                "{a}{b}{}",
                joint("j", "prismatic", "a", "b", &LIMIT.replace("effort=\"10\"", "effort=\"0\""))
            )),
            vec!["joint 'j'", "effort=\"0\"", "100 N"],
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
            vec!["link 'b'", "not positive definite", "use"],
        ),
        (
            "inertia violates triangle inequality",
            robot(&format!(
                "{a}{}{}",
                link("b").replace(r#"izz="0.01""#, r#"izz="0.05""#),
                joint("j", "revolute", "a", "b", LIMIT)
            )),
            vec!["link 'b'", "triangle inequality", "use 2.000e-2, 2.000e-2, 4.000e-2"],
        ),
    ];
    let strict = UrdfOptions { strict: true, ..UrdfOptions::default() };
    for (name, urdf, expected) in cases {
        eprintln!("case: {name}");
        let model = RobotModel::from_urdf_str(&urdf).unwrap_or_else(|e| panic!("{name}: {e}"));
        let repairs: Vec<String> = model.repairs().iter().map(|r| r.to_string()).collect();
        assert_eq!(repairs.len(), 1, "{name}: {repairs:?}");
        for part in &expected {
            assert!(repairs[0].contains(part), "{name}: repair '{}' lacks '{part}'", repairs[0]);
        }
        let mut expected = expected;
        expected.push("strict");
        rejects_with(&urdf, &strict, &expected);
    }
    // The repaired robot simulates.
    let massless = robot(&format!(r#"{a}<link name="b"/>{}"#, joint("j", "revolute", "a", "b", LIMIT)));
    let model = RobotModel::from_urdf_str(&massless).unwrap();
    assert_eq!(model.links()[1].inertial.mass, reachlab::model::MIN_MASS);
    let mut sim = reachlab::sim::Sim::new(&model, Default::default()).unwrap();
    sim.step().unwrap();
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

/// A binary STL of `triangles` copies of one triangle, its header starting "solid" as
/// many exporters write it.
fn binary_stl(triangles: u32) -> Vec<u8> {
    let mut out = b"solid exported by a CAD tool".to_vec();
    out.resize(80, b' ');
    out.extend(triangles.to_le_bytes());
    let mut record = vec![0u8; 12];
    for v in [[0.0f32, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]] {
        v.iter().for_each(|x| record.extend(x.to_le_bytes()));
    }
    record.extend([0, 0]);
    for _ in 0..triangles {
        out.extend(&record);
    }
    out
}

fn mesh_robot(filename: &str) -> String {
    robot(&format!(
        r#"<link name="base"><collision><geometry><mesh filename="{filename}"/></geometry></collision></link>"#
    ))
}

/// Mesh files that cannot be used are errors naming the file, the link and what was
/// wrong; a mesh that cannot be found lists every place looked in.
#[test]
fn meshes_that_cannot_be_used_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("reachlab-meshes-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("my_robot/meshes")).unwrap();
    let write = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    write("empty.stl", b"");
    write("text.stl", b"this is not a mesh");
    write("huge.stl", &binary_stl(1_000_000));
    write("solid_header.stl", &binary_stl(4));
    write("my_robot/meshes/part.stl", &binary_stl(4));
    let load = |filename: &str| {
        let urdf = dir.join("robot.urdf");
        std::fs::write(&urdf, mesh_robot(filename)).unwrap();
        RobotModel::from_urdf_file(&urdf)
    };
    let cases: &[(&str, &[&str])] = &[
        ("missing.stl", &["mesh 'missing.stl' of link 'base'", "no such file", "missing.stl"]),
        ("empty.stl", &["empty.stl", "the file is empty"]),
        ("text.stl", &["text.stl", "not a mesh"]),
        ("huge.stl", &["huge.stl", "1000000 triangles", "at most 500000"]),
        (
            "package://nowhere/meshes/part.stl",
            &["package://nowhere/meshes/part.stl", "looked in [", "nowhere/meshes/part.stl", "--package-path"],
        ),
    ];
    for (filename, expected) in cases {
        let err = load(filename).expect_err(filename).to_string();
        for part in *expected {
            assert!(err.contains(part), "{filename}: '{err}' lacks '{part}'");
        }
    }
    // What does load: a binary STL whose header says "solid", a relative path, a package
    // found by walking up from the URDF, and one found on the search path.
    for filename in ["solid_header.stl", "my_robot/meshes/part.stl"] {
        let model = load(filename).unwrap_or_else(|e| panic!("{filename}: {e}"));
        assert_eq!(model.meshes().values().next().unwrap().triangles.len(), 4);
    }
    std::fs::write(dir.join("my_robot/robot.urdf"), mesh_robot("package://my_robot/meshes/part.stl")).unwrap();
    RobotModel::from_urdf_file(dir.join("my_robot/robot.urdf")).unwrap();
    let options = UrdfOptions { package_path: vec![dir.clone()], ..UrdfOptions::default() };
    RobotModel::from_urdf_str_with(&mesh_robot("package://my_robot/meshes/part.stl"), &options).unwrap();
    // Kinematics need no meshes.
    let kinematics = UrdfOptions::kinematics();
    RobotModel::from_urdf_str_with(&mesh_robot("missing.stl"), &kinematics).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}
