//! Traversability features (seed 000, section 4.1) and their index layout; the patch features
//! of seed 003 (Kim et al., section III-F) and their Laws masks.

use afford_core::features::patches::{
    laws_masks, laws_responses, patch_features, PatchConfig, PatchGrid, PatchImage, LAWS_MASK_NAMES, N_DIMS,
    N_HEIGHT_BINS, N_TEXTURE_BINS, PATCH_PX,
};
use afford_core::features::traversability::{
    feature_info, feature_name, traversability_features as core_features, FeatureGroup, FEATURES_PER_CELL, GRID_COLS,
    GRID_ROWS, N_FEATURES,
};
use afford_core::CoreError;
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::BindResult;
use crate::scanner::{cell_selection, PyRangeImage};
use crate::threads::detached;

/// The groups in the order of the integer codes of [`feature_layout`].
const GROUPS: [FeatureGroup; 5] = [
    FeatureGroup::DistanceMin,
    FeatureGroup::DistanceMax,
    FeatureGroup::DistanceMean,
    FeatureGroup::Phi,
    FeatureGroup::Theta,
];

fn group_code(group: FeatureGroup) -> u8 {
    match group {
        FeatureGroup::DistanceMin => 0,
        FeatureGroup::DistanceMax => 1,
        FeatureGroup::DistanceMean => 2,
        FeatureGroup::Phi => 3,
        FeatureGroup::Theta => 4,
    }
}

/// The 35,100 float32 features of a full image, or `len(cells) * 39` for the distinct cells in
/// row-major order; the GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (image, cells = None, *, threads = None))]
pub fn traversability_features<'py>(
    py: Python<'py>,
    image: &PyRangeImage,
    cells: Option<Vec<(i64, i64)>>,
    threads: Option<usize>,
) -> BindResult<Bound<'py, PyArray1<f32>>> {
    let cells = cell_selection(cells)?;
    let image = &image.inner;
    let features = detached(py, threads, || core_features(image, cells.as_ref()))?;
    Ok(PyArray1::from_vec(py, features))
}

/// `(rows, cols, groups, bins)`: four `(35100,)` arrays mapping each feature index to its grid
/// cell, group code (an index into `FEATURE_GROUPS`) and histogram bin (0 for distances).
#[pyfunction]
#[allow(clippy::type_complexity)] // four parallel arrays, documented above
pub fn feature_layout<'py>(
    py: Python<'py>,
) -> BindResult<(
    Bound<'py, PyArray1<u16>>,
    Bound<'py, PyArray1<u16>>,
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray1<u16>>,
)> {
    let (mut rows, mut cols, mut groups, mut bins) = (
        Vec::with_capacity(N_FEATURES),
        Vec::with_capacity(N_FEATURES),
        Vec::with_capacity(N_FEATURES),
        Vec::with_capacity(N_FEATURES),
    );
    for index in 0..N_FEATURES {
        let info = feature_info(index).ok_or_else(|| CoreError::invalid("index", index, "has no feature"))?;
        // Grid sizes and bin counts are far below u16::MAX.
        rows.push(info.row as u16);
        cols.push(info.col as u16);
        groups.push(group_code(info.group));
        bins.push(info.bin as u16);
    }
    Ok((
        PyArray1::from_vec(py, rows),
        PyArray1::from_vec(py, cols),
        PyArray1::from_vec(py, groups),
        PyArray1::from_vec(py, bins),
    ))
}

/// The names of all 35,100 features, e.g. `"r12c15_phi_b07"`.
#[pyfunction]
pub fn feature_names() -> BindResult<Vec<String>> {
    (0..N_FEATURES)
        .map(|index| feature_name(index).ok_or_else(|| CoreError::invalid("index", index, "has no feature").into()))
        .collect()
}

/// Registers the functions and layout constants.
pub(crate) fn shape_error(name: &str, got: &[usize], expected: &str) -> CoreError {
    CoreError::Shape { name: name.into(), got: format!("{got:?}"), expected: expected.into() }
}

pub(crate) fn image<'a, T: numpy::Element>(
    name: &str,
    a: &'a PyReadonlyArray2<'_, T>,
    h: usize,
    w: usize,
) -> BindResult<&'a [T]> {
    if a.shape() != [h, w] {
        return Err(shape_error(name, a.shape(), &format!("({h}, {w})")).into());
    }
    Ok(a.as_slice().map_err(|_| shape_error(name, a.shape(), "a C-contiguous array"))?)
}

/// Patch features of one image: a dict of `features` (K, 13) float32, `centers_xy` (K, 2)
/// float32, `rows`, `cols` (K,) int32, `valid_fraction` (K,) float32 and `grid`
/// `(rows, cols, row_offset, col_offset)`.
#[pyfunction]
// The configuration keywords are required: their defaults live in `PatchConfig::default()`,
// exposed as `PATCH_DEFAULTS`, which `afford.features.patches` reads.
#[pyo3(name = "patch_features", signature = (points, valid, grey, heights = None, *, patch_size, min_valid_fraction,
    height_edges_m, threads = None))]
