//! [`KinectEffects`]: the Kinect's depth-sensor errors, each with its source, each switchable.

use crate::error::CoreError;

/// The depth-noise model: how the standard deviation of a depth reading grows with depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DepthNoise {
    /// No noise.
    Off,
    /// Khoshelham & Elberink 2012 ("Accuracy and resolution of Kinect depth data for indoor
    /// mapping applications", Sensors 12(2), 1437-1454): the random error grows with the square
    /// of the depth, `sigma_z = coefficient_per_m z^2` (z in m); their fit gives 1.425e-3 / m,
    /// about 1.4 mm at 1 m and 3.6 cm at 5 m.
    Khoshelham {
        /// `sigma_z / z^2` (1/m).
        coefficient_per_m: f64,
    },
    /// Nguyen, Izadi & Lovell 2012 ("Modeling Kinect sensor noise for improved 3D reconstruction
    /// and tracking", 3DIMPVT), axial model: `sigma_z = 0.0012 + 0.0019 (z - 0.4)^2` m for
    /// surface angles theta (between the surface normal and the ray) up to 60 deg, plus
    /// `0.0001 / sqrt(z) theta^2 / (pi/2 - theta)^2` beyond; theta is capped at 85 deg, past
    /// which their fit does not reach. (Their lateral model is not simulated.)
    Nguyen,
}

/// The Kinect's depth errors. [`KinectEffects::default`] turns every one on;
/// [`KinectEffects::off`] turns every one off (exact depth wherever a ray hits).
///
/// Order per pixel: the exact depth `z` (along the optical axis) gets Gaussian noise
/// ([`DepthNoise`]), is quantised in disparity, then is dropped outside
/// `[min_depth_m, max_depth_m]`, at depth edges and on black surfaces. Dropped pixels are NaN
/// in `depth` and false in `valid`; colour is never affected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinectEffects {
    /// Nearest reported depth (m): the Kinect's blind zone, 0.45 m in seed 002 (the robot
    /// drives into it when it approaches an object). 0 turns it off.
    pub min_depth_m: f64,
    /// Farthest reported depth (m); 5 m, the end of the range Khoshelham & Elberink 2012
    /// calibrated (errors reach 4 cm there). Infinity turns it off.
    pub max_depth_m: f64,
    /// The depth-noise model.
    pub depth_noise: DepthNoise,
    /// Disparity quantisation step (pixels): the Kinect measures disparity in 1/8 pixel steps
    /// with a 7.5 cm projector-camera baseline (Konolige & Mihelich, "Technical description of
    /// Kinect calibration", ROS wiki, 2011), so depth `z` reads as `f b / d_q` with
    /// `d = f b / z` rounded to a multiple of the step (`f` = the depth camera's `fx`): steps of
    /// 3 mm at 1 m, 8 cm at 5 m. 0 turns it off.
    pub disparity_step_px: f64,
    /// Projector-camera baseline `b` (m) of the quantisation.
    pub baseline_m: f64,
    /// A pixel is a depth edge when a 4-neighbour's exact depth differs from its own by more
    /// than this fraction of the nearer one, or the neighbour sees nothing: the projector's
    /// shadow and the correlation window of the Kinect's matcher leave holes along depth
    /// discontinuities (Khoshelham & Elberink 2012, section 2; Andersen et al. 2012, "Kinect depth
    /// sensor evaluation for computer vision applications", Aarhus University tech. report).
    pub edge_jump_fraction: f64,
    /// Probability that a depth-edge pixel is dropped, in [0, 1]; 0 turns edge dropouts off.
    pub edge_dropout: f64,
    /// Surfaces whose albedo luminance (Rec. 709 weights) is below this read as black
    /// (seed 002, end of section 3.2.3: black objects "cannot be captured in the depth
    /// dimension"; the projector's infrared pattern is absorbed).
    pub black_albedo: f64,
    /// Probability that a black pixel is dropped, in [0, 1]; 0 turns black dropouts off.
    pub black_dropout: f64,
}

