//! Point-cloud kernels for seeds 001 and 002, each the definition PCL uses (both seeds ran
//! PCL). Points are `[f64; 3]` rows; non-finite rows (Kinect holes) are skipped by definition.

pub mod euclidean;
pub mod fpfh;
pub mod localise;
pub mod mean_shift;
pub mod neighbors;
pub mod normals;
pub mod organised;
pub mod ransac;
pub mod supervoxels;
pub mod vfh;
pub mod voxel;
