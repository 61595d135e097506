//! What a surface looks like: a base colour and a seeded procedural texture.
//!
//! The texture is a function of a point in the part's own frame (the frame of
//! [`crate::geometry::RayHit::point_local`]: centred on the part, its axis along local z), so it
//! moves with the part. The `seed` shifts the pattern (stripe phase, checker offset, noise field)
//! so two instances of one category differ the way two real cans do. Evaluation is pure
//! arithmetic on the point and the seed: the same scene renders to the same bits everywhere.

use serde::{Deserialize, Serialize};

use crate::error::{finite, positive_at_most, CoreError};

/// The default colour: a neutral mid grey.
pub const DEFAULT_COLOR: [f64; 3] = [0.5, 0.5, 0.5];
/// Largest accepted texture length scale (m).
pub const MAX_TEXTURE_SCALE_M: f64 = 100.0;

/// A local axis of a part (the direction stripes vary along).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Local x.
    X,
    /// Local y.
    Y,
    /// Local z (the axis of cylinders, cups, cans, frusta): horizontal bands on an upright one.
    #[default]
    Z,
}

impl Axis {
    fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// A procedural texture over the base colour. In JSON `{"kind": "stripes", ...}`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Texture {
    /// The base colour everywhere.
    #[default]
    Uniform,
    /// Alternating bands of the base colour and `color`, each `period_m / 2` wide, varying
    /// along `axis`; the seed shifts their phase.
    Stripes {
        /// Length of one base + second band pair (m).
        period_m: f64,
        /// The second colour.
        color: [f64; 3],
        /// The local axis the bands vary along (default z).
        #[serde(default)]
        axis: Axis,
    },
    /// A 3-D checkerboard of cubes `cell_m` wide in the base colour and `color`; the seed
    /// offsets the lattice.
    Checker {
        /// Cube side (m).
        cell_m: f64,
        /// The second colour.
        color: [f64; 3],
    },
    /// The base colour scaled by `1 + amplitude * n(p / scale_m)`, clamped to [0, 1], with `n`
    /// a seeded value noise in [-1, 1] (smooth trilinear interpolation of a hashed lattice).
    Noise {
        /// Feature size (m): the lattice spacing.
        scale_m: f64,
        /// Relative brightness variation, in [0, 1].
        amplitude: f64,
    },
    /// A printed band of `color` between local heights `z_min_m` and `z_max_m` (along the
    /// part's axis, from its centre: a 12 cm can spans -0.06 to 0.06), the base colour elsewhere.
    LabelBand {
        /// Lower edge of the band (m, local z).
        z_min_m: f64,
        /// Upper edge of the band (m, local z).
        z_max_m: f64,
        /// The band's colour.
        color: [f64; 3],
    },
}

impl Texture {
    /// The JSON / Python name of the kind (`"uniform"`, `"stripes"`, `"checker"`, `"noise"`,
    /// `"label_band"`).
    pub fn kind(&self) -> &'static str {
        match self {
            Texture::Uniform => "uniform",
            Texture::Stripes { .. } => "stripes",
            Texture::Checker { .. } => "checker",
            Texture::Noise { .. } => "noise",
            Texture::LabelBand { .. } => "label_band",
        }
    }
}

/// The look of an object or part: base colour, texture and the texture's seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Appearance {
    /// Base albedo `(r, g, b)`, each in [0, 1].
    pub color: [f64; 3],
    /// The procedural pattern over it.
    pub texture: Texture,
    /// Shifts the pattern so two instances differ.
    pub seed: u64,
}

impl Default for Appearance {
    fn default() -> Self {
        Appearance { color: DEFAULT_COLOR, texture: Texture::Uniform, seed: 0 }
    }
}

fn check_color(name: &str, color: [f64; 3]) -> Result<(), CoreError> {
    for (c, v) in ["r", "g", "b"].iter().zip(color) {
        let field = format!("{name}.{c}");
        finite(&field, v)?;
        if !(0.0..=1.0).contains(&v) {
            return Err(CoreError::invalid(field, v, "must be in [0, 1]"));
        }
    }
    Ok(())
}

/// splitmix64: a well-mixed 64-bit hash, enough for a texture lattice.
fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A number in [0, 1) from the seed and a salt.
fn unit(seed: u64, salt: u64) -> f64 {
    (mix64(seed ^ mix64(salt)) >> 11) as f64 / (1u64 << 53) as f64
}

