//! The two outdoor scenarios of seed 003 (Kim et al., section IV-D), generated from
//! `(scenario, seed)`.
//!
//! * `"tall_grass"` (their first test): the goal lies in a clearing enclosed by an irregular
//!   ring of tall grass, so no grass-free path reaches it; a patch of dense grass lies on or
//!   near the straight line from the start, where the ring is entered. A path through tall
//!   grass alone, wide enough for the robot, always remains.
//! * `"obstacles"` (their second test): logs and small trees around the goal and across the
//!   straight line, with gaps that leave a free path; no grass.
//!
//! Both are reachable by construction: the generator checks a path with
//! [`free_path_exists`] and redraws what would close it. Everything is drawn from one ChaCha8
//! stream ([`crate::traversability::episode_rng`]`(seed, stream)`), so a `(scenario, seed)`
//! pair always gives the same terrain.

use std::f64::consts::{PI, TAU};

use afford_core::planning::{plan_grid_path_with, Connectivity};
use afford_core::prelude::RobotPose;
use afford_core::terrain::{Obstacle, ObstacleKind, SurfaceClass, Terrain};
use afford_core::CoreError;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::calibration::ROBOT_SIZE_M;
use crate::traversability::episode_rng;
use crate::SimError;

/// The scenarios, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScenarioKind {
    /// A goal enclosed by tall grass, with a dense-grass patch on the way.
    TallGrass,
    /// Logs and small trees around the goal and across the straight line.
    Obstacles,
}

impl ScenarioKind {
    /// All scenarios, in a fixed order.
    pub const ALL: [ScenarioKind; 2] = [ScenarioKind::TallGrass, ScenarioKind::Obstacles];

    /// The name used in Python and reports.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::TallGrass => "tall_grass",
            ScenarioKind::Obstacles => "obstacles",
        }
    }

    /// Parses [`ScenarioKind::name`].
    ///
    /// # Errors
    /// An unknown name, as an invalid `scenario`.
    pub fn from_name(name: &str) -> Result<Self, SimError> {
        ScenarioKind::ALL.into_iter().find(|k| k.name() == name).ok_or_else(|| {
            CoreError::invalid("scenario", format!("{name:?}"), "expected \"tall_grass\" or \"obstacles\"").into()
        })
    }

    /// The ChaCha8 stream of this scenario (so the two never share draws for one seed).
    fn stream(self) -> u64 {
        match self {
            ScenarioKind::TallGrass => 3001,
            ScenarioKind::Obstacles => 3002,
        }
    }
}

/// How a scenario is generated. [`ScenarioConfig::new`] gives the defaults of the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioConfig {
    /// Which scenario.
    pub kind: ScenarioKind,
    /// The seed of every random draw.
    pub seed: u64,
    /// Terrain extent along x, `[min, max]` (m); must hold the start and the goal region.
    pub x_range_m: [f64; 2],
    /// Terrain extent along y, `[min, max]` (m).
    pub y_range_m: [f64; 2],
    /// Cell size of the height field and the surface grid (m).
    pub cell_m: f64,
    /// Largest height of the relief above or below zero (m).
    pub relief_amplitude_m: f64,
}

/// A generated scenario: terrain, start pose and goal.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The scenario's name, [`ScenarioKind::name`].
    pub name: &'static str,
    /// The seed it was generated from.
    pub seed: u64,
    /// Height field, surface classes and obstacles.
    pub terrain: Terrain,
    /// The robot's start pose on bare ground.
    pub start: RobotPose,
    /// The goal point, world `(x, y)` (m).
    pub goal_xy_m: [f64; 2],
}

impl Scenario {
    /// Scenario `name` with the default config and `seed`.
    ///
    /// # Errors
    /// An unknown `scenario` name.
    pub fn generate(name: &str, seed: u64) -> Result<Self, SimError> {
        ScenarioConfig::new(name, seed)?.generate()
    }
}

/// Attempts before the generator gives up on closing constraints (never reached in practice).
const MAX_ATTEMPTS: usize = 100;

impl ScenarioConfig {
    /// The defaults: 24 m x 16 m (x in [-2, 22], y in [-8, 8]), 0.1 m cells, relief <= 0.15 m.
    ///
    /// # Errors
    /// An unknown `scenario` name.
    pub fn new(name: &str, seed: u64) -> Result<Self, SimError> {
        Ok(ScenarioConfig {
            kind: ScenarioKind::from_name(name)?,
            seed,
            x_range_m: [-2.0, 22.0],
            y_range_m: [-8.0, 8.0],
            cell_m: 0.1,
            relief_amplitude_m: 0.15,
        })
    }

