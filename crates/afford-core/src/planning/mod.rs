//! Grid path planning for seed 003 (Kim et al., section IV-C: "a standard path planning
//! algorithm is used to compute the best cost path to the goal").
//!
//! [`plan_grid_path`] runs A* (the `pathfinding` crate) on a row-major cost grid, 8-connected.
//! A step between neighbouring cells `a` and `b` costs `(cost[a] + cost[b]) / 2` times the step
//! length in cells (1 straight, sqrt 2 diagonal), so a path's cost is the integral of the cost
//! field along it. `f32::INFINITY` marks a blocked cell. A diagonal step is allowed even if one
//! of the two cells it cuts past is blocked: the callers inflate obstacles by the robot's
//! half-width, so corner cutting by one cell stays clear of the true obstacle.
//!
//! `pathfinding`'s A* needs an `Ord` cost, so costs are integers: each step cost is scaled by
//! `SCALE / min_cost` and rounded **up**, the octile heuristic (times the minimum cost) is
//! scaled the same way and rounded **down**. Rounding in those directions keeps the heuristic
//! admissible and consistent, so A* returns a path whose scaled cost is minimal; in true cost it
//! is within one part in `SCALE` per step of the optimum.

use pathfinding::prelude::astar;

use crate::error::CoreError;

#[cfg(test)]
mod tests;

/// Integer units per step of minimum cost and unit length.
const SCALE: f64 = 65_536.0;
/// Largest accepted ratio of the largest to the smallest finite cost (keeps sums in `u64`).
pub const MAX_COST_RATIO: f64 = 1.0e6;
/// Largest accepted grid (cells).
pub const MAX_CELLS: usize = 50_000_000;

const NEIGHBOURS: [(isize, isize); 8] = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)];

/// Which neighbours a step may reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Connectivity {
    /// The four edge neighbours (a path never cuts a corner): afford-sim's free-path test.
    Four,
    /// Edge and diagonal neighbours: the robot's planner.
    Eight,
}

impl Connectivity {
    fn neighbours(self) -> &'static [(isize, isize)] {
        match self {
            Connectivity::Four => &NEIGHBOURS[..4],
            Connectivity::Eight => &NEIGHBOURS,
        }
    }
}

fn check_grid(cost: &[f32], nx: usize, ny: usize) -> Result<f32, CoreError> {
    if nx == 0 || ny == 0 || nx.checked_mul(ny).is_none_or(|n| n > MAX_CELLS) {
        return Err(CoreError::invalid("grid", format!("{ny} x {nx}"), format!("must have 1 to {MAX_CELLS} cells")));
    }
    if cost.len() != nx * ny {
        return Err(CoreError::Shape {
            name: "cost".into(),
            got: format!("({},)", cost.len()),
            expected: format!("({ny} * {nx},)"),
        });
    }
    let mut min = f32::INFINITY;
    let mut max = 0.0f32;
    for (i, &c) in cost.iter().enumerate() {
        if c.is_nan() || c <= 0.0 {
            return Err(CoreError::invalid(
                format!("cost[{}, {}]", i / nx, i % nx),
                c,
                "must be > 0 (f32::INFINITY: blocked)",
            ));
        }
        if c.is_finite() {
            min = min.min(c);
            max = max.max(c);
        }
    }
    if min.is_finite() && f64::from(max) / f64::from(min) > MAX_COST_RATIO {
        return Err(CoreError::invalid(
            "cost",
            format!("range [{min}, {max}]"),
            format!("the largest finite cost may be at most {MAX_COST_RATIO} times the smallest"),
        ));
    }
    Ok(min)
}

fn check_cell(name: &str, cell: (usize, usize), nx: usize, ny: usize) -> Result<(), CoreError> {
    if cell.0 >= nx || cell.1 >= ny {
        return Err(CoreError::invalid(
            name,
            format!("({}, {})", cell.0, cell.1),
            format!("must be (x, y) with x < {nx}, y < {ny}"),
        ));
    }
    Ok(())
}

