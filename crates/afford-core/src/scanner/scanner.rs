use super::fast::{scan_fast, FastTables};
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
        let mut t = vec![f64::NAN; h * w];
        let mut object_index = vec![OBJECT_INDEX_UNSCANNED; h * w];
        match options.path {
            ScanPath::Fast => {
                let primitives: Vec<_> = scene
                    .objects()
                    .iter()
                    .map(|o| {
                        let local = LocalPrimitive::new(o, origin, pose.yaw);
                        let [x, y, z] = o.center_m();
                        let (s, c) = pose.yaw.sin_cos();
                        let (dx, dy) = (x - origin[0], y - origin[1]);
                        (local, [c * dx + s * dy, -s * dx + c * dy, z - origin[2]], o.shape.bounding_radius_m())
                    })
                    .collect();
                scan_fast(&self.config, &self.tables, &primitives, &rects, &mut t, &mut object_index);
            }
            ScanPath::Reference => {
                scan_reference(&self.config, scene, &pose, origin, &rects, &mut t, &mut object_index);
            }
        }
        let max_range = self.config.max_range_m;
        let mut ranges = vec![0.0_f32; h * w];
        let mut hit = vec![false; h * w];
        let mut scanned = vec![false; h * w];
        ranges
            .par_iter_mut()
            .zip(hit.par_iter_mut())
            .zip(scanned.par_iter_mut())
            .zip(t.par_iter())
            .zip(object_index.par_iter())
            .with_min_len(4096)
            .for_each(|((((range, hit), scanned), &t), &index)| {
                if index == OBJECT_INDEX_UNSCANNED {
                    *range = f32::NAN;
                } else if t.is_finite() {
                    (*range, *hit, *scanned) = (t as f32, true, true);
                } else {
                    (*range, *scanned) = (max_range as f32, true);
                }
            });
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
