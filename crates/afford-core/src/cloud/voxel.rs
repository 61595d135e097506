//! Voxel-grid downsampling (PCL VoxelGrid: the centroid of each occupied voxel).