    /// Checks the extents, cell size and relief.
    ///
    /// # Errors
    /// The first bad field, named.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.cell_m.is_finite() && (0.02..=0.5).contains(&self.cell_m)) {
            return Err(CoreError::invalid("cell_m", self.cell_m, "must be in [0.02, 0.5]").into());
        }
        let [x0, x1] = self.x_range_m;
        if !(x0.is_finite() && x1.is_finite() && x0 <= -1.5 && x1 >= 20.0) {
            return Err(
                CoreError::invalid("x_range_m", format!("{:?}", self.x_range_m), "must cover [-1.5, 20]").into()
            );
        }
        let [y0, y1] = self.y_range_m;
        if !(y0.is_finite() && y1.is_finite() && y0 <= -6.0 && y1 >= 6.0) {
            return Err(CoreError::invalid("y_range_m", format!("{:?}", self.y_range_m), "must cover [-6, 6]").into());
        }
        if (x1 - x0) / self.cell_m > 4000.0 || (y1 - y0) / self.cell_m > 4000.0 {
            return Err(CoreError::invalid("cell_m", self.cell_m, "gives more than 4000 cells along an axis").into());
        }
        if !(self.relief_amplitude_m.is_finite() && (0.0..=0.3).contains(&self.relief_amplitude_m)) {
            return Err(CoreError::invalid("relief_amplitude_m", self.relief_amplitude_m, "must be in [0, 0.3]").into());
        }
        Ok(())
    }

    /// Generates the scenario.
    ///
    /// # Errors
    /// A bad config, or (never seen) no reachable layout after many attempts.
    pub fn generate(&self) -> Result<Scenario, SimError> {
        self.validate()?;
        let mut rng = episode_rng(self.seed, self.kind.stream());
        let mut terrain = self.relief(&mut rng);
        let start = RobotPose::new(0.0, 0.0, 0.0);
        let goal_xy_m = [rng.random_range(14.0..16.0), rng.random_range(-1.0..1.0)];
        match self.kind {
            ScenarioKind::TallGrass => grass_ring(&mut rng, &mut terrain, start, goal_xy_m)?,
            ScenarioKind::Obstacles => scatter_obstacles(&mut rng, &mut terrain, start, goal_xy_m)?,
        }
        terrain.validate()?;
        Ok(Scenario { name: self.kind.name(), seed: self.seed, terrain, start, goal_xy_m })
    }

    /// Bare ground with a gentle relief: four plane waves of 8-20 m wavelength, amplitudes
    /// summing to at most `relief_amplitude_m`, so slopes stay below `sum(2 pi a / lambda)`,
    /// about 0.12 (7 deg) at 0.15 m.
    fn relief(&self, rng: &mut ChaCha8Rng) -> Terrain {
        let waves: Vec<[f64; 4]> = (0..4)
            .map(|_| {
                let amplitude = rng.random_range(0.5..1.0) * self.relief_amplitude_m / 4.0;
                let wavelength = rng.random_range(8.0..20.0);
                let direction: f64 = rng.random_range(0.0..TAU);
                [
                    amplitude,
                    TAU / wavelength * direction.cos(),
                    TAU / wavelength * direction.sin(),
                    rng.random_range(0.0..TAU),
                ]
            })
            .collect();
        let nx = ((self.x_range_m[1] - self.x_range_m[0]) / self.cell_m).round() as usize + 1;
        let ny = ((self.y_range_m[1] - self.y_range_m[0]) / self.cell_m).round() as usize + 1;
        let origin_m = [self.x_range_m[0], self.y_range_m[0]];
        let mut heights_m = Vec::with_capacity(nx * ny);
        for iy in 0..ny {
            for ix in 0..nx {
                let (x, y) = (origin_m[0] + ix as f64 * self.cell_m, origin_m[1] + iy as f64 * self.cell_m);
                let h: f64 = waves.iter().map(|[a, kx, ky, phase]| a * (kx * x + ky * y + phase).sin()).sum();
                heights_m.push(h as f32);
            }
        }
        Terrain {
            origin_m,
            cell_m: self.cell_m,
            nx,
            ny,
            heights_m,
            surface: vec![SurfaceClass::Ground; (nx - 1) * (ny - 1)],
            obstacles: vec![],
            texture_seed: rng.random(),
        }
    }
}

/// An irregular closed curve around a centre: `r(theta) = r0 + sum_m b_m cos(m theta + phi_m)`
/// for m = 2, 3, 4, clamped to `[lo, hi]`.
struct Blob {
    centre: [f64; 2],
    r0: f64,
    harmonics: [(f64, f64); 3],
    lo: f64,
    hi: f64,
}

