//! Seed 002's 2D global descriptors of an RGB crop: HSV colour histogram, GLCM texture
//! properties and a Canny edge-orientation histogram (scikit-image is the oracle).
