//! Latitude and longitude bins of a normal by comparisons, without trigonometry.
//!
//! A bin is the number of inner bin edges at or below the angle, which is what
//! `min(17, floor((angle - lowest) / width))` counts. Both angles are replaced by keys that
//! increase strictly with them and cost one division, and the edges by their keys, so
//! comparing keys is comparing angles (up to the rounding of the keys, about 1e-16):
//!
//! - latitude: the key is `sin(phi) |sin(phi)| = n_z |n_z| / |n|^2` (no square root), the
//!   edges `sin(a) |sin(a)|` for `a = -90 + 10 k` degrees;
//! - longitude: the key is a pseudo-angle `q` in `[0, 4]`, increasing with `theta` over
//!   `[-pi, pi]`: with `f = n_x / (|n_x| + |n_y|)`, `q = 2 +- (1 - f)` with the sign of `n_y`
//!   (see [`longitude_key`]).
//!
//! A lookup table on `key * 2^m`, rounded, gives the bin of the keys near the key's; the table
//! is fine enough that edges are more than two entries apart, so at most one edge lies among
//! the keys of an entry, and one comparison with it finishes the job.

use std::sync::OnceLock;

use super::N_BINS;

/// Intervals per unit of the latitude key. Its edges are at least `sin^2(10 deg) = 0.030` apart,
/// more than two intervals of `1/128`.
const PHI_SCALE: f64 = 128.0;
/// Intervals per unit of the pseudo-angle. Its slope is at least 1/2 per radian, so edges 20 deg
/// apart are at least 0.17 apart, more than two intervals of `1/64`.
const THETA_SCALE: f64 = 64.0;

/// Entries of a lookup table (a power of two, more than the 257 used, so that a masked index
/// needs no bounds test).
const TABLE_LEN: usize = 1024;
/// Adding 2^52 to a number in `[0, 2^51)` leaves its nearest integer in the low mantissa bits.
const ROUNDING_MAGIC: f64 = 4_503_599_627_370_496.0;

/// One lookup-table entry: the bin of the keys the entry stands for, except that those at or
/// above `edge` are in the next bin.
#[derive(Debug, Clone, Copy)]
struct Entry {
    /// The one bin edge among the entry's keys, or `+inf` if there is none.
    edge: f64,
    /// The bin of the entry's keys below `edge`.
    bin: u32,
}

/// The edges of one angle, as keys, with the lookup table.
#[derive(Debug)]
struct Table {
    /// Entry `j` stands for the keys that round to `j` in `key * scale + offset`.
    offset: f64,
    scale: f64,
    entries: Box<[Entry; TABLE_LEN]>,
    /// Entries in use.
    #[cfg(test)]
    used: usize,
    /// `edges[b]` is the lowest key of bin `b`: `-inf`, the 17 inner edges, then `+inf`.
    #[cfg(test)]
    edges: [f64; N_BINS + 1],
}

impl Table {
    /// `inner`: the keys of the 17 inner bin edges, increasing; `lowest`, `highest`: the key
    /// range.
    fn new(inner: &[f64], lowest: f64, highest: f64, scale: f64) -> Self {
        let offset = -(lowest * scale).floor();
        let used = ((highest * scale).floor() + offset) as usize + 1;
        let mut entries = Box::new([Entry { edge: f64::INFINITY, bin: (N_BINS - 1) as u32 }; TABLE_LEN]);
        for (j, e) in entries.iter_mut().enumerate().take(used) {
            // The keys rounding to `j`, widened by a hair: edges are more than two entries
            // apart, so at most one lies among them.
            let margin = 1e-9 / scale;
            let low = (j as f64 - 0.5 - offset) / scale - margin;
            let high = (j as f64 + 0.5 - offset) / scale + margin;
            *e = Entry {
                edge: inner.iter().copied().find(|&b| b >= low && b <= high).unwrap_or(f64::INFINITY),
                bin: inner.iter().filter(|&&b| b < low).count() as u32,
            };
        }
        #[cfg(test)]
        let edges = {
            let mut edges = [f64::INFINITY; N_BINS + 1];
            edges[0] = f64::NEG_INFINITY;
            edges[1..N_BINS].copy_from_slice(inner);
            edges
        };
        Table {
            offset,
            scale,
            entries,
            #[cfg(test)]
            used,
            #[cfg(test)]
            edges,
        }
    }

    /// The bin of `key`, in `0..18`; any input is safe, keys within the range are exact.
    #[inline(always)]
    fn bin(&self, key: f64) -> usize {
        // Adding the magic number rounds `key * scale + offset` once, to the nearest integer
        // (`key * scale` is exact: the scale is a power of two), and leaves it in the low bits.
        // NaN reads entry 0.
        let j = ((key * self.scale + (self.offset + ROUNDING_MAGIC)).to_bits() as usize) & (TABLE_LEN - 1);
        let e = &self.entries[j];
        (e.bin + u32::from(key >= e.edge)) as usize
    }
}

