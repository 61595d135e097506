//! [`CameraPose`]: where a camera is and how it is turned (world from camera, OpenCV axes), and
//! [`look_at`].

use crate::error::CoreError;
use crate::scanner::{rotate, Rotation3};

/// Largest accepted deviation of a given rotation from orthonormal (max |R^T R - I| entry):
/// loose enough for seed 002's extrinsic R, printed to four decimals (its rows are unit to
/// 4e-5), tight enough to catch a matrix that is not a rotation.
pub const ROTATION_TOLERANCE: f64 = 1e-3;

/// Largest accepted |coordinate| of a camera position (m).
pub const MAX_POSITION_M: f64 = 1.0e4;

/// A camera pose: optical centre `position_m` (world, m) and `rotation`, the 3 x 3
/// world-from-camera rotation (`v_world = R v_camera`; its columns are the camera's x right,
/// y down and z forward axes in the world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    position_m: [f64; 3],
    rotation: Rotation3,
}

fn max_deviation_from_orthonormal(r: &Rotation3) -> f64 {
    let mut worst = 0.0_f64;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| r[k][i] * r[k][j]).sum();
            let target = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((dot - target).abs());
        }
    }
    worst
}

fn determinant(r: &Rotation3) -> f64 {
    r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
}

fn format_matrix(r: &Rotation3) -> String {
    let row = |k: usize| format!("[{}, {}, {}]", r[k][0], r[k][1], r[k][2]);
    format!("[{}, {}, {}]", row(0), row(1), row(2))
}

/// Checks that `r` is finite, within [`ROTATION_TOLERANCE`] of orthonormal and right-handed,
/// naming it `name`, and returns the nearest rotation (the orthonormal polar factor, by
/// Newton-Schulz iterations `R <- R (3 I - R^T R) / 2`, which converge quadratically this close).
pub fn checked_rotation(name: &str, r: &Rotation3) -> Result<Rotation3, CoreError> {
    if r.iter().flatten().any(|v| !v.is_finite()) {
        return Err(CoreError::invalid(name, format_matrix(r), "must hold finite numbers"));
    }
    let deviation = max_deviation_from_orthonormal(r);
    if deviation > ROTATION_TOLERANCE {
        return Err(CoreError::invalid(
            name,
            format_matrix(r),
            format!("is not a rotation: R^T R differs from I by {deviation:.3e} (at most {ROTATION_TOLERANCE:e})"),
        ));
    }
    if determinant(r) <= 0.0 {
        return Err(CoreError::invalid(name, format_matrix(r), "is a reflection (determinant < 0), not a rotation"));
    }
    let mut q = *r;
    for _ in 0..8 {
        if max_deviation_from_orthonormal(&q) < 1e-15 {
            break;
        }
        let mut qtq = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                qtq[i][j] = (0..3).map(|k| q[k][i] * q[k][j]).sum();
            }
        }
        let mut next = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..3).map(|k| q[i][k] * ((if k == j { 3.0 } else { 0.0 }) - qtq[k][j])).sum();
                next[i][j] = 0.5 * s;
            }
        }
        q = next;
    }
    Ok(q)
}

fn checked_point(name: &str, p: [f64; 3]) -> Result<[f64; 3], CoreError> {
    if p.iter().any(|v| !v.is_finite() || v.abs() > MAX_POSITION_M) {
        return Err(CoreError::invalid(
            name,
            format!("({}, {}, {})", p[0], p[1], p[2]),
            format!("must be three finite coordinates within +-{MAX_POSITION_M} m"),
        ));
    }
    Ok(p)
}

impl CameraPose {
    /// A validated pose: `position_m` finite, `rotation` a rotation to within
    /// [`ROTATION_TOLERANCE`] (stored as its nearest exact rotation, see [`checked_rotation`]).
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming `position` or `rotation`.
    pub fn new(position_m: [f64; 3], rotation: Rotation3) -> Result<Self, CoreError> {
        let position_m = checked_point("position", position_m)?;
        let rotation = checked_rotation("rotation", &rotation)?;
        Ok(CameraPose { position_m, rotation })
    }

    /// The optical centre (world, m).
    pub fn position_m(&self) -> [f64; 3] {
        self.position_m
    }

    /// The world-from-camera rotation (exactly orthonormal to rounding).
    pub fn rotation(&self) -> &Rotation3 {
        &self.rotation
    }

    /// The world point of camera-frame point `p`.
    pub fn to_world(&self, p: [f64; 3]) -> [f64; 3] {
        let r = rotate(&self.rotation, p);
        [r[0] + self.position_m[0], r[1] + self.position_m[1], r[2] + self.position_m[2]]
    }

