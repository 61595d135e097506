//! RANSAC plane extraction (seed 002 section 3.2; PCL SACSegmentation with a plane model).
