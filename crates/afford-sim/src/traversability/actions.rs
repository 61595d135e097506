use super::calibration::{
    ACTION_SPEED_M_S, ARC_30_INNER_M_S, PIVOT_90_INNER_M_S, TURN_60_INNER_M_S, TURN_60_OUTER_M_S, TURN_90_OUTER_M_S,
    WHEEL_TRACK_M,
};
use crate::SimError;

/// One of the seven hand-coded moves: a (left, right) wheel-speed pair held for the action's
/// duration (seed 000, section 4: "the wheel speeds are set to a certain value for a certain
/// duration"). Kurt3D is skid-steered, three wheels a side driven together, so one speed per
/// side is the whole command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    /// The name, e.g. `"forward"` or `"left_30"`.
    pub name: &'static str,
    /// Speed of the left wheels (m/s).
    pub left_m_s: f64,
    /// Speed of the right wheels (m/s).
    pub right_m_s: f64,
}

/// A turn to the left by wheel speeds (inner, outer); the right turn mirrors it.
const fn left(name: &'static str, inner_m_s: f64, outer_m_s: f64) -> Action {
    Action { name, left_m_s: inner_m_s, right_m_s: outer_m_s }
}

/// A turn to the right by wheel speeds (inner, outer).
const fn right(name: &'static str, inner_m_s: f64, outer_m_s: f64) -> Action {
    Action { name, left_m_s: outer_m_s, right_m_s: inner_m_s }
}

/// The seven actions in wandering priority order: forward, then turns to either side by a
/// heading change of 30, 60 and 90 degrees over the action, left before right.
///
/// Forward and the 30-degree turns drive at 0.4 m/s (the 30-degree turn on an arc of 1.53 m
/// radius); the 60-degree turns turn about a point 0.25 m from the centre, just outside the
/// inner wheels (which creep forward), and the 90-degree turns pivot about the inner wheels
/// (stopped). Why not about the centre: see [`super::calibration::PIVOT_90_INNER_M_S`]. The
/// speeds are in [`super::calibration`].
pub const ACTIONS: [Action; 7] = [
    Action { name: "forward", left_m_s: ACTION_SPEED_M_S, right_m_s: ACTION_SPEED_M_S },
    left("left_30", ARC_30_INNER_M_S, 2.0 * ACTION_SPEED_M_S - ARC_30_INNER_M_S),
    right("right_30", ARC_30_INNER_M_S, 2.0 * ACTION_SPEED_M_S - ARC_30_INNER_M_S),
    left("left_60", TURN_60_INNER_M_S, TURN_60_OUTER_M_S),
    right("right_60", TURN_60_INNER_M_S, TURN_60_OUTER_M_S),
    left("left_90", PIVOT_90_INNER_M_S, TURN_90_OUTER_M_S),
    right("right_90", PIVOT_90_INNER_M_S, TURN_90_OUTER_M_S),
];

impl Action {
    /// A move by wheel speeds, for calibration (the seven [`ACTIONS`] are the robot's).
    pub const fn from_wheel_speeds(name: &'static str, left_m_s: f64, right_m_s: f64) -> Action {
        Action { name, left_m_s, right_m_s }
    }

    /// Looks an action up by name.
    pub fn by_name(name: &str) -> Result<(usize, Action), SimError> {
        ACTIONS.iter().enumerate().find(|(_, a)| a.name == name).map(|(i, a)| (i, *a)).ok_or_else(|| {
            SimError::UnknownAction {
                name: name.to_string(),
                expected: ACTIONS.iter().map(|a| a.name).collect::<Vec<_>>().join(", "),
            }
        })
    }

    /// Commanded speed of the body's centre along its heading (m/s): the mean wheel speed.
    pub fn speed_m_s(&self) -> f64 {
        0.5 * (self.left_m_s + self.right_m_s)
    }

    /// Commanded yaw rate (rad/s, positive turns left): the wheel-speed difference over the track.
    pub fn yaw_rate_rad_s(&self) -> f64 {
        (self.right_m_s - self.left_m_s) / WHEEL_TRACK_M
    }

    /// Commanded heading change over the whole action (rad, positive turns left).
    pub fn heading_change_rad(&self) -> f64 {
        self.yaw_rate_rad_s() * super::calibration::ACTION_DURATION_S
    }

    /// The (left, right) wheel speeds (m/s).
    pub fn wheel_speeds_m_s(&self) -> (f64, f64) {
        (self.left_m_s, self.right_m_s)
    }

    /// Whether the move turns about a point closer than [`super::calibration::SHARP_TURN_RADIUS_M`]
    /// to the centre: such a turn covers little ground, so its success also needs its heading.
    pub fn is_sharp_turn(&self) -> bool {
        self.turn_radius_m() < super::calibration::SHARP_TURN_RADIUS_M
    }

    /// Distance from the body's centre to the point it turns about (m; infinite going straight).
    pub fn turn_radius_m(&self) -> f64 {
        let w = self.yaw_rate_rad_s();
        if w == 0.0 {
            f64::INFINITY
        } else {
            (self.speed_m_s() / w).abs()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traversability::calibration::ACTION_DURATION_S;

    #[test]
    fn the_turns_change_the_heading_their_names_say_and_mirror_each_other() {
        for (action, degrees) in ACTIONS.iter().zip([0.0, 30.0, -30.0, 60.0, -60.0, 90.0, -90.0_f64]) {
            let want = degrees.to_radians();
            assert!((action.heading_change_rad() - want).abs() < 1e-9, "{action:?}");
        }
        for pair in ACTIONS[1..].chunks(2) {
            assert_eq!((pair[0].left_m_s, pair[0].right_m_s), (pair[1].right_m_s, pair[1].left_m_s));
        }
    }

    #[test]
    fn the_sharp_turns_turn_about_points_near_the_inner_wheels() {
        // The 90-degree turns stop the inner wheels: the turn centre is half the track out.
        let half_track = 0.5 * WHEEL_TRACK_M;
        let (_, l60) = Action::by_name("left_60").expect("known");
        let (_, l90) = Action::by_name("left_90").expect("known");
        assert!(l90.left_m_s.abs() < 1e-12 && (l90.turn_radius_m() - half_track).abs() < 1e-9);
        assert!(l60.left_m_s > 0.0 && (l60.turn_radius_m() - 0.25).abs() < 1e-9);
        // Forward covers 0.8 m; the 30-degree arc the same path length.
        let (_, l30) = Action::by_name("left_30").expect("known");
        assert!((l30.speed_m_s() * ACTION_DURATION_S - 0.8).abs() < 1e-9);
        assert!(ACTIONS[0].turn_radius_m().is_infinite());
        // Only the 60- and 90-degree turns are judged by their heading too.
        let sharp: Vec<bool> = ACTIONS.iter().map(Action::is_sharp_turn).collect();
        assert_eq!(sharp, [false, false, false, true, true, true, true]);
    }
}