/// Value in [-1, 1] at a lattice point.
fn lattice(seed: u64, i: i64, j: i64, k: i64) -> f64 {
    let h = mix64(seed ^ mix64((i as u64) ^ mix64((j as u64) ^ mix64(k as u64))));
    2.0 * ((h >> 11) as f64 / (1u64 << 53) as f64) - 1.0
}

/// Seeded 3-D value noise in [-1, 1], smoothstep-interpolated between unit lattice points.
fn value_noise(seed: u64, p: [f64; 3]) -> f64 {
    let cell = p.map(f64::floor);
    let f = [p[0] - cell[0], p[1] - cell[1], p[2] - cell[2]].map(|t| t * t * (3.0 - 2.0 * t));
    let (i, j, k) = (cell[0] as i64, cell[1] as i64, cell[2] as i64);
    let mut acc = 0.0;
    for dk in 0..2 {
        for dj in 0..2 {
            for di in 0..2 {
                let w = (if di == 1 { f[0] } else { 1.0 - f[0] })
                    * (if dj == 1 { f[1] } else { 1.0 - f[1] })
                    * (if dk == 1 { f[2] } else { 1.0 - f[2] });
                acc += w * lattice(seed, i + di, j + dj, k + dk);
            }
        }
    }
    acc
}

/// The eight lattice values of the value-noise cell last evaluated, so that neighbouring
/// pixels in one cell (a camera sees ~10 per cell) hash nothing: see
/// [`Appearance::albedo_rgb_cached`]. Start from [`NoiseCell::default`].
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct NoiseCell {
    key: Option<(u64, i64, i64, i64)>,
    values: [f64; 8],
}

/// `x.floor()` without the libm call (the baseline x86-64 target has no rounding instruction);
/// the same value for every finite `x` (a truncation is exact below 2^63).
#[inline(always)]
fn floor_fast(x: f64) -> f64 {
    if x.abs() < 9.0e15 {
        // Truncation towards 0, then branch-free down by one for negative fractions; floor
        // keeps the sign of x (-0.0 stays -0.0).
        let t = x as i64 as f64;
        (t - f64::from(u8::from(t > x))).copysign(x)
    } else {
        x.floor()
    }
}

/// [`value_noise`] through `cell`: the same operations in the same order, hence the same bits.
#[inline]
fn value_noise_cached(seed: u64, p: [f64; 3], cell: &mut NoiseCell) -> f64 {
    let c = p.map(floor_fast);
    let f = [p[0] - c[0], p[1] - c[1], p[2] - c[2]].map(|t| t * t * (3.0 - 2.0 * t));
    let (i, j, k) = (c[0] as i64, c[1] as i64, c[2] as i64);
    if cell.key != Some((seed, i, j, k)) {
        for dk in 0..2 {
            for dj in 0..2 {
                for di in 0..2 {
                    cell.values[(dk * 2 + dj) * 2 + di] = lattice(seed, i + di as i64, j + dj as i64, k + dk as i64);
                }
            }
        }
        cell.key = Some((seed, i, j, k));
    }
    let mut acc = 0.0;
    for dk in 0..2 {
        for dj in 0..2 {
            for di in 0..2 {
                let w = (if di == 1 { f[0] } else { 1.0 - f[0] })
                    * (if dj == 1 { f[1] } else { 1.0 - f[1] })
                    * (if dk == 1 { f[2] } else { 1.0 - f[2] });
                acc += w * cell.values[(dk * 2 + dj) * 2 + di];
            }
        }
    }
    acc
}

impl Appearance {
    /// A uniform colour.
    pub fn uniform(color: [f64; 3]) -> Self {
        Appearance { color, ..Appearance::default() }
    }