impl Blob {
    fn random(rng: &mut ChaCha8Rng, centre: [f64; 2], r0: std::ops::Range<f64>, wobble: f64, lo: f64, hi: f64) -> Self {
        let r0 = rng.random_range(r0);
        let harmonics = [0; 3].map(|_| (rng.random_range(0.0..wobble), rng.random_range(0.0..TAU)));
        Blob { centre, r0, harmonics, lo, hi }
    }

    fn radius(&self, theta: f64) -> f64 {
        let r: f64 = self.r0
            + self
                .harmonics
                .iter()
                .enumerate()
                .map(|(i, (b, phi))| b * ((i + 2) as f64 * theta + phi).cos())
                .sum::<f64>();
        r.clamp(self.lo, self.hi)
    }

    /// Distance from the centre and how far inside (positive) or outside the curve a point is.
    fn polar(&self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = (x - self.centre[0], y - self.centre[1]);
        let d = dx.hypot(dy);
        (d, self.radius(dy.atan2(dx)))
    }
}

/// Centres of cell `(ix, iy)`.
fn cell_centre(terrain: &Terrain, ix: usize, iy: usize) -> (f64, f64) {
    (terrain.origin_m[0] + (ix as f64 + 0.5) * terrain.cell_m, terrain.origin_m[1] + (iy as f64 + 0.5) * terrain.cell_m)
}

fn grass_ring(rng: &mut ChaCha8Rng, terrain: &mut Terrain, start: RobotPose, goal: [f64; 2]) -> Result<(), SimError> {
    let half_width = 0.5 * ROBOT_SIZE_M[1];
    for _ in 0..MAX_ATTEMPTS {
        let outer = Blob::random(rng, goal, 3.0..3.5, 0.25, 2.5, 4.0);
        let clearing = Blob::random(rng, goal, 0.8..1.1, 0.1, 0.6, 1.2);
        // The dense patch: centred where the straight line from the start crosses the ring,
        // between the clearing and the outer edge, a little off the line.
        let to_start = (start.y - goal[1]).atan2(start.x - goal[0]);
        let (cos, sin) = (to_start.cos(), to_start.sin());
        let along = rng.random_range(clearing.radius(to_start) + 0.6..outer.radius(to_start) - 0.1);
        let across = rng.random_range(-0.4..0.4);
        let centre = [goal[0] + along * cos - across * sin, goal[1] + along * sin + across * cos];
        let dense = Blob::random(rng, centre, 0.8..1.1, 0.12, 0.7, 1.25);
        let n = terrain.nx - 1;
        for iy in 0..terrain.ny - 1 {
            for ix in 0..n {
                let (x, y) = cell_centre(terrain, ix, iy);
                let (d, r_out) = outer.polar(x, y);
                let (_, r_in) = clearing.polar(x, y);
                let (d_dense, r_dense) = dense.polar(x, y);
                terrain.surface[iy * n + ix] = if d_dense <= r_dense {
                    SurfaceClass::DenseGrass
                } else if d <= r_out && d >= r_in {
                    SurfaceClass::TallGrass
                } else {
                    SurfaceClass::Ground
                };
            }
        }
        let from = [start.x, start.y];
        let through_tall = free_path_exists(terrain, from, goal, half_width, |s| s != SurfaceClass::DenseGrass);
        let grass_free = free_path_exists(terrain, from, goal, 0.0, |s| s == SurfaceClass::Ground);
        let goal_clear = terrain.surface_at(goal[0], goal[1]) == SurfaceClass::Ground;
        if through_tall && !grass_free && goal_clear {
            return Ok(());
        }
    }
    Err(CoreError::invalid("seed", "tall_grass", "no reachable grass ring found").into())
}

fn random_obstacle(rng: &mut ChaCha8Rng, start: RobotPose, goal: [f64; 2], crossing: bool) -> Obstacle {
    let log = crossing || rng.random_bool(0.35);
    let (x_m, y_m) = if crossing {
        // Across the straight line from start to goal.
        let t = rng.random_range(0.25..0.75);
        let (x, y) = (start.x + t * (goal[0] - start.x), start.y + t * (goal[1] - start.y));
        (x, y + rng.random_range(-0.6..0.6))
    } else {
        let d = rng.random_range(1.3..4.0);
        let theta = rng.random_range(0.0..TAU);
        (goal[0] + d * theta.cos(), goal[1] + d * theta.sin())
    };
    let line = (goal[1] - start.y).atan2(goal[0] - start.x);
    if log {
        Obstacle {
            kind: ObstacleKind::Log,
            x_m,
            y_m,
            yaw_rad: if crossing { line + 0.5 * PI + rng.random_range(-0.5..0.5) } else { rng.random_range(0.0..PI) },
            radius_m: rng.random_range(0.12..0.2),
            length_m: rng.random_range(1.0..2.5),
        }
    } else {
        Obstacle {
            kind: ObstacleKind::Tree,
            x_m,
            y_m,
            yaw_rad: 0.0,
            radius_m: rng.random_range(0.08..0.15),
            length_m: rng.random_range(2.0..4.0),
        }
    }
}

