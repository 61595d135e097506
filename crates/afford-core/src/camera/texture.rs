//! Procedural grey levels, a pure function of `terrain.texture_seed`, the class and the WORLD
//! hit point (never of the pixel or the frame), so texture is stable across frames and
//! viewpoints. Each class has its own structure in the Laws-mask sense:
//!
//! * ground: fine isotropic low-contrast value noise (2 cm and 6 cm) on a faint 1 m mottle;
//! * grass (tall and dense): each blade column has its own brightness, darkening towards the
//!   ground (self-shadowing): thin vertical blades, strong horizontal high-frequency structure;
//!   dense grass is darker, with slightly lower contrast and more blades (see `vegetation`);
//! * logs: bark stripes running along the log axis (4 cm period around the circumference),
//!   wavering slowly along it; end caps show growth rings;
//! * trees: vertical bark stripes around the trunk with a 10 cm period (lower frequency than
//!   grass blades);
//! * sky: uniform bright.
//!
//! Ground, logs and trees are shaded by a fixed sun (`SUN`), so geometry shows in grey too.

/// Grey level of the sky.
pub(crate) const SKY_GREY: f32 = 0.92;

/// Unit direction towards the sun (world).
const SUN: [f64; 3] = [0.394_191_227, 0.295_643_42, 0.870_177_134];

/// splitmix64's finaliser.
#[inline]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// `floor(x)` as an integer without a libm call (exact for |x| < 2^62; the targets' baseline
/// x86-64 has no rounding instruction).
#[inline(always)]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) > x {
        i - 1
    } else {
        i
    }
}