/// The cheapest 8-connected path from `start` to `goal` over the row-major grid `cost`
/// (`ny` rows of `nx` cells; cell `(x, y)` is `cost[y * nx + x]`), start and goal included.
///
/// Cells are `(x, y)` = (column, row). Costs must be `> 0`; `f32::INFINITY` is blocked.
/// Returns `Ok(None)` when the goal cannot be reached, including when the start or the goal
/// cell is itself blocked; `Ok(Some(vec![start]))` when `start == goal` (and not blocked).
///
/// # Errors
/// [`CoreError::Shape`] if `cost.len() != nx * ny`; [`CoreError::InvalidParameter`] for an
/// empty or oversized grid, a NaN, zero or negative cost (naming `cost[row, column]`), a finite
/// cost range wider than [`MAX_COST_RATIO`], or a start / goal outside the grid.
pub fn plan_grid_path(
    cost: &[f32],
    nx: usize,
    ny: usize,
    start: (usize, usize),
    goal: (usize, usize),
) -> Result<Option<Vec<(usize, usize)>>, CoreError> {
    plan_grid_path_with(cost, nx, ny, start, goal, Connectivity::Eight)
}

/// [`plan_grid_path`] with the given [`Connectivity`] (4-connected: the heuristic is the
/// Manhattan distance, which stays admissible and consistent).
///
/// # Errors
/// As [`plan_grid_path`].
pub fn plan_grid_path_with(
    cost: &[f32],
    nx: usize,
    ny: usize,
    start: (usize, usize),
    goal: (usize, usize),
    connectivity: Connectivity,
) -> Result<Option<Vec<(usize, usize)>>, CoreError> {
    let min = check_grid(cost, nx, ny)?;
    check_cell("start", start, nx, ny)?;
    check_cell("goal", goal, nx, ny)?;
    let at = |(x, y): (usize, usize)| cost[y * nx + x];
    if !at(start).is_finite() || !at(goal).is_finite() {
        return Ok(None);
    }
    let unit = SCALE / f64::from(min);
    let successors = |&(x, y): &(usize, usize)| {
        let here = at((x, y));
        connectivity.neighbours().iter().filter_map(move |&(dx, dy)| {
            let nx_ = x.checked_add_signed(dx)?;
            let ny_ = y.checked_add_signed(dy)?;
            if nx_ >= nx || ny_ >= ny {
                return None;
            }
            let there = at((nx_, ny_));
            if !there.is_finite() {
                return None;
            }
            Some(((nx_, ny_), (true_step_cost(here, there, dx != 0 && dy != 0) * unit).ceil() as u64))
        })
    };
    // Octile distance in cells times the minimum cost (= SCALE units per cell), rounded down.
    let heuristic = |&(x, y): &(usize, usize)| -> u64 {
        let dx = x.abs_diff(goal.0) as f64;
        let dy = y.abs_diff(goal.1) as f64;
        let cells = match connectivity {
            Connectivity::Four => dx + dy,
            Connectivity::Eight => dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy),
        };
        (cells * SCALE).floor() as u64
    };
    Ok(astar(&start, successors, heuristic, |&c| c == goal).map(|(path, _)| path))
}

/// The true (unscaled) cost of `path` under the step rule of [`plan_grid_path`]; `inf` if it
/// enters a blocked cell. For tests and callers that report path costs.
pub fn path_cost(cost: &[f32], nx: usize, path: &[(usize, usize)]) -> f64 {
    path.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            true_step_cost(cost[a.1 * nx + a.0], cost[b.1 * nx + b.0], a.0 != b.0 && a.1 != b.1)
        })
        .sum()
}

/// The true cost of one step between neighbouring cells of costs `a` and `b`: their mean
/// times the step's length (1, or sqrt 2 on a diagonal).
fn true_step_cost(a: f32, b: f32, diagonal: bool) -> f64 {
    let length = if diagonal { std::f64::consts::SQRT_2 } else { 1.0 };
    (f64::from(a) + f64::from(b)) * 0.5 * length
}
