//! The ROS 2 Jazzy message definitions a bag's schemas carry (`ros2msg` encoding): each
//! type's fields once, and a definition as `ros2 bag record` and rosbags write it, the
//! type's own text followed by every type it uses, depth first in order of first use,
//! each after a line of 80 `=` and `MSG: pkg/Type`.

/// Every type used, with its fields (constants first), as Jazzy defines them.
const TYPES: &[(&str, &str)] = &[
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec"),
    ("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec"),
    ("std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id"),
    ("std_msgs/String", "string data"),
    ("std_msgs/ColorRGBA", "float32 r\nfloat32 g\nfloat32 b\nfloat32 a"),
    ("rosgraph_msgs/Clock", "builtin_interfaces/Time clock"),
    (
        "sensor_msgs/JointState",
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort",
    ),
    ("sensor_msgs/CompressedImage", "std_msgs/Header header\nstring format\nuint8[] data"),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z"),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z"),
    ("geometry_msgs/Quaternion", "float64 x\nfloat64 y\nfloat64 z\nfloat64 w"),
    ("geometry_msgs/Pose", "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation"),
    ("geometry_msgs/Transform", "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation"),
    (
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform",
    ),
    ("geometry_msgs/Wrench", "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque"),
    ("geometry_msgs/WrenchStamped", "std_msgs/Header header\ngeometry_msgs/Wrench wrench"),
    ("tf2_msgs/TFMessage", "geometry_msgs/TransformStamped[] transforms"),
    ("visualization_msgs/UVCoordinate", "float32 u\nfloat32 v"),
    ("visualization_msgs/MeshFile", "string filename\nuint8[] data"),
    (
        "visualization_msgs/Marker",
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\n\
         int32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\n\
         int32 TRIANGLE_LIST=11\nint32 ARROW_STRIP=12\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n\
         std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n\
         geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\n\
         bool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\n\
         sensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\nstring text\n\
         string mesh_resource\nvisualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials",
    ),
    ("visualization_msgs/MarkerArray", "visualization_msgs/Marker[] markers"),
];

/// The fields of `name` (`pkg/Type`), if it is one of [`TYPES`].
fn fields(name: &str) -> Option<&'static str> {
    TYPES.iter().find(|(n, _)| *n == name).map(|(_, f)| *f)
}

/// The `pkg/msg/Type` name of a schema: `sensor_msgs/msg/JointState` for
/// `sensor_msgs/JointState`.
pub fn schema_name(name: &str) -> String {
    name.replacen('/', "/msg/", 1)
}

/// The full definition of `name` (`pkg/Type`) with the types it uses, or `None` for a
/// type this module does not define.
pub fn definition(name: &str) -> Option<String> {
    // Depth first, in order of first use: each type's own dependencies come right after
    // it, before those of the types that follow it.
    let (mut order, mut stack) = (Vec::new(), vec![name]);
    while let Some(next) = stack.pop() {
        if order.contains(&next) {
            continue;
        }
        order.push(next);
        let mut used: Vec<&str> = fields(next)?
            .lines()
            .filter_map(|line| line.split_whitespace().next())
            .map(|ty| ty.trim_end_matches("[]"))
            .filter(|ty| ty.contains('/'))
            .collect();
        used.reverse();
        stack.extend(used);
    }
    let mut text = fields(name)?.to_string();
    for dependency in &order[1..] {
        text.push_str(&format!("\n{}\nMSG: {dependency}\n{}", "=".repeat(80), fields(dependency)?));
    }
    text.push('\n');
    Some(text)
}

/// The RIHS01 type-description hash Jazzy gives each top-level type a bag uses
/// (`type_description_hash` in `metadata.yaml`), or `None` for another.
pub fn type_hash(name: &str) -> Option<&'static str> {
    const HASHES: &[(&str, &str)] = &[
        ("rosgraph_msgs/Clock", "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564"),
        ("sensor_msgs/JointState", "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e"),
        ("tf2_msgs/TFMessage", "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087"),
        ("std_msgs/String", "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"),
        ("geometry_msgs/WrenchStamped", "RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77"),
        ("visualization_msgs/MarkerArray", "RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf"),
    ];
    HASHES.iter().find(|(n, _)| *n == name).map(|(_, h)| *h)
}
