use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

const INF: f32 = f32::INFINITY;

/// Is `path` a chain of 8-neighbours from `start` to `goal` over unblocked cells?
fn assert_valid(cost: &[f32], nx: usize, path: &[(usize, usize)], start: (usize, usize), goal: (usize, usize)) {
    assert_eq!(path.first(), Some(&start));
    assert_eq!(path.last(), Some(&goal));
    for w in path.windows(2) {
        assert!(w[0].0.abs_diff(w[1].0) <= 1 && w[0].1.abs_diff(w[1].1) <= 1 && w[0] != w[1], "{w:?}");
    }
    for &(x, y) in path {
        assert!(cost[y * nx + x].is_finite(), "path enters blocked cell ({x}, {y})");
    }
}

#[derive(PartialEq)]
struct Item(f64, usize);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Item {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0) // min-heap
    }
}

/// A hand-written Dijkstra in f64 with the same step rule: the optimal cost, or None.
fn dijkstra(cost: &[f32], nx: usize, ny: usize, start: (usize, usize), goal: (usize, usize)) -> Option<f64> {
    let idx = |x: usize, y: usize| y * nx + x;
    if !cost[idx(start.0, start.1)].is_finite() || !cost[idx(goal.0, goal.1)].is_finite() {
        return None;
    }
    let mut dist = vec![f64::INFINITY; nx * ny];
    let mut heap = BinaryHeap::new();
    dist[idx(start.0, start.1)] = 0.0;
    heap.push(Item(0.0, idx(start.0, start.1)));
    while let Some(Item(d, i)) = heap.pop() {
        if d > dist[i] {
            continue;
        }
        let (x, y) = ((i % nx) as isize, (i / nx) as isize);
        for dy in -1..=1isize {
            for dx in -1..=1isize {
                let (u, v) = (x + dx, y + dy);
                if (dx == 0 && dy == 0) || u < 0 || v < 0 || u >= nx as isize || v >= ny as isize {
                    continue;
                }
                let j = v as usize * nx + u as usize;
                if !cost[j].is_finite() {
                    continue;
                }
                let length = if dx != 0 && dy != 0 { std::f64::consts::SQRT_2 } else { 1.0 };
                let nd = d + (f64::from(cost[i]) + f64::from(cost[j])) * 0.5 * length;
                if nd < dist[j] {
                    dist[j] = nd;
                    heap.push(Item(nd, j));
                }
            }
        }
    }
    let d = dist[idx(goal.0, goal.1)];
    d.is_finite().then_some(d)
}

#[test]
fn planning_straight_line_on_uniform_grid() {
    let cost = vec![1.0f32; 10 * 5];
    let path = plan_grid_path(&cost, 10, 5, (0, 2), (9, 2)).expect("valid grid").expect("reachable");
    assert_eq!(path.len(), 10);
    assert!((path_cost(&cost, 10, &path) - 9.0).abs() < 1e-9);
}

#[test]
fn planning_wall_with_gap() {
    // A wall at x = 5 across the grid except a gap at y = 8.
    let (nx, ny) = (11, 11);
    let mut cost = vec![1.0f32; nx * ny];
    for y in 0..ny {
        if y != 8 {
            cost[y * nx + 5] = INF;
        }
    }
    let (start, goal) = ((0, 2), (10, 2));
    let path = plan_grid_path(&cost, nx, ny, start, goal).expect("valid grid").expect("reachable");
    assert_valid(&cost, nx, &path, start, goal);
    assert!(path.contains(&(5, 8)), "the path must go through the gap: {path:?}");
    let best = dijkstra(&cost, nx, ny, start, goal).expect("reachable");
    assert!((path_cost(&cost, nx, &path) - best).abs() < 1e-3);
}

#[test]
fn planning_unreachable_goal_is_none() {
    let (nx, ny) = (8, 8);
    let mut cost = vec![1.0f32; nx * ny];
    for y in 0..ny {
        cost[y * nx + 4] = INF;
    }
    assert_eq!(plan_grid_path(&cost, nx, ny, (0, 0), (7, 7)).expect("valid grid"), None);
}

#[test]
fn planning_blocked_start_or_goal_is_none() {
    let mut cost = vec![1.0f32; 25];
    cost[0] = INF;
    assert_eq!(plan_grid_path(&cost, 5, 5, (0, 0), (4, 4)).expect("valid grid"), None);
    assert_eq!(plan_grid_path(&cost, 5, 5, (4, 4), (0, 0)).expect("valid grid"), None);
    assert_eq!(plan_grid_path(&cost, 5, 5, (2, 2), (2, 2)).expect("valid grid"), Some(vec![(2, 2)]));
}