#[allow(clippy::too_many_arguments)] // the documented keywords
pub fn patch_features_py<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'_, f32>,
    valid: PyReadonlyArray2<'_, bool>,
    grey: PyReadonlyArray2<'_, f32>,
    heights: Option<PyReadonlyArray2<'_, f32>>,
    patch_size: usize,
    min_valid_fraction: f32,
    height_edges_m: (f32, f32, f32, f32),
    threads: Option<usize>,
) -> BindResult<Bound<'py, PyDict>> {
    let shape = points.shape();
    if shape[2] != 3 {
        return Err(shape_error("points", shape, "(H, W, 3)").into());
    }
    let (h, w) = (shape[0], shape[1]);
    let flat = points.as_slice().map_err(|_| shape_error("points", shape, "a C-contiguous (H, W, 3) array"))?;
    let xyz: Vec<[f32; 3]> = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let valid = image("valid", &valid, h, w)?;
    let grey = image("grey", &grey, h, w)?;
    let heights = heights.as_ref().map(|a| image("heights", a, h, w)).transpose()?;
    let (e0, e1, e2, e3) = height_edges_m;
    let config = PatchConfig { patch_size, min_valid_fraction, height_edges_m: [e0, e1, e2, e3] };
    let input = PatchImage { height: h, width: w, points: &xyz, valid, grey, heights };
    let out = detached(py, threads, || patch_features(&input, &config))?;
    let k = out.features.len();
    let d = PyDict::new(py);
    d.set_item("features", PyArray1::from_iter(py, out.features.iter().flatten().copied()).reshape([k, N_DIMS])?)?;
    d.set_item("centers_xy", PyArray1::from_iter(py, out.centers_xy.iter().flatten().copied()).reshape([k, 2])?)?;
    d.set_item("rows", PyArray1::from_iter(py, out.patch_rows.iter().map(|&r| r as i32)))?;
    d.set_item("cols", PyArray1::from_iter(py, out.patch_cols.iter().map(|&c| c as i32)))?;
    d.set_item("valid_fraction", PyArray1::from_vec(py, out.valid_fraction))?;
    let g = out.grid;
    d.set_item("grid", (g.rows, g.cols, g.row_offset, g.col_offset))?;
    Ok(d)
}

/// The signed responses of the eight Laws masks over a grey image: (8, H, W) float32.
#[pyfunction]
#[pyo3(name = "laws_responses")]
pub fn laws_responses_py<'py>(
    py: Python<'py>,
    grey: PyReadonlyArray2<'_, f32>,
) -> BindResult<Bound<'py, PyArray3<f32>>> {
    let (h, w) = (grey.shape()[0], grey.shape()[1]);
    let g = image("grey", &grey, h, w)?;
    let planes = detached(py, None, || laws_responses(g, h, w))?;
    Ok(PyArray1::from_iter(py, planes.into_iter().flatten()).reshape([N_TEXTURE_BINS, h, w])?)
}

/// The eight unit-norm 5 x 5 Laws masks in bin order: (8, 5, 5) float32.
#[pyfunction]
#[pyo3(name = "laws_masks")]
pub fn laws_masks_py(py: Python<'_>) -> BindResult<Bound<'_, PyArray3<f32>>> {
    Ok(PyArray1::from_iter(py, laws_masks().into_iter().flatten().flatten()).reshape([N_TEXTURE_BINS, 5, 5])?)
}

/// `(rows, cols, row_offset, col_offset)` of the centred patch grid (`PatchGrid::try_new`).
#[pyfunction]
pub fn patch_grid(height: usize, width: usize, patch_size: usize) -> BindResult<(usize, usize, usize, usize)> {
    let g = PatchGrid::try_new(height, width, patch_size)?;
    Ok((g.rows, g.cols, g.row_offset, g.col_offset))
}

/// An `f32` default as the `f64` a user writes for it (`0.05_f32` -> `0.05`, not
/// `0.05000000074505806`): its shortest decimal form, which converts back to the same `f32`.
pub(crate) fn as_written(v: f32) -> f64 {
    v.to_string().parse().unwrap_or(f64::from(v))
}

/// Registers the functions and constants.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(traversability_features, m)?)?;
    m.add_function(wrap_pyfunction!(feature_layout, m)?)?;
    m.add_function(wrap_pyfunction!(feature_names, m)?)?;
    m.add("N_FEATURES", N_FEATURES)?;
    m.add("FEATURES_PER_CELL", FEATURES_PER_CELL)?;
    m.add("GRID_ROWS", GRID_ROWS)?;
    m.add("GRID_COLS", GRID_COLS)?;
    m.add("FEATURE_GROUPS", GROUPS.map(FeatureGroup::as_str).to_vec())?;
    m.add_function(wrap_pyfunction!(patch_features_py, m)?)?;
    m.add_function(wrap_pyfunction!(patch_grid, m)?)?;
    m.add_function(wrap_pyfunction!(laws_responses_py, m)?)?;
    m.add_function(wrap_pyfunction!(laws_masks_py, m)?)?;
    m.add("LAWS_MASK_NAMES", LAWS_MASK_NAMES.to_vec())?;
    m.add("PATCH_PX", PATCH_PX)?;
    m.add("N_PATCH_DIMS", N_DIMS)?;
    m.add("N_HEIGHT_BINS", N_HEIGHT_BINS)?;
    m.add("N_TEXTURE_BINS", N_TEXTURE_BINS)?;
    let py = m.py();
    let p = PatchConfig::default();
    let patch = PyDict::new(py);
    patch.set_item("patch_size", p.patch_size)?;
    patch.set_item("min_valid_fraction", as_written(p.min_valid_fraction))?;
    patch.set_item("height_edges_m", p.height_edges_m.map(as_written).to_vec())?;
    m.add("PATCH_DEFAULTS", patch)?;
    Ok(())
}
