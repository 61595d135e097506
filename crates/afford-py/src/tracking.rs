//! `afford._core` kernels of seed 002's object tracker (section 5.2); see
//! `afford.grasping.tracker`, which holds the model and calls these with checked arguments.

use afford_core::tracking::{box_histograms, search_window, PixelBox, WindowSearch};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::BindResult;
use crate::features::shape_error;
use crate::image::rgb_image;
use crate::threads::detached;

type BoxTuple = (usize, usize, usize, usize);
/// The `(inside, ring)` colour counts, uint64 arrays.
type CountPair<'py> = (Bound<'py, PyArray1<u64>>, Bound<'py, PyArray1<u64>>);

fn pixel_box((u0, v0, u1, v1): BoxTuple) -> PixelBox {
    PixelBox { u0, v0, u1, v1 }
}

/// The best box `((u0, v0, u1, v1), score)` of the `(H, W, 3)` uint8 `rgb`'s `window` by the
/// tracker's inside-minus-ring likelihood score (afford-core `tracking::search_window`), or
/// None when no size fits the window.
#[pyfunction]
#[pyo3(signature = (rgb, lut, bins_per_channel, window, sizes, stride, fine_scales))]
#[allow(clippy::too_many_arguments)] // the search's parts, each a plain value from Python
pub fn track_search(
    py: Python<'_>,
    rgb: PyReadonlyArray3<'_, u8>,
    lut: PyReadonlyArray1<'_, f32>,
    bins_per_channel: usize,
    window: BoxTuple,
    sizes: Vec<(usize, usize)>,
    stride: usize,
    fine_scales: Vec<f64>,
) -> BindResult<Option<(BoxTuple, f64)>> {
    let image = rgb_image("rgb", &rgb)?;
    let lut = lut.as_slice().map_err(|_| shape_error("lut", lut.shape(), "a C-contiguous (bins,) array"))?;
    let search = WindowSearch { window: pixel_box(window), sizes: &sizes, stride, fine_scales: &fine_scales };
    let found = detached(py, None, || search_window(&image, lut, bins_per_channel, &search))?;
    Ok(found.map(|c| ((c.bounds.u0, c.bounds.v0, c.bounds.u1, c.bounds.v1), c.score)))
}

/// The colour-bin counts `(inside, ring)` (uint64, `(bins,)` each) of `box_px` of the
/// `(H, W, 3)` uint8 `rgb` and of its ring `ring_px = (px, py)` wide (afford-core
/// `tracking::box_histograms`).
#[pyfunction]
#[pyo3(signature = (rgb, box_px, ring_px, bins_per_channel))]
pub fn track_histograms<'py>(
    py: Python<'py>,
    rgb: PyReadonlyArray3<'_, u8>,
    box_px: BoxTuple,
    ring_px: (usize, usize),
    bins_per_channel: usize,
) -> BindResult<CountPair<'py>> {
    let image = rgb_image("rgb", &rgb)?;
    let hist = detached(py, None, || box_histograms(&image, pixel_box(box_px), ring_px, bins_per_channel))?;
    Ok((PyArray1::from_vec(py, hist.inside), PyArray1::from_vec(py, hist.ring)))
}

/// Registers the tracker's kernels.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(track_search, m)?)?;
    m.add_function(wrap_pyfunction!(track_histograms, m)?)?;
    Ok(())
}