fn scatter_obstacles(
    rng: &mut ChaCha8Rng,
    terrain: &mut Terrain,
    start: RobotPose,
    goal: [f64; 2],
) -> Result<(), SimError> {
    let half_width = 0.5 * ROBOT_SIZE_M[1];
    let crossing = rng.random_range(2..=3usize);
    let around = rng.random_range(9..=13usize);
    let [x0, y0, x1, y1] = terrain.bounds_m();
    let from = [start.x, start.y];
    let mut attempts = 0;
    while terrain.obstacles.len() < crossing + around {
        attempts += 1;
        if attempts > MAX_ATTEMPTS * (crossing + around) {
            return Err(CoreError::invalid("seed", "obstacles", "no free layout found").into());
        }
        let o = random_obstacle(rng, start, goal, terrain.obstacles.len() < crossing);
        let keeps_clear = footprint_distance_m(&o, start.x, start.y) > 1.5
            && footprint_distance_m(&o, goal[0], goal[1]) > 0.8
            && [(x0, y0), (x1, y1)].iter().all(|&(bx, by)| (o.x_m - bx).abs() > 3.0 && (o.y_m - by).abs() > 3.0)
            && terrain.obstacles.iter().all(|p| obstacle_gap_m(&o, p) > 0.1);
        if !keeps_clear {
            continue;
        }
        terrain.obstacles.push(o);
        if !free_path_exists(terrain, from, goal, half_width, |s| s == SurfaceClass::Ground) {
            terrain.obstacles.pop();
        }
    }
    Ok(())
}

/// Distance from world `(x, y)` to an obstacle's footprint on the ground (negative inside):
/// a disc for a tree, a rectangle of width `2 r` along the axis for a log.
pub fn footprint_distance_m(o: &Obstacle, x_m: f64, y_m: f64) -> f64 {
    let (dx, dy) = (x_m - o.x_m, y_m - o.y_m);
    match o.kind {
        ObstacleKind::Tree => dx.hypot(dy) - o.radius_m,
        ObstacleKind::Log => {
            let (c, s) = (o.yaw_rad.cos(), o.yaw_rad.sin());
            let along = (dx * c + dy * s).abs() - 0.5 * o.length_m;
            let across = (-dx * s + dy * c).abs() - o.radius_m;
            let outside = along.max(0.0).hypot(across.max(0.0));
            if outside > 0.0 {
                outside
            } else {
                along.max(across)
            }
        }
    }
}

/// A conservative gap between two obstacle footprints (sampled along the first's axis).
fn obstacle_gap_m(a: &Obstacle, b: &Obstacle) -> f64 {
    let half = if a.kind == ObstacleKind::Log { 0.5 * a.length_m } else { 0.0 };
    let (c, s) = (a.yaw_rad.cos(), a.yaw_rad.sin());
    (0..=20)
        .map(|i| {
            let t = -half + 2.0 * half * f64::from(i) / 20.0;
            footprint_distance_m(b, a.x_m + t * c, a.y_m + t * s) - a.radius_m
        })
        .fold(f64::INFINITY, f64::min)
}

/// Whether a robot of half-width `half_width_m` can get from `from_xy_m` to `to_xy_m` over
/// cells whose class is `passable`: [`free_path`] found one.
pub fn free_path_exists(
    terrain: &Terrain,
    from_xy_m: [f64; 2],
    to_xy_m: [f64; 2],
    half_width_m: f64,
    passable: impl Fn(SurfaceClass) -> bool,
) -> bool {
    free_path(terrain, from_xy_m, to_xy_m, half_width_m, passable).is_some()
}

