//! Seed 002's 2D global descriptors of an RGB crop: HSV colour histogram, GLCM texture
//! properties and a Canny edge-orientation histogram (scikit-image is the oracle).
//!
//! Every kernel is scikit-image's definition, on scikit-image's value ranges: channels in
//! [0, 1] (8-bit channels scaled by `1 / 255`), hue a fraction of a turn in [0, 1) (not
//! degrees), grey `0.2125 R + 0.7154 G + 0.0721 B`, angles in radians with rows growing
//! downwards.
//!
//! | file            | what                                                          | equal to (scikit-image 0.26) |
//! |-----------------|---------------------------------------------------------------|------------------------------|
//! | `color.rs`      | RGB to HSV and to grey; the HSV histogram                     | `color.rgb2hsv`, `color.rgb2gray` |
//! | `glcm.rs`       | co-occurrence matrices and six texture properties            | `feature.graycomatrix`, `feature.graycoprops` |
//! | `canny.rs`      | Gaussian (scipy.ndimage's), Sobel, NMS, hysteresis; edge-orientation histogram | `feature.canny`, `ndimage.gaussian_filter` |
//! | `descriptor.rs` | the 256-D descriptor (exact split in its doc)                 | the parts above, concatenated |
//! | `joint.rs`      | seed 002's 564-D object descriptor: 2D + VFH-308, in a rayon join | the two halves apart |

mod canny;
mod color;
mod descriptor;
mod glcm;
mod joint;

#[doc(hidden)]
pub use self::canny::canny_reference;
pub use self::canny::{
    canny, edge_orientation_histogram, gaussian_filter, gaussian_kernel, BoundaryMode, CannyConfig, CannyEdges,
    GrayImage, MAX_GAUSSIAN_RADIUS,
};
pub use self::color::{
    gray_pixel, hsv_histogram, hsv_pixel, rgb8_to_gray, rgb8_to_hsv, rgb_to_gray, rgb_to_hsv, u8_to_unit, HsvBins,
    GRAY_WEIGHTS, MAX_BINS,
};
#[doc(hidden)]
pub use self::descriptor::descriptor_2d_reference;
pub use self::descriptor::{
    descriptor_2d, descriptors_2d, quantize_gray, Descriptor2dConfig, RgbImage, DESCRIPTOR_2D_DIM,
};
pub use self::glcm::{
    glcm_offset, glcm_properties, graycomatrix, Glcm, GlcmProperty, LevelImage, MAX_GLCM_ENTRIES, MAX_LEVELS,
};
pub use self::joint::object_descriptor;
