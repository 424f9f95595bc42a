//! The container the disks live in: a circle (with a wall) or a periodic square.

use serde::{Deserialize, Serialize};

/// The container the disks live in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Container {
    /// A circle of radius R; disk centres stay within R − d/2.
    Circle {
        /// R.
        radius: f64,
    },
    /// A periodic square of side L (minimum image).
    Periodic {
        /// L.
        side: f64,
    },
}

impl Container {
    /// Whether the box is periodic, and its size (R of the circle, L of the square): what a
    /// state file's header records.
    pub fn periodic_and_size(&self) -> (bool, f64) {
        match *self {
            Container::Circle { radius } => (false, radius),
            Container::Periodic { side } => (true, side),
        }
    }
}