/// A shortest 4-connected path of cell centres from `from_xy_m` to `to_xy_m` (both ends'
/// cells included) over cells whose class is `passable`, or `None`: the core grid search
/// (`afford_core::planning`, A* over unit costs, 4-connected) where a cell is blocked when its centre lies within `half_width_m` of an impassable cell's
/// centre, of an obstacle footprint, or of the terrain's edge. Used by the generator and by
/// tests (it reads the classes, so it is the world's truth, not a learner's); never by the
/// physics.
pub fn free_path(
    terrain: &Terrain,
    from_xy_m: [f64; 2],
    to_xy_m: [f64; 2],
    half_width_m: f64,
    passable: impl Fn(SurfaceClass) -> bool,
) -> Option<Vec<[f64; 2]>> {
    let (n, m) = (terrain.nx - 1, terrain.ny - 1);
    let cell = terrain.cell_m;
    let reach = (half_width_m / cell).ceil() as i64;
    let mut blocked = vec![false; n * m];
    for iy in 0..m {
        for ix in 0..n {
            if passable(terrain.surface[iy * n + ix]) {
                continue;
            }
            for oy in -reach..=reach {
                for ox in -reach..=reach {
                    let (jx, jy) = (ix as i64 + ox, iy as i64 + oy);
                    let within = ((ox * ox + oy * oy) as f64).sqrt() * cell <= half_width_m + 1e-9;
                    if within && jx >= 0 && jy >= 0 && (jx as usize) < n && (jy as usize) < m {
                        blocked[jy as usize * n + jx as usize] = true;
                    }
                }
            }
        }
    }
    let [bx0, by0, bx1, by1] = terrain.bounds_m();
    for iy in 0..m {
        for ix in 0..n {
            let (x, y) = cell_centre(terrain, ix, iy);
            let edge = (x - bx0).min(bx1 - x).min(y - by0).min(by1 - y);
            if edge < half_width_m || terrain.obstacles.iter().any(|o| footprint_distance_m(o, x, y) < half_width_m) {
                blocked[iy * n + ix] = true;
            }
        }
    }
    let (Some(a), Some(b)) = (terrain.cell_of(from_xy_m[0], from_xy_m[1]), terrain.cell_of(to_xy_m[0], to_xy_m[1]))
    else {
        return None;
    };
    let (a, b) = (a.1 * n + a.0, b.1 * n + b.0);
    if blocked[a] || blocked[b] {
        return None;
    }
    // The core grid search, 4-connected over unit costs: a shortest path in cell steps (the
    // search's only errors are a grid it refuses, which no terrain here reaches: no path).
    let cost: Vec<f32> = blocked.iter().map(|&b| if b { f32::INFINITY } else { 1.0 }).collect();
    let path = plan_grid_path_with(&cost, n, m, (a % n, a / n), (b % n, b / n), Connectivity::Four).ok()??;
    Some(path.into_iter().map(|(ix, iy)| cell_centre(terrain, ix, iy)).map(|(x, y)| [x, y]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_scenario() {
        for name in ["tall_grass", "obstacles"] {
            let a = Scenario::generate(name, 7).expect("valid");
            let b = Scenario::generate(name, 7).expect("valid");
            assert_eq!(a, b);
            assert_ne!(a.terrain, Scenario::generate(name, 8).expect("valid").terrain);
        }
    }

    #[test]
    fn relief_is_gentle() {
        let s = Scenario::generate("tall_grass", 3).expect("valid");
        let t = &s.terrain;
        assert_eq!((t.nx, t.ny), (241, 161));
        let mut steepest: f64 = 0.0;
        for iy in 0..t.ny - 1 {
            for ix in 0..t.nx - 1 {
                let h = |i: usize, j: usize| f64::from(t.heights_m[j * t.nx + i]);
                let gx = (h(ix + 1, iy) - h(ix, iy)) / t.cell_m;
                let gy = (h(ix, iy + 1) - h(ix, iy)) / t.cell_m;
                steepest = steepest.max(gx.hypot(gy));
            }
        }
        assert!(t.heights_m.iter().all(|h| h.abs() <= 0.15));
        assert!(steepest.atan().to_degrees() < 10.0, "steepest {:.1} deg", steepest.atan().to_degrees());
    }

    #[test]
    fn log_footprint_distance() {
        let log =
            Obstacle { kind: ObstacleKind::Log, x_m: 0.0, y_m: 0.0, yaw_rad: 0.5 * PI, radius_m: 0.1, length_m: 2.0 };
        assert!((footprint_distance_m(&log, 0.5, 0.0) - 0.4).abs() < 1e-9);
        assert!((footprint_distance_m(&log, 0.0, 1.5) - 0.5).abs() < 1e-9);
        assert!(footprint_distance_m(&log, 0.0, 0.5) < 0.0);
    }

    #[test]
    fn unknown_name_names_the_parameter() {
        let e = Scenario::generate("swamp", 0).expect_err("refused").to_string();
        assert!(e.contains("scenario") && e.contains("swamp"), "{e}");
    }
}
