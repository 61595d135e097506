//! Viewpoint Feature Histogram, 308 bins (PCL VFHEstimation).
