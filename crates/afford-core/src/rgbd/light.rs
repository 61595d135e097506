//! [`Light`]: Lambertian shading, and the floor's and objects' albedo.

use crate::error::CoreError;

/// The light: a uniform (ambient) term plus one directional light, shading Lambertian
/// surfaces as `albedo (ambient + diffuse max(0, n . l))`, clamped to 1.
///
/// The default is uniform illumination (seed 002, Table 4.1: recognition "in conditions of
/// uniform illumination"): `ambient = 1`, `diffuse = 0`. Under light of equal radiance from
/// every direction a Lambertian surface has the same radiance whatever its orientation, so a
/// pixel shows its albedo exactly; no shadows are cast (neither term has any).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Unit vector towards the directional light (world); normalised on validation.
    pub direction: [f64; 3],
    /// Strength of the directional term (>= 0).
    pub diffuse: f64,
    /// Strength of the uniform term (>= 0).
    pub ambient: f64,
}

impl Default for Light {
    fn default() -> Self {
        Light { direction: [0.0, 0.0, 1.0], diffuse: 0.0, ambient: 1.0 }
    }
}

impl Light {
    /// The validated light with a unit `direction`, naming the first bad field.
    pub fn validated(&self) -> Result<Light, CoreError> {
        let d = self.direction;
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !(n.is_finite() && n > 0.0) {
            return Err(CoreError::invalid(
                "light.direction",
                format!("({}, {}, {})", d[0], d[1], d[2]),
                "must be a finite non-zero vector",
            ));
        }
        for (name, v) in [("light.diffuse", self.diffuse), ("light.ambient", self.ambient)] {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return Err(CoreError::invalid(name, v, "must be in [0, 100]"));
            }
        }
        Ok(Light { direction: d.map(|v| v / n), ..*self })
    }

    /// The shading factor of a surface with unit normal `n`.
    #[inline]
    pub fn shade(&self, n: [f64; 3]) -> f64 {
        let l = self.direction;
        self.ambient + self.diffuse * (n[0] * l[0] + n[1] * l[1] + n[2] * l[2]).max(0.0)
    }
}

/// The floor's default albedo: a mid grey-beige, like a lab's linoleum.
pub const FLOOR_ALBEDO: [f64; 3] = [0.55, 0.52, 0.47];

/// Rec. 709 luminance of a linear RGB albedo.
#[inline]
pub fn luminance(albedo: [f64; 3]) -> f64 {
    0.2126 * albedo[0] + 0.7152 * albedo[1] + 0.0722 * albedo[2]
}

/// Checks an albedo in `[0, 1]^3`, naming it.
pub fn checked_albedo(name: &str, a: [f64; 3]) -> Result<[f64; 3], CoreError> {
    if a.iter().any(|v| !(0.0..=1.0).contains(v)) {
        return Err(CoreError::invalid(name, format!("({}, {}, {})", a[0], a[1], a[2]), "must be in [0, 1]^3"));
    }
    Ok(a)
}
