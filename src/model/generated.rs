//! Generated serial arms of any length, for measuring how costs scale with the number of
//! degrees of freedom.

use super::RobotModel;
use crate::error::{Error, Result};
use std::fmt::Write;

/// Link length of a generated arm (m).
const LINK_LENGTH: f64 = 0.12;

impl RobotModel {
    /// A fixed-base serial arm of `dof` revolute joints (1–64), built as URDF text and
    /// parsed like any other robot: joint i turns about z for even i and y for odd i,
    /// ±2.5 rad, 2 rad/s, 200 N·m; each link is 0.12 m long with a 0.03 m capsule
    /// collision and 1 kg at its middle (inertia 0.005 kg·m² about each axis), pointing
    /// up from the base. The last link is named `hand`.
    pub fn serial_arm(dof: usize) -> Result<Self> {
        if !(1..=64).contains(&dof) {
            return Err(Error::InvalidValue {
                what: "generated arm degrees of freedom".into(),
                why: format!("{dof} is not in 1–64"),
            });
        }
        let mut urdf = format!("<robot name=\"serial_arm_{dof}\">\n<link name=\"base\"/>\n");
        let half = 0.5 * LINK_LENGTH;
        for i in 0..dof {
            let (parent, child) = (
                if i == 0 { "base".to_string() } else { format!("link{i}") },
                if i + 1 == dof { "hand".to_string() } else { format!("link{}", i + 1) },
            );
            let axis = if i % 2 == 0 { "0 0 1" } else { "0 1 0" };
            let rise = if i == 0 { 0.0 } else { LINK_LENGTH };
            // Writing into a String cannot fail.
            let _ = write!(
                urdf,
                "<joint name=\"joint{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
                 <origin xyz=\"0 0 {rise}\"/><axis xyz=\"{axis}\"/>\
                 <limit lower=\"-2.5\" upper=\"2.5\" velocity=\"2\" effort=\"200\"/></joint>\n\
                 <link name=\"{child}\"><inertial><origin xyz=\"0 0 {half}\"/><mass value=\"1\"/>\
                 <inertia ixx=\"0.005\" iyy=\"0.005\" izz=\"0.005\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>\
                 <collision><origin xyz=\"0 0 {half}\"/><geometry><capsule radius=\"0.03\" length=\"0.06\"/></geometry></collision></link>\n"
            );
        }
        urdf.push_str("</robot>\n");
        Self::from_urdf_str(&urdf)
    }
}