/// The two tables; built once per process.
#[derive(Debug)]
pub(crate) struct AngleBins {
    phi: Table,
    theta: Table,
}

/// The latitude key of a normal with vertical component `nz` and squared norm `norm2`:
/// `sin(phi) |sin(phi)|`.
#[cfg(test)]
#[inline(always)]
pub(crate) fn latitude_key(nz: f64, norm2: f64) -> f64 {
    nz * nz.abs() / norm2
}

/// The longitude key of a normal with horizontal components `(x, y)`: a pseudo-angle in
/// `[0, 4]` increasing with `atan2(y, x)` over `[-pi, pi]`.
///
/// With `f = x / (|x| + |y|)`, the key is `2 + (1 - f)` where `y` has its sign bit clear
/// (`theta` in `[0, pi]`) and `2 - (1 - f)` where it is set (`theta` in `[-pi, 0]`): the sign
/// bit sends `y = +0, x < 0` to `+pi` and `y = -0, x < 0` to `-pi` as `atan2` does. For
/// `x = y = 0`, `f` is taken as `+-1` by the sign of `x`, which gives `atan2`'s `+-0` and
/// `+-pi` too.
#[inline(always)]
pub(crate) fn longitude_key(x: f64, y: f64) -> f64 {
    let denominator = x.abs() + y.abs();
    let f = if denominator > 0.0 { x / denominator } else { 1.0_f64.copysign(x) };
    2.0 + (1.0 - f).copysign(y)
}

/// Both keys of `L` normals `n` (`[x, y, z]`, `L` lanes each) with squared norms `n2`:
/// exactly `latitude_key` and [`longitude_key`] lane by lane, written so that the lanes can
/// share packed instructions.
#[inline(always)]
pub(crate) fn angle_keys<const L: usize>(n: [[f64; L]; 3], n2: [f64; L]) -> ([f64; L], [f64; L]) {
    let [x, y, z] = n;
    let denominator: [f64; L] = std::array::from_fn(|i| x[i].abs() + y[i].abs());
    let latitude = std::array::from_fn(|i| z[i] * z[i].abs() / n2[i]);
    let f: [f64; L] = std::array::from_fn(|i| x[i] / denominator[i]);
    let f: [f64; L] = std::array::from_fn(|i| if denominator[i] > 0.0 { f[i] } else { 1.0_f64.copysign(x[i]) });
    (latitude, std::array::from_fn(|i| 2.0 + (1.0 - f[i]).copysign(y[i])))
}