/// A cheap hash of a seed and two lattice coordinates (one splitmix64 round).
#[inline(always)]
pub(crate) fn hash2(seed: u64, a: i64, b: i64) -> u64 {
    mix64(seed ^ (a as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ (b as u64).wrapping_mul(0xc2b2_ae3d_27d4_eb4f))
}

/// The top 53 bits of `h` as a uniform value in `[0, 1)`.
#[inline]
pub(crate) fn unit(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[inline]
fn smooth(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

/// 2-D value noise in `[0, 1)`: smoothly interpolated lattice hashes of period `scale_m`.
#[inline(always)]
fn value_noise2(seed: u64, x: f64, y: f64, scale_m: f64) -> f64 {
    let inv = 1.0 / scale_m; // a constant at every call site
    let (fx, fy) = (x * inv, y * inv);
    let (ix, iy) = (floor_i64(fx), floor_i64(fy));
    let (tx, ty) = (smooth(fx - ix as f64), smooth(fy - iy as f64));
    let v = |a: i64, b: i64| unit(hash2(seed, a, b));
    let bottom = v(ix, iy) * (1.0 - tx) + v(ix + 1, iy) * tx;
    let top = v(ix, iy + 1) * (1.0 - tx) + v(ix + 1, iy + 1) * tx;
    bottom * (1.0 - ty) + top * ty
}

/// 1-D value noise in `[0, 1)`.
#[inline(always)]
fn value_noise1(seed: u64, x: f64, scale_m: f64) -> f64 {
    let f = x * (1.0 / scale_m);
    let i = floor_i64(f);
    let t = smooth(f - i as f64);
    unit(hash2(seed, i, -1)) * (1.0 - t) + unit(hash2(seed, i + 1, -1)) * t
}

/// Lambert shading with some ambient light.
#[inline]
fn shade(normal: [f64; 3]) -> f64 {
    let c = normal[0] * SUN[0] + normal[1] * SUN[1] + normal[2] * SUN[2];
    0.55 + 0.45 * c.max(0.0)
}

/// Sub-seeds per class so that the classes' patterns are independent.
const GROUND_SEED: u64 = 1;
const LOG_SEED: u64 = 2;
const TREE_SEED: u64 = 3;

/// Bare ground at world point `p` with surface normal `normal`.
pub(crate) fn ground_grey(seed: u64, p: [f64; 3], normal: [f64; 3]) -> f32 {
    let s = seed ^ GROUND_SEED.wrapping_mul(0x51_7cc1_b727_220a);
    let fine = value_noise2(s, p[0], p[1], 0.02) - 0.5;
    let medium = value_noise2(s.wrapping_add(1), p[0], p[1], 0.06) - 0.5;
    let mottle = value_noise2(s.wrapping_add(2), p[0], p[1], 1.0) - 0.5;
    let albedo = 0.45 + 0.10 * fine + 0.06 * medium + 0.08 * mottle;
    (albedo * shade(normal)) as f32
}

/// A grass blade of brightness hash `blade_u` in `[0, 1)`, hit `height_fraction` (0 at the
/// ground, 1 at the vegetation top) up; `dense` selects dense grass.
pub(crate) fn grass_grey(blade_u: f64, height_fraction: f64, dense: bool) -> f32 {
    let (base, contrast) = if dense { (0.46, 0.30) } else { (0.52, 0.34) };
    let depth = 0.55 + 0.45 * height_fraction.clamp(0.0, 1.0);
    ((base + contrast * (blade_u - 0.5)) * depth) as f32
}

/// A log's bark at angle `theta_rad` around its axis and `along_m` along it, or its end cap at
/// `radial_m` from the axis (`on_cap`); `log_index` decorrelates logs.
#[allow(clippy::too_many_arguments)] // the bark coordinates of one hit
pub(crate) fn log_grey(
    seed: u64,
    log_index: usize,
    radius_m: f64,
    theta_rad: f64,
    along_m: f64,
    radial_m: f64,
    on_cap: bool,
    normal: [f64; 3],
) -> f32 {
    let s = seed ^ LOG_SEED.wrapping_mul(0x51_7cc1_b727_220a) ^ mix64(log_index as u64);
    let albedo = if on_cap {
        0.55 + 0.08 * (std::f64::consts::TAU * radial_m / 0.02).sin()
    } else {
        let stripes = (std::f64::consts::TAU * radius_m / 0.04).round().max(3.0);
        let phase = 2.0 * value_noise1(s, along_m, 0.3);
        let fine = value_noise2(s.wrapping_add(1), along_m, radius_m * theta_rad, 0.01) - 0.5;
        0.38 + 0.13 * (stripes * theta_rad + phase).sin() + 0.04 * fine
    };
    (albedo * shade(normal)) as f32
}

/// A tree's bark at angle `theta_rad` around the trunk and height `z_m`; `tree_index`
/// decorrelates trees.
pub(crate) fn tree_grey(
    seed: u64,
    tree_index: usize,
    radius_m: f64,
    theta_rad: f64,
    z_m: f64,
    normal: [f64; 3],
) -> f32 {
    let s = seed ^ TREE_SEED.wrapping_mul(0x51_7cc1_b727_220a) ^ mix64(tree_index as u64);
    let stripes = (std::f64::consts::TAU * radius_m / 0.10).round().max(3.0);
    let phase = 1.5 * value_noise1(s, z_m, 0.5);
    let fine = value_noise2(s.wrapping_add(1), radius_m * theta_rad, z_m, 0.015) - 0.5;
    let albedo = 0.32 + 0.15 * (stripes * theta_rad + phase).sin() + 0.03 * fine;
    (albedo * shade(normal)) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_are_uniform_enough() {
        let mean = (0..10_000).map(|i| unit(hash2(7, i, -i))).sum::<f64>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.02);
        let n = SUN.iter().map(|v| v * v).sum::<f64>();
        assert!((n - 1.0).abs() < 1e-6);
    }

    #[test]
    fn grey_levels_stay_in_range() {
        for i in 0..1000 {
            let p = [i as f64 * 0.013, i as f64 * -0.007, 0.1];
            let g = ground_grey(3, p, [0.0, 0.0, 1.0]);
            assert!((0.0..=1.0).contains(&g));
            let g = log_grey(3, 1, 0.15, i as f64 * 0.01, p[0], 0.05, i % 7 == 0, [0.0, 1.0, 0.0]);
            assert!((0.0..=1.0).contains(&g));
            let g = tree_grey(3, 1, 0.12, i as f64 * 0.01, p[0], [1.0, 0.0, 0.0]);
            assert!((0.0..=1.0).contains(&g));
        }
    }
}