#[test]
fn planning_prefers_cheap_detour_over_costly_cells() {
    // A band of expensive (not blocked) cells: going around is cheaper than through.
    let (nx, ny) = (9, 9);
    let mut cost = vec![1.0f32; nx * ny];
    for y in 0..7 {
        cost[y * nx + 4] = 100.0;
    }
    let path = plan_grid_path(&cost, nx, ny, (0, 0), (8, 0)).expect("valid grid").expect("reachable");
    assert!(path.iter().all(|&(x, y)| !(x == 4 && y < 7)), "{path:?}");
}

#[test]
fn planning_equals_dijkstra_on_random_grids() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for trial in 0..60 {
        let nx = rng.random_range(2..30);
        let ny = rng.random_range(2..30);
        let blocked = rng.random_range(0.0..0.4);
        let cost: Vec<f32> =
            (0..nx * ny).map(|_| if rng.random_bool(blocked) { INF } else { rng.random_range(0.5f32..20.0) }).collect();
        let start = (rng.random_range(0..nx), rng.random_range(0..ny));
        let goal = (rng.random_range(0..nx), rng.random_range(0..ny));
        let got = plan_grid_path(&cost, nx, ny, start, goal).expect("valid grid");
        let best = dijkstra(&cost, nx, ny, start, goal);
        match (got, best) {
            (None, None) => {}
            (Some(path), Some(best)) => {
                assert_valid(&cost, nx, &path, start, goal);
                let c = path_cost(&cost, nx, &path);
                assert!((c - best).abs() <= best * 1e-4 + 1e-9, "trial {trial}: A* {c} vs Dijkstra {best}");
            }
            (got, best) => panic!("trial {trial}: A* {got:?} vs Dijkstra {best:?}"),
        }
    }
}

#[test]
fn planning_rejects_bad_input() {
    let cost = vec![1.0f32; 6];
    assert!(matches!(plan_grid_path(&cost, 4, 2, (0, 0), (1, 1)), Err(CoreError::Shape { .. })));
    assert!(
        matches!(plan_grid_path(&cost, 3, 2, (3, 0), (1, 1)), Err(CoreError::InvalidParameter { name, .. }) if name == "start")
    );
    assert!(
        matches!(plan_grid_path(&cost, 3, 2, (0, 0), (0, 2)), Err(CoreError::InvalidParameter { name, .. }) if name == "goal")
    );
    let mut bad = cost.clone();
    bad[4] = f32::NAN;
    assert!(
        matches!(plan_grid_path(&bad, 3, 2, (0, 0), (1, 1)), Err(CoreError::InvalidParameter { name, .. }) if name == "cost[1, 1]")
    );
    bad[4] = 0.0;
    assert!(plan_grid_path(&bad, 3, 2, (0, 0), (1, 1)).is_err());
    bad[4] = -1.0;
    assert!(plan_grid_path(&bad, 3, 2, (0, 0), (1, 1)).is_err());
    bad[4] = 1.0e7;
    assert!(plan_grid_path(&bad, 3, 2, (0, 0), (1, 1)).is_err());
    assert!(plan_grid_path(&[], 0, 0, (0, 0), (0, 0)).is_err());
}

#[test]
fn four_connected_paths_never_cut_a_corner() {
    // 3 x 3 with the two off-diagonal cells blocked: only a diagonal step joins the corners.
    let inf = f32::INFINITY;
    let cost = [1.0, inf, 1.0, inf, 1.0, inf, 1.0, inf, 1.0];
    let eight = plan_grid_path_with(&cost, 3, 3, (0, 0), (2, 2), Connectivity::Eight).expect("valid");
    assert_eq!(eight, Some(vec![(0, 0), (1, 1), (2, 2)]));
    assert_eq!(plan_grid_path(&cost, 3, 3, (0, 0), (2, 2)).expect("valid"), eight);
    assert_eq!(plan_grid_path_with(&cost, 3, 3, (0, 0), (2, 2), Connectivity::Four).expect("valid"), None);
    // Open grid: a 4-connected path is a shortest one in edge steps.
    let open = [1.0f32; 25];
    let path = plan_grid_path_with(&open, 5, 5, (0, 0), (4, 3), Connectivity::Four).expect("valid").expect("a path");
    assert_eq!(path.len(), 4 + 3 + 1);
    assert!(path.windows(2).all(|w| w[0].0.abs_diff(w[1].0) + w[0].1.abs_diff(w[1].1) == 1));
}
