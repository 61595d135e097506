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
        // A full scan writes every pixel, so zeroed (lazily mapped) buffers suffice; a
        // restricted one starts from the unscanned reading.
        let restricted = options.cells.is_some();
        let mut ranges = vec![if restricted { f32::NAN } else { 0.0 }; h * w];
        let mut hit = vec![false; h * w];
        let mut object_index = vec![if restricted { OBJECT_INDEX_UNSCANNED } else { 0 }; h * w];
        let mut scanned = vec![false; h * w];
        let out =
            ImageOut { ranges: &mut ranges, hit: &mut hit, object_index: &mut object_index, scanned: &mut scanned };
        match options.path {
            ScanPath::Fast => {
                let primitives: Vec<_> =
                    scene.objects().iter().map(|o| LocalPrimitive::new(o, origin, pose.yaw)).collect();
                scan_fast(&self.config, &self.tables, &primitives, &rects, out);
            }
            ScanPath::Reference => scan_reference(&self.config, scene, &pose, origin, &rects, out),
        }
        if options.noise_std_m > 0.0 {
            add_range_noise(&mut ranges, &hit, w, options.noise_std_m, options.noise_seed, max_range);
        }
        Ok(RangeImage { config: self.config, robot_pose: pose, ranges, hit, object_index, scanned })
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
