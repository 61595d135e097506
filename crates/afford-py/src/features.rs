//! Traversability features (seed 000, section 4.1) and their index layout.

use afford_core::features::traversability::{
    feature_info, feature_name, traversability_features as core_features, FeatureGroup, FEATURES_PER_CELL, GRID_COLS,
    GRID_ROWS, N_FEATURES,
};
use afford_core::CoreError;
use numpy::PyArray1;
use pyo3::prelude::*;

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
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(traversability_features, m)?)?;
    m.add_function(wrap_pyfunction!(feature_layout, m)?)?;
    m.add_function(wrap_pyfunction!(feature_names, m)?)?;
    m.add("N_FEATURES", N_FEATURES)?;
    m.add("FEATURES_PER_CELL", FEATURES_PER_CELL)?;
    m.add("GRID_ROWS", GRID_ROWS)?;
    m.add("GRID_COLS", GRID_COLS)?;
    m.add("FEATURE_GROUPS", GROUPS.map(FeatureGroup::as_str).to_vec())?;
    Ok(())
}