impl Default for KinectEffects {
    fn default() -> Self {
        KinectEffects {
            min_depth_m: 0.45,
            max_depth_m: 5.0,
            depth_noise: DepthNoise::Khoshelham { coefficient_per_m: 1.425e-3 },
            disparity_step_px: 0.125,
            baseline_m: 0.075,
            edge_jump_fraction: 0.04,
            edge_dropout: 0.5,
            black_albedo: 0.1,
            black_dropout: 0.95,
        }
    }
}

fn probability(name: &str, v: f64) -> Result<(), CoreError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(CoreError::invalid(name, v, "must be a probability in [0, 1]"))
    }
}

impl KinectEffects {
    /// Every effect off: exact depth wherever a ray hits, no range limits, no dropouts.
    pub fn off() -> Self {
        KinectEffects {
            min_depth_m: 0.0,
            max_depth_m: f64::INFINITY,
            depth_noise: DepthNoise::Off,
            disparity_step_px: 0.0,
            edge_dropout: 0.0,
            black_dropout: 0.0,
            ..KinectEffects::default()
        }
    }

    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        if !(self.min_depth_m.is_finite() && self.min_depth_m >= 0.0) {
            return Err(CoreError::invalid("min_depth_m", self.min_depth_m, "must be finite and >= 0"));
        }
        if self.max_depth_m.is_nan() || self.max_depth_m <= self.min_depth_m {
            return Err(CoreError::invalid("max_depth_m", self.max_depth_m, "must be greater than min_depth_m"));
        }
        if let DepthNoise::Khoshelham { coefficient_per_m } = self.depth_noise {
            if !(coefficient_per_m.is_finite() && (0.0..=1.0).contains(&coefficient_per_m)) {
                return Err(CoreError::invalid("depth_noise_per_m", coefficient_per_m, "must be in [0, 1] (1/m)"));
            }
        }
        if !(self.disparity_step_px.is_finite() && (0.0..=10.0).contains(&self.disparity_step_px)) {
            return Err(CoreError::invalid("disparity_step_px", self.disparity_step_px, "must be in [0, 10] pixels"));
        }
        if !(self.baseline_m.is_finite() && self.baseline_m > 0.0 && self.baseline_m <= 10.0) {
            return Err(CoreError::invalid("baseline_m", self.baseline_m, "must be in (0, 10] m"));
        }
        if !(self.edge_jump_fraction.is_finite() && self.edge_jump_fraction > 0.0) {
            return Err(CoreError::invalid("edge_jump_fraction", self.edge_jump_fraction, "must be finite and > 0"));
        }
        probability("edge_dropout", self.edge_dropout)?;
        if !(self.black_albedo.is_finite() && (0.0..=1.0).contains(&self.black_albedo)) {
            return Err(CoreError::invalid("black_albedo", self.black_albedo, "must be in [0, 1]"));
        }
        probability("black_dropout", self.black_dropout)?;
        Ok(())
    }

    /// Standard deviation (m) of a depth reading at exact depth `z_m` on a surface seen at
    /// `theta_rad` from its normal.
    pub fn depth_sigma_m(&self, z_m: f64, theta_rad: f64) -> f64 {
        match self.depth_noise {
            DepthNoise::Off => 0.0,
            DepthNoise::Khoshelham { coefficient_per_m } => coefficient_per_m * z_m * z_m,
            DepthNoise::Nguyen => {
                let base = 0.0012 + 0.0019 * (z_m - 0.4) * (z_m - 0.4);
                let theta = theta_rad.clamp(0.0, 85.0_f64.to_radians());
                if theta > 60.0_f64.to_radians() {
                    let g = std::f64::consts::FRAC_PI_2 - theta;
                    base + 0.0001 / z_m.max(1e-3).sqrt() * theta * theta / (g * g)
                } else {
                    base
                }
            }
        }
    }

    /// `z_m` after disparity quantisation with focal length `fx` (pixels): unchanged when the
    /// step is 0; infinite when the disparity rounds to 0.
    pub fn quantise_m(&self, z_m: f64, fx: f64) -> f64 {
        if self.disparity_step_px <= 0.0 || z_m <= 0.0 {
            return z_m;
        }
        let fb = fx * self.baseline_m;
        let steps = round_fast(fb / z_m / self.disparity_step_px);
        fb / (steps * self.disparity_step_px)
    }

    /// [`KinectEffects::quantise_m`] for focal length `fx`, ready for a frame's pixels.
    pub(crate) fn quantiser(&self, fx: f64) -> Quantiser {
        let step = self.disparity_step_px;
        let off = step <= 0.0;
        let fb = fx * self.baseline_m;
        // A power of two divides exactly as its reciprocal multiplies (0.125, the default).
        let inv_step = (step.is_normal() && step.to_bits() & ((1u64 << 52) - 1) == 0).then(|| 1.0 / step);
        let table = if off { Vec::new() } else { (0..QUANTISER_TABLE).map(|s| fb / (s as f64 * step)).collect() };
        let mut q = Quantiser { off, fb, step, inv_step, table, buckets: None };
        if !off {
            q.buckets = Some(Buckets::cached(&q));
        }
        q
    }

    /// True when the depth-noise model needs each pixel's surface angle.
    pub(crate) fn needs_normals(&self) -> bool {
        matches!(self.depth_noise, DepthNoise::Nguyen)
    }
}