    /// Checks colours and texture parameters; `name` prefixes parameter names (`"objects[2]."`).
    pub fn validate(&self, name: &str) -> Result<(), CoreError> {
        check_color(&format!("{name}color"), self.color)?;
        let t = format!("{name}texture.");
        match self.texture {
            Texture::Uniform => {}
            Texture::Stripes { period_m, color, .. } => {
                positive_at_most(&format!("{t}period_m"), period_m, MAX_TEXTURE_SCALE_M)?;
                check_color(&format!("{t}color"), color)?;
            }
            Texture::Checker { cell_m, color } => {
                positive_at_most(&format!("{t}cell_m"), cell_m, MAX_TEXTURE_SCALE_M)?;
                check_color(&format!("{t}color"), color)?;
            }
            Texture::Noise { scale_m, amplitude } => {
                positive_at_most(&format!("{t}scale_m"), scale_m, MAX_TEXTURE_SCALE_M)?;
                finite(&format!("{t}amplitude"), amplitude)?;
                if !(0.0..=1.0).contains(&amplitude) {
                    return Err(CoreError::invalid(format!("{t}amplitude"), amplitude, "must be in [0, 1]"));
                }
            }
            Texture::LabelBand { z_min_m, z_max_m, color } => {
                finite(&format!("{t}z_min_m"), z_min_m)?;
                finite(&format!("{t}z_max_m"), z_max_m)?;
                if z_max_m <= z_min_m {
                    return Err(CoreError::invalid(
                        format!("{t}z_max_m"),
                        z_max_m,
                        format!("must be above z_min_m = {z_min_m}"),
                    ));
                }
                check_color(&format!("{t}color"), color)?;
            }
        }
        Ok(())
    }

    /// The albedo `(r, g, b)` in [0, 1] at `local_point_m`, a point in the part's own frame.
    pub fn albedo_rgb(&self, local_point_m: [f64; 3]) -> [f64; 3] {
        let p = local_point_m;
        match self.texture {
            Texture::Uniform => self.color,
            Texture::Stripes { period_m, color, axis } => {
                let phase = p[axis.index()] / period_m + unit(self.seed, 1);
                if phase - phase.floor() < 0.5 {
                    self.color
                } else {
                    color
                }
            }
            Texture::Checker { cell_m, color } => {
                let parity: i64 = (0..3).map(|i| (p[i] / cell_m + unit(self.seed, 2 + i as u64)).floor() as i64).sum();
                if parity.rem_euclid(2) == 0 {
                    self.color
                } else {
                    color
                }
            }
            Texture::Noise { scale_m, amplitude } => {
                let n = value_noise(self.seed, p.map(|v| v / scale_m));
                self.color.map(|c| (c * (1.0 + amplitude * n)).clamp(0.0, 1.0))
            }
            Texture::LabelBand { z_min_m, z_max_m, color } => {
                if (z_min_m..=z_max_m).contains(&p[2]) {
                    color
                } else {
                    self.color
                }
            }
        }
    }

    /// [`Appearance::albedo_rgb`] (the same bits) with the noise texture's lattice cached in
    /// `cell` between calls: what a renderer calls pixel after pixel on one surface.
    #[inline]
    pub(crate) fn albedo_rgb_cached(&self, local_point_m: [f64; 3], cell: &mut NoiseCell) -> [f64; 3] {
        match self.texture {
            Texture::Noise { scale_m, amplitude } => {
                let n = value_noise_cached(self.seed, local_point_m.map(|v| v / scale_m), cell);
                self.color.map(|c| (c * (1.0 + amplitude * n)).clamp(0.0, 1.0))
            }
            _ => self.albedo_rgb(local_point_m),
        }
    }

