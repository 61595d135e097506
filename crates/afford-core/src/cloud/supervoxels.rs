//! VCCS supervoxels (PCL SupervoxelClustering) and seed 001's 39-D supervoxel features.