/// Disparity step counts whose quantised depth a [`Quantiser`] keeps in a table (the default
/// Kinect needs about 700 for its 0.45-5 m range).
const QUANTISER_TABLE: usize = 4096;

/// [`KinectEffects::quantise_m`] at one focal length with the same bits and no division for
/// depths in [`Buckets`]' range (one division elsewhere instead of three: a power-of-two step
/// multiplies by its exact reciprocal, and the depth of each whole number of steps below
/// [`QUANTISER_TABLE`] is computed once).
pub(crate) struct Quantiser {
    off: bool,
    fb: f64,
    step: f64,
    inv_step: Option<f64>,
    /// `fb / (s step)` for `s = 0, 1, ...`: the same expression as `quantise_m`'s.
    table: Vec<f64>,
    /// The division-free look-up (`None` when quantisation is off).
    buckets: Option<std::sync::Arc<Buckets>>,
}

impl Quantiser {
    /// The whole number of disparity steps `z_m` reads as (`z_m > 0`): the expression of
    /// [`KinectEffects::quantise_m`], non-increasing in `z_m` (a correctly rounded division
    /// and multiplication, then rounding, are each monotone).
    #[inline]
    fn steps(&self, z_m: f64) -> f64 {
        let d = self.fb / z_m;
        round_fast(match self.inv_step {
            Some(inv) => d * inv,
            None => d / self.step,
        })
    }

    /// The depth of `steps` whole steps.
    #[inline]
    fn depth_of_steps(&self, steps: f64) -> f64 {
        if steps >= 0.0 && steps < self.table.len() as f64 {
            self.table[steps as usize]
        } else {
            self.fb / (steps * self.step)
        }
    }

    /// `z_m` after disparity quantisation (see [`KinectEffects::quantise_m`]), by the
    /// division: what [`Quantiser::quantise_m`] was before its look-up, kept as its twin.
    #[inline]
    pub(crate) fn quantise_m_previous(&self, z_m: f64) -> f64 {
        if self.off || z_m <= 0.0 {
            return z_m;
        }
        self.depth_of_steps(self.steps(z_m))
    }