    /// The camera-frame point of world point `p`.
    pub fn to_camera(&self, p: [f64; 3]) -> [f64; 3] {
        let d = [p[0] - self.position_m[0], p[1] - self.position_m[1], p[2] - self.position_m[2]];
        crate::scanner::rotate_inverse(&self.rotation, d)
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The pose of a camera at `eye` looking at `target` with the image's "up" (-y) as close to
/// `up` as possible (OpenCV axes: z = forward = `target - eye` normalised, x = right =
/// z x up normalised, y = down = z x x).
///
/// # Errors
/// [`CoreError::InvalidParameter`] naming `eye`, `target` (equal to `eye`) or `up` (zero, or
/// parallel to the viewing direction).
pub fn look_at(eye: [f64; 3], target: [f64; 3], up: [f64; 3]) -> Result<CameraPose, CoreError> {
    let eye = checked_point("eye", eye)?;
    let target = checked_point("target", target)?;
    if up.iter().any(|v| !v.is_finite()) {
        return Err(CoreError::invalid("up", format!("({}, {}, {})", up[0], up[1], up[2]), "must be finite"));
    }
    let forward = sub(target, eye);
    let distance = norm(forward);
    if distance < 1e-9 {
        return Err(CoreError::invalid(
            "target",
            format!("({}, {}, {})", target[0], target[1], target[2]),
            "must differ from eye",
        ));
    }
    let z = forward.map(|v| v / distance);
    let up_norm = norm(up);
    let right = cross(z, up);
    let right_norm = norm(right);
    // sin of the angle between the view direction and up: below 1e-6 "right" is undefined.
    if up_norm == 0.0 || right_norm < 1e-6 * up_norm {
        return Err(CoreError::invalid(
            "up",
            format!("({}, {}, {})", up[0], up[1], up[2]),
            "must be non-zero and not parallel to target - eye",
        ));
    }
    let x = right.map(|v| v / right_norm);
    let y = cross(z, x);
    let rotation = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]];
    CameraPose::new(eye, rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_points_the_optical_axis_at_the_target_with_the_image_upright() {
        let pose = look_at([0.0, 0.0, 1.0], [2.0, 0.0, 1.0], [0.0, 0.0, 1.0]).expect("valid");
        // Forward +x world, right -y world, down -z world.
        let f = rotate(pose.rotation(), [0.0, 0.0, 1.0]);
        let r = rotate(pose.rotation(), [1.0, 0.0, 0.0]);
        let d = rotate(pose.rotation(), [0.0, 1.0, 0.0]);
        for (got, want) in [(f, [1.0, 0.0, 0.0]), (r, [0.0, -1.0, 0.0]), (d, [0.0, 0.0, -1.0])] {
            for k in 0..3 {
                assert!((got[k] - want[k]).abs() < 1e-12, "{got:?} vs {want:?}");
            }
        }
        let back = pose.to_camera([2.0, 0.0, 1.0]);
        assert!((back[2] - 2.0).abs() < 1e-12 && back[0].abs() < 1e-12 && back[1].abs() < 1e-12);
    }

    #[test]
    fn bad_rotations_and_points_are_refused_by_name() {
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let scaled = [[1.1, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mirror = [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for r in [scaled, mirror] {
            let e = CameraPose::new([0.0; 3], r).expect_err("not a rotation");
            assert!(e.to_string().contains("rotation"), "{e}");
        }
        let e = CameraPose::new([f64::NAN, 0.0, 0.0], id).expect_err("NaN");
        assert!(e.to_string().contains("position"), "{e}");
        assert!(look_at([0.0; 3], [0.0; 3], [0.0, 0.0, 1.0]).expect_err("same").to_string().contains("target"));
        assert!(look_at([0.0; 3], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]).expect_err("parallel").to_string().contains("up"));
    }

    #[test]
    fn a_near_rotation_is_replaced_by_the_nearest_rotation() {
        // Seed 002's printed extrinsic R (eq. 3.5).
        let r = [[0.9996, -0.0123, -0.0262], [0.0125, 0.9999, 0.0072], [0.0261, -0.0075, 0.9996]];
        let q = checked_rotation("rotation", &r).expect("near orthonormal");
        assert!(max_deviation_from_orthonormal(&q) < 1e-14);
        for i in 0..3 {
            for j in 0..3 {
                assert!((q[i][j] - r[i][j]).abs() < 1e-3);
            }
        }
    }
}
