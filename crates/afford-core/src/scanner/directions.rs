//! Ray directions and sensor rotations shared by the sensors built on the scanner core: the
//! seed-000 laser scanner (spherical rows of pitch and columns of yaw, see [`ScannerConfig`]) and
//! the seed-003 pinhole camera ([`crate::camera`]).
//!
//! Sensor frames are right-handed with x forward (the optical axis), y left and z up, like the
//! robot frame. Row 0 is the top of an image, column 0 its far left.
//!
//! [`ScannerConfig`]: super::ScannerConfig

/// A 3 x 3 rotation matrix, row-major: `v_world = R v_local`.
pub type Rotation3 = [[f64; 3]; 3];

/// Unit ray directions of a `width x height` pinhole camera with horizontal field of view
/// `h_fov_rad`, in the sensor frame, row-major. Pixel `(row, col)` looks through the centre of
/// its pixel: `normalize([f, w/2 - (col + 0.5), h/2 - (row + 0.5)])` with focal length
/// `f = (w / 2) / tan(h_fov / 2)` pixels (square pixels, principal point at the image centre).
/// Callers validate the sizes and `h_fov_rad` in `(0, pi)`.
pub fn pinhole_directions(width: usize, height: usize, h_fov_rad: f64) -> Vec<[f64; 3]> {
    let f = pinhole_focal_px(width, h_fov_rad);
    let mut out = Vec::with_capacity(width * height);
    for row in 0..height {
        let z = 0.5 * height as f64 - (row as f64 + 0.5);
        for col in 0..width {
            let y = 0.5 * width as f64 - (col as f64 + 0.5);
            let n = (f * f + y * y + z * z).sqrt();
            out.push([f / n, y / n, z / n]);
        }
    }
    out
}

/// Focal length (pixels) of a pinhole camera `width` pixels wide with horizontal field of view
/// `h_fov_rad`.
pub fn pinhole_focal_px(width: usize, h_fov_rad: f64) -> f64 {
    0.5 * width as f64 / (0.5 * h_fov_rad).tan()
}

/// The rotation `Rz(yaw) Ry(pitch) Rx(roll)` (intrinsic z-y'-x'', as ROS): heading about z, then
/// pitch about the new y (left) axis, positive **nose down**, then roll about the new x axis.
pub fn rotation_zyx(yaw_rad: f64, pitch_rad: f64, roll_rad: f64) -> Rotation3 {
    let (sy, cy) = yaw_rad.sin_cos();
    let (sp, cp) = pitch_rad.sin_cos();
    let (sr, cr) = roll_rad.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// `a b` for rotations.
pub fn compose(a: &Rotation3, b: &Rotation3) -> Rotation3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

/// `R v`.
#[inline]
pub fn rotate(r: &Rotation3, v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

/// `R^T v` (the inverse rotation).
#[inline]
pub fn rotate_inverse(r: &Rotation3, v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pinhole_centre_and_corners() {
        let d = pinhole_directions(4, 2, std::f64::consts::FRAC_PI_2);
        // f = 2 px: pixel (0, 0) looks up-left, (1, 3) down-right.
        let n = (4.0f64 + 1.5 * 1.5 + 0.25).sqrt();
        assert!((d[0][0] - 2.0 / n).abs() < 1e-12 && (d[0][1] - 1.5 / n).abs() < 1e-12 && d[0][2] > 0.0);
        assert!(d[7][1] < 0.0 && d[7][2] < 0.0);
    }

    #[test]
    fn positive_pitch_tilts_the_nose_down() {
        let r = rotation_zyx(0.0, 0.3, 0.0);
        let f = rotate(&r, [1.0, 0.0, 0.0]);
        assert!((f[2] + 0.3f64.sin()).abs() < 1e-12);
        let r = rotation_zyx(0.4, -0.2, 0.7);
        let v = rotate_inverse(&r, rotate(&r, [0.3, -1.0, 2.0]));
        assert!((v[0] - 0.3).abs() < 1e-12 && (v[1] + 1.0).abs() < 1e-12 && (v[2] - 2.0).abs() < 1e-12);
    }
}
