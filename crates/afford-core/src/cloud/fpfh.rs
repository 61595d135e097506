//! Fast Point Feature Histograms, 33 bins (PCL FPFHEstimation).
