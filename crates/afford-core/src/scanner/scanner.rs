use super::fast::{scan_fast, FastTables, ImageOut};
use super::geometry::LocalPrimitive;
use super::noise::add_range_noise;
use super::range_image::{sensor_origin_m, OBJECT_INDEX_UNSCANNED};
use super::reference::scan_reference;
use super::{CellSelection, PixelRect, RangeImage, RobotPose, ScannerConfig};
use crate::error::{finite, CoreError};
use crate::scene::Scene;
use rayon::prelude::*;

/// Which ray caster computes the image; both give the same ranges within 1e-4 m.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScanPath {
    /// Analytic intersection over each primitive's angular footprint (the default).
    #[default]
    Fast,
    /// One parry ray per pixel through a BVH.
    Reference,
}

/// Per-scan options.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScanOptions {
    /// The ray caster.
    pub path: ScanPath,
    /// Cast only these traversability-grid cells (`None`: the whole image).
    pub cells: Option<CellSelection>,
    /// Standard deviation of Gaussian range noise on hit pixels (m); 0 for none.
    pub noise_std_m: f64,
    /// Seed of the noise.
    pub noise_seed: u64,
}

/// A configured scanner with its per-pixel tables precomputed; cheap to share across threads.
#[derive(Debug, Clone)]
pub struct Scanner {
    config: ScannerConfig,
    tables: FastTables,
}

impl Scanner {
    /// Validates `config` and precomputes the ray tables.
    pub fn new(config: ScannerConfig) -> Result<Self, CoreError> {
        config.validate()?;
        Ok(Scanner { tables: FastTables::new(&config), config })
    }

    /// The configuration.
    pub fn config(&self) -> &ScannerConfig {
        &self.config
    }

    /// Scans `scene` from a robot at `pose`.
    ///
    /// # Errors
    /// A bad pose, noise level or cell selection.
    pub fn scan(&self, scene: &Scene, pose: RobotPose, options: &ScanOptions) -> Result<RangeImage, CoreError> {
        let mut image = RangeImage {
            config: self.config,
            robot_pose: pose,
            ranges: Vec::new(),
            hit: Vec::new(),
            object_index: Vec::new(),
            scanned: Vec::new(),
        };
        self.scan_into(scene, pose, options, &mut image)?;
        Ok(image)
    }

    /// [`Scanner::scan`] into an existing image, reusing its buffers: for loops that scan
    /// again and again. A fresh 720 x 720 image is 5.2 MB that the OS maps and zeroes on first
    /// touch, which costs about as much as the scan itself; reused buffers skip that.
    ///
    /// # Errors
    /// As [`Scanner::scan`]; on error `image` is left unchanged.
    pub fn scan_into(
        &self,
        scene: &Scene,
        pose: RobotPose,
        options: &ScanOptions,
        image: &mut RangeImage,
    ) -> Result<(), CoreError> {
        pose.validate()?;
        finite("noise_std_m", options.noise_std_m)?;
        if options.noise_std_m < 0.0 {
            return Err(CoreError::invalid("noise_std_m", options.noise_std_m, "must be >= 0"));
        }
        let (h, w) = (self.config.height, self.config.width);
        let rects = match &options.cells {
            None => vec![PixelRect { row0: 0, row1: h, col0: 0, col1: w }],
            Some(cells) => cells.pixel_rects(h, w)?,
        };
        let origin = sensor_origin_m(&self.config, &pose);
        let max_range = self.config.max_range_m;
        let RangeImage { ranges, hit, object_index, scanned, .. } = image;
        // A full scan writes every pixel; a restricted one starts from the unscanned reading.
        hit.resize(h * w, false);
        scanned.resize(h * w, false);
        ranges.resize(h * w, f32::NAN);
        object_index.resize(h * w, OBJECT_INDEX_UNSCANNED);
        if options.cells.is_some() {
            ranges.fill(f32::NAN);
            hit.fill(false);
            object_index.fill(OBJECT_INDEX_UNSCANNED);
            scanned.fill(false);
        }
        let out = ImageOut { ranges, hit, object_index, scanned };
        match options.path {
            ScanPath::Fast => {
                let primitives: Vec<_> =
                    scene.objects().iter().map(|o| LocalPrimitive::new(o, origin, pose.yaw)).collect();
                scan_fast(&self.config, &self.tables, &primitives, &rects, out);
            }
            ScanPath::Reference => scan_reference(&self.config, scene, &pose, origin, &rects, out),
        }
        if options.noise_std_m > 0.0 {
            add_range_noise(ranges, hit, w, options.noise_std_m, options.noise_seed, max_range);
        }
        image.config = self.config;
        image.robot_pose = pose;
        Ok(())
    }

    /// Scans `scene` from every pose in `poses`, in parallel; results come back in order and
    /// are identical to calling [`Scanner::scan`] on each pose.
    pub fn scan_batch(
        &self,
        scene: &Scene,
        poses: &[RobotPose],
        options: &ScanOptions,
    ) -> Result<Vec<RangeImage>, CoreError> {
        poses.par_iter().map(|&pose| self.scan(scene, pose, options)).collect()
    }
}
