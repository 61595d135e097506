use super::calibration::{ACTION_DURATION_S, ACTION_SPEED_M_S, WHEEL_TRACK_M};
use crate::SimError;

/// One of the seven hand-coded moves: a wheel-speed pair held for the action's duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    /// The name, e.g. `"forward"` or `"left_30"`.
    pub name: &'static str,
    /// Heading change over the whole action (rad, positive turns left).
    pub heading_change_rad: f64,
}

/// The seven actions in wandering priority order: forward, then turns to either side by a
/// heading change of 30, 60 and 90 degrees over the action (their displacement points half
/// that far to the side: the chord of the arc).
pub const ACTIONS: [Action; 7] = [
    Action { name: "forward", heading_change_rad: 0.0 },
    Action { name: "left_30", heading_change_rad: std::f64::consts::FRAC_PI_6 },
    Action { name: "right_30", heading_change_rad: -std::f64::consts::FRAC_PI_6 },
    Action { name: "left_60", heading_change_rad: std::f64::consts::FRAC_PI_3 },
    Action { name: "right_60", heading_change_rad: -std::f64::consts::FRAC_PI_3 },
    Action { name: "left_90", heading_change_rad: std::f64::consts::FRAC_PI_2 },
    Action { name: "right_90", heading_change_rad: -std::f64::consts::FRAC_PI_2 },
];

impl Action {
    /// Looks an action up by name.
    pub fn by_name(name: &str) -> Result<(usize, Action), SimError> {
        ACTIONS.iter().enumerate().find(|(_, a)| a.name == name).map(|(i, a)| (i, *a)).ok_or_else(|| {
            SimError::UnknownAction {
                name: name.to_string(),
                expected: ACTIONS.iter().map(|a| a.name).collect::<Vec<_>>().join(", "),
            }
        })
    }

    /// Commanded yaw rate (rad/s).
    pub fn yaw_rate_rad_s(&self) -> f64 {
        self.heading_change_rad / ACTION_DURATION_S
    }

    /// The (left, right) wheel speeds (m/s) that produce this move.
    pub fn wheel_speeds_m_s(&self) -> (f64, f64) {
        let half = 0.5 * self.yaw_rate_rad_s() * WHEEL_TRACK_M;
        (ACTION_SPEED_M_S - half, ACTION_SPEED_M_S + half)
    }
}
