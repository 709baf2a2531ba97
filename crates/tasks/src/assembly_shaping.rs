//! Our shaping of the assembly's reward (none of it in the paper's Eq. 11): the clearance cost and the
//! linear distance term measured over the peg's top, which both steer the nut up over the peg and down
//! around it instead of along Eq. 11's straight line to the peg's origin (into the peg's side).
use crate::reward_geometry::{distance, sq_errors};
use serde::{Deserialize, Serialize};

/// Clearance shaping of the assembly: while the nut's centre is farther than `radius` from the peg's axis
/// (in xy), the reward adds `k * max(0, (peg_z + h) - nut_z)`, so that the way to Eq. 11's optimum
/// goes up over the peg's top and down around it. `h` is `height`, or with `ramp` a cone: `height` at
/// `radius`, falling linearly to 0 at `ramp` from the axis. Within `radius` the term is 0, so entering the
/// column above the peg never lowers the reward.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clearance {
    /// Weight per metre below the clearance height (<= 0).
    pub k: f64,
    /// Clearance height of the nut's centre above the peg's origin, m (the peg's top is 0.1 m above it).
    pub height: f64,
    /// xy distance from the peg's axis inside which the term is off, m.
    pub radius: f64,
    /// xy distance from the peg's axis beyond which the term is off, m (> `radius`); between the two the
    /// clearance height falls linearly, so a nut far from the peg may travel low and rises as it nears it
    /// (default none: `height` everywhere off the axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp: Option<f64>,
}

impl Clearance {
    /// The clearance term for a nut at `nut` and a peg whose origin is `peg`.
    pub fn reward(&self, nut: &[f64; 3], peg: &[f64; 3]) -> f64 {
        let d = (nut[0] - peg[0]).hypot(nut[1] - peg[1]);
        if d <= self.radius {
            return 0.0;
        }
        let h = self.ramp.map_or(self.height, |outer| self.height * ((outer - d) / (outer - self.radius)).clamp(0.0, 1.0));
        self.k * (peg[2] + h - nut[2]).max(0.0)
    }
}

/// The assembly's linear distance term measured over the peg's top: while the nut's centre is farther
/// than `radius` from the peg's axis (in xy) its distance to the target T is `|P_n - V| + |V - T|`, V the
/// point on the axis `height` over the peg's origin; within `radius` it is the straight `|P_n - T|`. So the
/// shortest way to Eq. 11's target goes to the column over the peg and down it, and leaving the column
/// below V costs the climb back. At V's height the step into the column changes the distance by about
/// `radius` (the level way to V), not by the climb.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Approach {
    /// Height of the via point V over the peg's origin, m (the peg's top is 0.1 m over it).
    pub height: f64,
    /// xy distance from the peg's axis inside which the distance is the straight line, m.
    pub radius: f64,
}

impl Approach {
    /// The distance of a nut at `nut` from `target` by way of the column over the peg whose origin is `peg`.
    pub fn distance(&self, nut: &[f64; 3], peg: &[f64; 3], target: &[f64; 3]) -> f64 {
        if (nut[0] - peg[0]).hypot(nut[1] - peg[1]) <= self.radius {
            return distance(&sq_errors(nut, target));
        }
        let via = [peg[0], peg[1], peg[2] + self.height];
        distance(&sq_errors(nut, &via)) + distance(&sq_errors(&via, target))
    }
}