impl AngleBins {
    /// The shared tables.
    pub(crate) fn get() -> &'static AngleBins {
        static BINS: OnceLock<AngleBins> = OnceLock::new();
        BINS.get_or_init(|| {
            let phi: Vec<f64> = (1..N_BINS)
                .map(|k| {
                    let s = (10.0 * k as f64 - 90.0).to_radians().sin();
                    s * s.abs()
                })
                .collect();
            let theta: Vec<f64> = (1..N_BINS)
                .map(|k| {
                    let (s, c) = (20.0 * k as f64 - 180.0).to_radians().sin_cos();
                    longitude_key(c, s)
                })
                .collect();
            AngleBins { phi: Table::new(&phi, -1.0, 1.0, PHI_SCALE), theta: Table::new(&theta, 0.0, 4.0, THETA_SCALE) }
        })
    }

    /// The latitude bin of a [`latitude_key`], in `0..18`.
    #[inline(always)]
    pub(crate) fn phi_bin(&self, key: f64) -> usize {
        self.phi.bin(key)
    }

    /// The longitude bin of a [`longitude_key`], in `0..18`.
    #[inline(always)]
    pub(crate) fn theta_bin(&self, key: f64) -> usize {
        self.theta.bin(key)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::PI;

    /// The definition's bin of an angle and whether the angle is within `margin` of an edge
    /// between two bins (the clamped ends of the latitude are not edges; +-pi is).
    fn definition_bin(angle: f64, lowest: f64, width: f64, periodic: bool) -> (usize, bool) {
        let x = (angle - lowest) / width;
        let nearest = x.round();
        let is_edge = periodic || (nearest > 0.0 && nearest < N_BINS as f64);
        let near = is_edge && (x - nearest).abs() * width < 1e-6;
        ((x.floor().max(0.0) as usize).min(N_BINS - 1), near)
    }

    fn check(bins: &AngleBins, n: [f64; 3]) -> usize {
        let norm2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        let sin_phi = n[2] / norm2.sqrt();
        let (phi, phi_near) = definition_bin(sin_phi.asin(), -PI / 2.0, PI / 18.0, false);
        let (theta, theta_near) = definition_bin(n[1].atan2(n[0]), -PI, PI / 9.0, true);
        let mut skipped = 0;
        if phi_near {
            skipped += 1;
        } else {
            assert_eq!(bins.phi_bin(latitude_key(n[2], norm2)), phi, "phi of {n:?}");
        }
        if theta_near {
            skipped += 1;
        } else {
            assert_eq!(bins.theta_bin(longitude_key(n[0], n[1])), theta, "theta of {n:?}");
        }
        skipped
    }

    #[test]
    fn edges_are_more_than_two_intervals_apart() {
        let bins = AngleBins::get();
        for table in [&bins.phi, &bins.theta] {
            for pair in table.edges[1..N_BINS].windows(2) {
                assert!((pair[1] - pair[0]) * table.scale > 2.0, "edges {pair:?}");
            }
        }
        assert_eq!((bins.phi.used, bins.theta.used), (257, 257));
    }

    #[test]
    fn comparisons_equal_asin_and_atan2_away_from_edges() {
        let bins = AngleBins::get();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut skipped = 0;
        for i in 0..1_000_000 {
            let mut n = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            // Also near the axes and the poles, and at every scale.
            if i % 4 == 1 {
                n[rng.random_range(0..3)] *= 1e-4;
            } else if i % 4 == 2 {
                n[0] *= 1e-9;
                n[1] *= 1e-9;
            }
            let scale = 10f64.powi(rng.random_range(-6..6));
            skipped += check(bins, n.map(|v| v * scale));
        }
        assert!(skipped < 5_000, "{skipped} of 2,000,000 angles skipped as near an edge");
        // Exactly on the boundary directions, a hair either side.
        for k in 0..=N_BINS {
            for eps in [-1e-5, 1e-5] {
                let t = (20.0 * k as f64 - 180.0).to_radians() + eps;
                let p = (10.0 * k as f64 - 90.0).to_radians() + eps;
                check(bins, [t.cos(), t.sin(), 0.3]);
                check(bins, [p.cos(), 0.0, p.sin()]);
            }
        }
    }

    #[test]
    fn fused_keys_equal_the_separate_ones() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..100_000 {
            let n: [f64; 3] = [0, 1, 2].map(|_| rng.random_range(-1.0..1.0));
            let n2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
            let (latitude, longitude) = angle_keys(n.map(|v| [v]), [n2]);
            assert_eq!(latitude[0].to_bits(), latitude_key(n[2], n2).to_bits());
            assert_eq!(longitude[0].to_bits(), longitude_key(n[0], n[1]).to_bits());
            let (pair_latitude, pair_longitude) = angle_keys(n.map(|v| [1.0, v]), [1.0, n2]);
            assert_eq!(
                (pair_latitude[1].to_bits(), pair_longitude[1].to_bits()),
                (latitude[0].to_bits(), longitude[0].to_bits())
            );
        }
        for (x, y) in [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)] {
            assert_eq!(angle_keys([[x], [y], [1.0]], [1.0]).1[0], longitude_key(x, y));
        }
    }

    #[test]
    fn axes_and_signed_zeros_follow_atan2() {
        let bins = AngleBins::get();
        // (nx, ny) -> theta bin: atan2 gives +pi, -pi, +-0, +-pi/2.
        for (nx, ny, bin) in [
            (-1.0, 0.0, 17),
            (-1.0, -0.0, 0),
            (1.0, 0.0, 9),
            (1.0, -0.0, 9),
            (0.0, 1.0, 13),
            (0.0, -1.0, 4),
            (0.0, 0.0, 9),
            (0.0, -0.0, 9),
            (-0.0, 0.0, 17),
            (-0.0, -0.0, 0),
        ] {
            assert_eq!(bins.theta_bin(longitude_key(nx, ny)), bin, "theta of ({nx}, {ny})");
            let theta: f64 = f64::atan2(ny, nx);
            let expected = (((theta + PI) / (PI / 9.0)).floor() as usize).min(17);
            // theta = 0 is an edge where the formula's own rounding decides.
            if theta != 0.0 {
                assert_eq!(expected, bin, "definition of ({nx}, {ny})");
            }
        }
        assert_eq!(bins.phi_bin(latitude_key(1.0, 1.0)), 17);
        assert_eq!(bins.phi_bin(latitude_key(1.0, 1.0 - 1e-15)), 17);
        assert_eq!(bins.phi_bin(latitude_key(-1.0, 1.0)), 0);
        assert_eq!(bins.phi_bin(latitude_key(-1.0, 1.0 - 1e-15)), 0);
        assert_eq!(bins.phi_bin(latitude_key(0.0, 1.0)), 9);
        assert_eq!(bins.phi_bin(latitude_key(-1e-100, 1.0)), 8);
        // Anything else is safe, in range.
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300] {
            assert!(bins.phi_bin(v) < N_BINS && bins.theta_bin(v) < N_BINS);
            assert!(bins.theta_bin(longitude_key(v, 1.0)) < N_BINS);
        }
    }
}