    /// `z_m` after disparity quantisation (see [`KinectEffects::quantise_m`]), the bits of
    /// [`Quantiser::quantise_m_previous`]: a depth inside [`Buckets`]' range reads its bucket
    /// (one comparison with the bucket's one step boundary), any other by the division.
    #[inline]
    pub(crate) fn quantise_m(&self, z_m: f64) -> f64 {
        if let Some(b) = &self.buckets {
            // Positive doubles order as their bits; negatives, NaN and infinities fall outside.
            let offset = z_m.to_bits().wrapping_sub(b.lo_bits);
            if offset < b.span_bits {
                let e = &b.entries[(offset >> BUCKET_SHIFT) as usize];
                let r = if z_m >= e.boundary_m { e.far_m } else { e.near_m };
                if !r.is_nan() {
                    return r;
                }
            }
        }
        self.quantise_m_previous(z_m)
    }
}

/// Mantissa bits that pick a depth's bucket: 2^11 buckets per octave, 0.12 mm wide at 0.25 m,
/// where a disparity step is 0.2 mm (every bucket holds at most one step boundary; one that
/// holds more is marked and divides).
const BUCKET_MANTISSA_BITS: u32 = 11;
const BUCKET_SHIFT: u32 = 52 - BUCKET_MANTISSA_BITS;
/// The depths the buckets cover (m): [0.25, 8), past the default 0.45-5 m range either side.
const BUCKET_LO_M: f64 = 0.25;
const BUCKET_HI_M: f64 = 8.0;

/// One bucket: every depth below `boundary_m` reads `near_m`, every other `far_m` (NaN both
/// when the bucket holds more than one step boundary: such a depth divides).
#[derive(Debug, Clone, Copy)]
struct Bucket {
    boundary_m: f64,
    near_m: f64,
    far_m: f64,
}

/// The quantised depth of every depth in [[`BUCKET_LO_M`], [`BUCKET_HI_M`]), by buckets of
/// the depth's bits: the exponent and top [`BUCKET_MANTISSA_BITS`] of the mantissa index a
/// bucket, and each bucket's one step boundary (found with the quantiser's own arithmetic)
/// splits it. Every value is [`Quantiser::quantise_m_previous`] of a depth in the bucket, so a
/// look-up has its bits.
#[derive(Debug)]
pub(crate) struct Buckets {
    lo_bits: u64,
    span_bits: u64,
    entries: Vec<Bucket>,
}

/// The last quantisers' buckets, by `(fb, step)` bits: a camera renders frame after frame with
/// the same ones, and building them costs ~30k divisions.
static BUCKET_CACHE: std::sync::Mutex<Vec<CachedBuckets>> = std::sync::Mutex::new(Vec::new());

/// A cache entry: `(fb, step)` bits and their buckets.
type CachedBuckets = ((u64, u64), std::sync::Arc<Buckets>);

impl Buckets {
    /// The buckets of `q` from the cache, built on a miss.
    fn cached(q: &Quantiser) -> std::sync::Arc<Buckets> {
        let key = (q.fb.to_bits(), q.step.to_bits());
        if let Ok(cache) = BUCKET_CACHE.lock() {
            if let Some((_, b)) = cache.iter().find(|(k, _)| *k == key) {
                return b.clone();
            }
        }
        let built = std::sync::Arc::new(Buckets::new(q));
        if let Ok(mut cache) = BUCKET_CACHE.lock() {
            if cache.len() >= 8 {
                cache.remove(0);
            }
            cache.push((key, built.clone()));
        }
        built
    }

