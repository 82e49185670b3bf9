//! Task-space coordinates: the quantities of the tool a robot controls, such
//! as the SCARA's `(phi, x, y, z)` of the report's eqs 5-8.

use crate::math::Vec3;

/// One task coordinate of the tool frame, in the world frame.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskCoord {
    /// Tool-point position along world axis 0 (x), 1 (y) or 2 (z), metres.
    Position(usize),
    /// Planar orientation: the angle, about the world unit `axis`, from the
    /// world unit `reference` direction to the tool's `tool_axis` (in tool
    /// coordinates), `atan2(axis . (reference x a), reference . a)` with
    /// `a = R_world_tool tool_axis`; in `(-pi, pi]`. Its rate is `axis . omega`.
    /// For the SCARA (axis = -y1 = the revolute axes, reference = x1, tool
    /// axis x) it equals `theta2 + theta3`.
    Angle {
        /// Rotation axis (world), unit.
        axis: Vec3,
        /// Zero direction (world), unit, perpendicular to `axis`.
        reference: Vec3,
        /// The tool axis that turns (tool frame), unit.
        tool_axis: Vec3,
    },
}

/// A named task coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskEntry {
    /// Name as printed and parsed (`x`, `phi`, ...).
    pub name: String,
    /// What it measures.
    pub coord: TaskCoord,
}

/// The ordered task coordinates a model declares; task Jacobian rows follow this order.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSpace {
    /// The coordinates, in order.
    pub coords: Vec<TaskEntry>,
}

impl TaskSpace {
    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.coords.len()
    }
    /// True when no coordinates are declared.
    pub fn is_empty(&self) -> bool {
        self.coords.is_empty()
    }
    /// Index of the coordinate called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.coords.iter().position(|e| e.name == name)
    }
    /// True when coordinate `k` is an angle (rad) rather than a length (m).
    pub fn is_angle(&self, k: usize) -> bool {
        matches!(self.coords[k].coord, TaskCoord::Angle { .. })
    }
}

/// The task space `(phi, x, y, z)` of the seed report's SCARA, in the order
/// of its eq 16 (the one [`crate::kinematics::scara_ik`] solves for).
pub fn scara_task_space() -> TaskSpace {
    let pos = |name: &str, axis| TaskEntry {
        name: name.into(),
        coord: TaskCoord::Position(axis),
    };
    TaskSpace {
        coords: vec![
            TaskEntry {
                name: "phi".into(),
                coord: TaskCoord::Angle {
                    axis: -Vec3::y(),
                    reference: Vec3::x(),
                    tool_axis: Vec3::x(),
                },
            },
            pos("x", 0),
            pos("y", 1),
            pos("z", 2),
        ],
    }
}