    /// True when the albedo is the same everywhere (no texture).
    pub(crate) fn is_uniform(&self) -> bool {
        matches!(self.texture, Texture::Uniform)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_colours_and_parameters_are_named() {
        let bad = Appearance { color: [0.2, 1.5, 0.0], ..Appearance::default() };
        let e = bad.validate("objects[1].").expect_err("out of range").to_string();
        assert_eq!(e, "invalid objects[1].color.g = 1.5: must be in [0, 1]");
        let bad = Appearance { texture: Texture::Checker { cell_m: -1.0, color: [0.0; 3] }, ..Appearance::default() };
        assert!(bad.validate("").expect_err("negative").to_string().contains("texture.cell_m = -1"));
        let bad = Appearance {
            texture: Texture::LabelBand { z_min_m: 0.1, z_max_m: 0.0, color: [0.0; 3] },
            ..Appearance::default()
        };
        assert!(bad.validate("").expect_err("empty band").to_string().contains("texture.z_max_m = 0"));
        let bad = Appearance { texture: Texture::Noise { scale_m: 0.1, amplitude: 2.0 }, ..Appearance::default() };
        assert!(bad.validate("").expect_err("amplitude").to_string().contains("texture.amplitude = 2"));
    }

    #[test]
    fn cached_noise_has_the_bits_of_the_uncached() {
        let a = Appearance {
            color: [0.55, 0.38, 0.22],
            texture: Texture::Noise { scale_m: 0.04, amplitude: 0.15 },
            seed: 1,
        };
        let b = Appearance { seed: 9, ..a };
        let mut cell = NoiseCell::default();
        let mut state = 0x1234_5678_u64;
        for n in 0..20_000 {
            state = mix64(state);
            let r = |s: u64| ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.9;
            // Runs of nearby points (cache hits), jumps (misses), two seeds sharing one cache.
            let p = if n % 7 == 0 {
                [r(state), r(state.rotate_left(21)), r(state.rotate_left(42))]
            } else {
                [0.01 * (n % 40) as f64 - 0.2, -0.003 * (n % 13) as f64, 0.0]
            };
            let x = if n % 3 == 0 { b } else { a };
            assert_eq!(x.albedo_rgb_cached(p, &mut cell).map(f64::to_bits), x.albedo_rgb(p).map(f64::to_bits), "{p:?}");
        }
        for x in [-2.5, -1.0, -0.5, -1e-300, -0.0, 0.0, 0.3, 1.0, 7.999999999999999, 1e16, -1e17] {
            assert_eq!(floor_fast(x).to_bits(), x.floor().to_bits(), "{x}");
        }
    }

    #[test]
    fn patterns_alternate_as_specified_and_seeds_shift_them() {
        let red = [1.0, 0.0, 0.0];
        let stripes = |seed| Appearance {
            color: [0.0; 3],
            texture: Texture::Stripes { period_m: 0.1, color: red, axis: Axis::Z },
            seed,
        };
        // Along z, half a period apart, the two colours alternate; x and y do not matter.
        let a = stripes(3);
        let (p, q) = (a.albedo_rgb([0.0, 0.0, 0.013]), a.albedo_rgb([0.0, 0.0, 0.063]));
        assert_ne!(p, q);
        assert_eq!(a.albedo_rgb([5.0, -2.0, 0.013]), p);
        assert_eq!(a.albedo_rgb([0.0, 0.0, 0.113]), p);
        // Different seeds shift the phase: some height reads differently.
        let b = stripes(4);
        assert!(
            (0..100).any(|i| a.albedo_rgb([0.0, 0.0, i as f64 * 1e-3]) != b.albedo_rgb([0.0, 0.0, i as f64 * 1e-3]))
        );
        let band = Appearance {
            color: [0.5; 3],
            texture: Texture::LabelBand { z_min_m: -0.02, z_max_m: 0.03, color: red },
            seed: 0,
        };
        assert_eq!(band.albedo_rgb([0.04, 0.0, 0.0]), red);
        assert_eq!(band.albedo_rgb([0.04, 0.0, 0.031]), [0.5; 3]);
        let noise = Appearance { color: [0.5; 3], texture: Texture::Noise { scale_m: 0.05, amplitude: 0.4 }, seed: 9 };
        let values: Vec<f64> = (0..200).map(|i| noise.albedo_rgb([i as f64 * 0.013, 0.0, 0.0])[0]).collect();
        assert!(values.iter().all(|v| (0.3 - 1e-12..=0.7 + 1e-12).contains(v)));
        assert!(values.iter().any(|&v| v < 0.45) && values.iter().any(|&v| v > 0.55), "{values:?}");
        let checker = Appearance { color: [0.0; 3], texture: Texture::Checker { cell_m: 0.1, color: red }, seed: 1 };
        let c0 = checker.albedo_rgb([0.0, 0.0, 0.0]);
        let c1 = checker.albedo_rgb([0.1, 0.0, 0.0]);
        let c2 = checker.albedo_rgb([0.1, 0.1, 0.0]);
        assert_ne!(c0, c1);
        assert_eq!(c0, c2);
    }

    #[test]
    fn json_spelling() {
        let a = Appearance {
            color: [0.1, 0.2, 0.3],
            texture: Texture::Stripes { period_m: 0.02, color: [1.0, 1.0, 1.0], axis: Axis::X },
            seed: 7,
        };
        let v = serde_json::to_value(a).expect("serialises");
        assert_eq!(v["texture"]["kind"], "stripes");
        assert_eq!(v["texture"]["axis"], "x");
        assert_eq!(serde_json::from_value::<Appearance>(v).expect("reads"), a);
        assert!(serde_json::from_str::<Texture>(r#"{"kind": "plaid"}"#).is_err());
        assert!(
            serde_json::from_str::<Texture>(r#"{"kind": "checker", "cell_m": 1, "color": [0,0,0], "x": 1}"#).is_err()
        );
    }
}