    fn new(q: &Quantiser) -> Buckets {
        let (lo_bits, hi_bits) = (BUCKET_LO_M.to_bits(), BUCKET_HI_M.to_bits());
        let n = ((hi_bits - lo_bits) >> BUCKET_SHIFT) as usize;
        let entries = (0..n as u64)
            .map(|i| {
                let first = lo_bits + (i << BUCKET_SHIFT);
                let last = first + (1u64 << BUCKET_SHIFT) - 1;
                let (z_first, z_last) = (f64::from_bits(first), f64::from_bits(last));
                let (k_near, k_far) = (q.steps(z_first), q.steps(z_last));
                let near_m = q.depth_of_steps(k_near);
                if k_near == k_far {
                    return Bucket { boundary_m: f64::INFINITY, near_m, far_m: near_m };
                }
                // Steps never grow with depth; one boundary means the far end is one step less.
                if k_near - k_far != 1.0 {
                    return Bucket { boundary_m: f64::NAN, near_m: f64::NAN, far_m: f64::NAN };
                }
                // The first depth (by bits) that reads k_far: bisection over the bucket's bits.
                let (mut lo, mut hi) = (first, last); // steps(lo) = k_near, steps(hi) = k_far
                while hi - lo > 1 {
                    let mid = lo + (hi - lo) / 2;
                    if q.steps(f64::from_bits(mid)) == k_near {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                Bucket { boundary_m: f64::from_bits(hi), near_m, far_m: q.depth_of_steps(k_far) }
            })
            .collect();
        Buckets { lo_bits, span_bits: hi_bits - lo_bits, entries }
    }
}

/// `x.round()` (half away from zero) without the libm call the baseline x86-64 target makes
/// for it: the same value for every `x` (below 2^52 the truncation and `x - t` are exact).
#[inline(always)]
pub(crate) fn round_fast(x: f64) -> f64 {
    if x.abs() < 4.0e15 {
        let t = x as i64 as f64;
        let r = x - t;
        // Branch-free: the fraction is a coin flip for a varying input.
        let y = t + f64::from(i8::from(r >= 0.5) - i8::from(r <= -0.5));
        y.copysign(x) // -0.3 rounds to -0.0
    } else {
        x.round()
    }
}

/// `x.round() as u8` for the colour bytes, branch-free: the same byte for every `x` (NaN and
/// negatives 0, above 255 saturated, as the cast saturates).
#[inline(always)]
pub(crate) fn round_byte(x: f64) -> u8 {
    let t = x as u32; // truncates; NaN and negatives give 0
    let up = u32::from(x - f64::from(t) >= 0.5);
    t.saturating_add(up).min(255) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantisation_steps_match_the_disparity_arithmetic() {
        let e = KinectEffects::default();
        let fx = 521.1204;
        // At 1 m the disparity is f b = 39.08 px; neighbouring 1/8 px steps are 3.2 mm apart.
        let z1 = e.quantise_m(1.0, fx);
        let fb = fx * 0.075;
        let d = (fb / 1.0 * 8.0).round() / 8.0;
        assert!((z1 - fb / d).abs() < 1e-12);
        assert!((z1 - 1.0).abs() <= 0.5 * 1.0 / fb * 0.125 * 1.0 + 1e-9);
        let step = fb / (d - 0.125) - fb / d;
        assert!((step - 0.0032).abs() < 1e-4, "{step}");
        assert_eq!(KinectEffects::off().quantise_m(1.234, fx), 1.234);
    }

    #[test]
    fn the_quantiser_has_the_bits_of_quantise_m() {
        let fx = 521.1204;
        let mut zs = vec![0.0, -0.1, 1e-9, 1e-3, 0.01, 0.45, 1.0, 5.0, 50.0, 1e6, f64::INFINITY, f64::NAN];
        let mut x = 0.377_f64;
        for _ in 0..50_000 {
            x = (x * 3.9 + 0.13).fract();
            zs.push(0.3 + 6.0 * x);
            zs.push(0.004 + 0.05 * x); // beyond the table's step counts
        }
        for step in [0.125, 0.1, 0.25, 1.0, 0.0] {
            let e = KinectEffects { disparity_step_px: step, ..KinectEffects::default() };
            let q = e.quantiser(fx);
            for &z in &zs {
                let (a, b) = (q.quantise_m(z), e.quantise_m(z, fx));
                assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "step {step}, z {z}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn the_bucket_look_up_has_the_bits_of_quantise_m_at_every_step_boundary() {
        // Every bucket's ends and its boundary +- 2 ulps, for steps with one and with several
        // boundaries per bucket (0.001: the look-up is bypassed) and two focal lengths.
        for (fx, step) in [(521.1204, 0.125), (521.1204, 0.1), (990.2451, 0.125), (521.1204, 0.001), (60.0, 2.0)] {
            let e = KinectEffects { disparity_step_px: step, ..KinectEffects::default() };
            let q = e.quantiser(fx);
            let b = q.buckets.as_ref().expect("quantisation is on");
            let mut fast = 0;
            let divides = b.entries.iter().filter(|e| e.near_m.is_nan()).count();
            for (i, entry) in b.entries.iter().enumerate() {
                let first = b.lo_bits + ((i as u64) << BUCKET_SHIFT);
                let mut bits =
                    vec![first, first + 1, first + (1 << BUCKET_SHIFT) - 1, first + (1 << (BUCKET_SHIFT - 1))];
                if entry.boundary_m.is_finite() {
                    let at = entry.boundary_m.to_bits();
                    bits.extend([at - 2, at - 1, at, at + 1, at + 2]);
                    fast += 1;
                }
                for z in bits.into_iter().map(f64::from_bits) {
                    let (a, r) = (q.quantise_m(z), e.quantise_m(z, fx));
                    assert_eq!(a.to_bits(), r.to_bits(), "fx {fx}, step {step}, z {z}: {a} vs {r}");
                }
            }
            // The Kinect's buckets are all finer than a step (none divides); a tiny step's are not,
            // nor the HD camera's focal length's nearest ones.
            assert!(fast > 0 || step < 0.1, "fx {fx}, step {step}: no boundaries");
            assert_eq!(divides == 0, fx < 600.0 && step >= 0.1, "fx {fx}, step {step}: {divides} buckets divide");
        }
    }

    #[test]
    fn fast_rounding_is_rounding() {
        let mut cases = vec![0.0, -0.0, 0.5, -0.5, 1.5, 2.5, -2.5, 0.49999999999999994, -0.49999999999999994];
        cases.extend([254.5, 254.49999999999997, 3.9e15 + 0.5, 4.5e15, 1e300, f64::INFINITY, f64::NEG_INFINITY]);
        let mut x = 0.123_f64;
        for _ in 0..100_000 {
            x = (x * 3.7 + 0.31).fract();
            cases.push((x - 0.5) * 600.0);
            cases.push(x * 255.0);
        }
        for c in cases {
            assert_eq!(round_fast(c).to_bits(), c.round().to_bits(), "{c}");
        }
        assert!(round_fast(f64::NAN).is_nan());
        let mut bytes = vec![f64::NAN, -1.0, -0.4, 254.5, 254.49999999999997, 255.0, 255.4, 256.0, 1e10];
        bytes.extend((0..200_000).map(|i| i as f64 * (255.0 / 200_000.0)));
        for b in bytes {
            assert_eq!(round_byte(b), b.round() as u8, "{b}");
        }
    }

    #[test]
    fn noise_models_grow_as_published() {
        let k = KinectEffects::default();
        assert!((k.depth_sigma_m(5.0, 0.0) - 0.035625).abs() < 1e-12);
        let n = KinectEffects { depth_noise: DepthNoise::Nguyen, ..k };
        assert!((n.depth_sigma_m(1.4, 0.3) - (0.0012 + 0.0019)).abs() < 1e-12);
        assert!(n.depth_sigma_m(1.4, 1.3) > n.depth_sigma_m(1.4, 0.3));
        assert!(KinectEffects::off().validate().is_ok() && k.validate().is_ok());
        let bad = KinectEffects { edge_dropout: 1.5, ..k };
        assert!(bad.validate().expect_err("bad").to_string().contains("edge_dropout"));
    }
}
