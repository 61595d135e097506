//! `afford._core.plan_grid_path` (seed 003's grid planner); see `afford.online.planning`.

use afford_core::planning::plan_grid_path;
use afford_core::CoreError;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::BindResult;
use crate::threads::detached;

fn cell(name: &str, (x, y): (i64, i64)) -> BindResult<(usize, usize)> {
    match (usize::try_from(x), usize::try_from(y)) {
        (Ok(x), Ok(y)) => Ok((x, y)),
        _ => Err(CoreError::invalid(name, format!("({x}, {y})"), "must be (x, y) cell indices >= 0").into()),
    }
}

/// A* over a C-contiguous `(ny, nx)` float32 cost grid (`inf`: blocked), 8-connected, from
/// `start_cell` to `goal_cell` given as `(x, y)` = (column, row). Returns the path as an
/// `(k, 2)` int64 array of `(x, y)` rows, start and goal included, or `None` if unreachable.
/// GIL released.
#[pyfunction]
#[pyo3(name = "plan_grid_path")]
pub fn plan_grid_path_py<'py>(
    py: Python<'py>,
    cost: PyReadonlyArray2<'_, f32>,
    start_cell: (i64, i64),
    goal_cell: (i64, i64),
) -> BindResult<Option<Bound<'py, PyArray2<i64>>>> {
    let (ny, nx) = (cost.shape()[0], cost.shape()[1]);
    let grid = cost.as_slice().map_err(|_| CoreError::Shape {
        name: "cost".into(),
        got: format!("{:?}", cost.shape()),
        expected: "a C-contiguous (ny, nx) array".into(),
    })?;
    let (start, goal) = (cell("start_cell", start_cell)?, cell("goal_cell", goal_cell)?);
    let path = detached(py, None, || plan_grid_path(grid, nx, ny, start, goal))?;
    match path {
        None => Ok(None),
        Some(path) => {
            let k = path.len();
            let flat = PyArray1::from_iter(py, path.into_iter().flat_map(|(x, y)| [x as i64, y as i64]));
            Ok(Some(flat.reshape([k, 2])?))
        }
    }
}

/// Registers the function.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan_grid_path_py, m)?)?;
    Ok(())
}
