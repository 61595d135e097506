//! The outdoor terrain of seed 003 (Kim et al.): a height field with a surface class per cell
//! (bare ground, tall grass, dense grass) and solid obstacles standing on it (logs, trees).
//!
//! This is the one description both consumers share: the stereo-like camera in afford-core
//! ray-casts it, and afford-sim's outdoor world builds its Rapier colliders and grass drag from
//! it. Nothing here knows about physics or learning; the classes are the world's truth, used by
//! the simulator and by evaluation only, never by the learner.
//!
//! # Grid
//!
//! The height field samples the ground at `nx x ny` **nodes** `(origin_m[0] + ix cell_m,
//! origin_m[1] + iy cell_m)`, stored row-major with x fastest (`iy * nx + ix`); between them the
//! ground is two triangles per cell, as in parry's `HeightField` ([`Terrain::surface_height_at`]). The `(nx - 1) x (ny - 1)` **cells** between nodes each carry one
//! [`SurfaceClass`], stored the same way (`iy * (nx - 1) + ix`). Vegetation stands on its cell
//! from the ground up to [`SurfaceClass::vegetation_height_m`].

use serde::{Deserialize, Serialize};

use crate::error::CoreError;

/// What covers the ground of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceClass {
    /// Bare ground.
    Ground,
    /// Tall, sparse grass: range sensing sees tall structure, the robot drives through.
    TallGrass,
    /// Dense grass: looks almost like tall grass and stops the robot.
    DenseGrass,
}

impl SurfaceClass {
    /// All surface classes in code order.
    pub const ALL: [SurfaceClass; 3] = [SurfaceClass::Ground, SurfaceClass::TallGrass, SurfaceClass::DenseGrass];

    /// The code of this class: its index in [`SurfaceClass::ALL`] (the declaration order).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The name used in JSON, Python and reports.
    pub fn name(self) -> &'static str {
        match self {
            SurfaceClass::Ground => "ground",
            SurfaceClass::TallGrass => "tall_grass",
            SurfaceClass::DenseGrass => "dense_grass",
        }
    }

    /// Height of the vegetation above the ground (m); zero for bare ground.
    pub fn vegetation_height_m(self) -> f64 {
        match self {
            SurfaceClass::Ground => 0.0,
            SurfaceClass::TallGrass => 0.8,
            SurfaceClass::DenseGrass => 0.75,
        }
    }
}

/// The kind of a solid obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleKind {
    /// A log lying on the ground, its axis horizontal along the obstacle's yaw.
    Log,
    /// A small tree: an upright trunk.
    Tree,
}

impl ObstacleKind {
    /// Every obstacle kind.
    pub const ALL: [ObstacleKind; 2] = [ObstacleKind::Log, ObstacleKind::Tree];

    /// The name used in JSON, Python and reports.
    pub fn name(self) -> &'static str {
        match self {
            ObstacleKind::Log => "log",
            ObstacleKind::Tree => "tree",
        }
    }
}

/// A solid cylinder resting on the terrain: a log lies with its axis horizontal along `yaw_rad`
/// and its lowest line on the ground at `(x_m, y_m)`; a tree stands upright with its base on the
/// ground at `(x_m, y_m)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// Log or tree.
    pub kind: ObstacleKind,
    /// Centre, world x (m).
    pub x_m: f64,
    /// Centre, world y (m).
    pub y_m: f64,
    /// Axis heading of a log (rad); ignored for trees.
    pub yaw_rad: f64,
    /// Radius (m).
    pub radius_m: f64,
    /// Length along the axis: a log's length, a tree's height (m).
    pub length_m: f64,
}

/// A height field with a surface class per cell and obstacles on it. See the module docs for
/// the grid layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Terrain {
    /// World `(x, y)` of node `(0, 0)` (m).
    pub origin_m: [f64; 2],
    /// Node spacing (m).
    pub cell_m: f64,
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
    /// Ground height at each node (m), `iy * nx + ix`.
    pub heights_m: Vec<f32>,
    /// Surface class of each cell, `iy * (nx - 1) + ix`.
    pub surface: Vec<SurfaceClass>,
    /// Logs and trees.
    pub obstacles: Vec<Obstacle>,
    /// Seed of the procedural appearance (grey-level texture) of every class.
    pub texture_seed: u64,
}

impl Terrain {
    /// Checks sizes and values.
    pub fn validate(&self) -> Result<(), CoreError> {
        if !(self.cell_m.is_finite() && self.cell_m > 0.0) {
            return Err(CoreError::invalid("cell_m", self.cell_m, "must be finite and positive"));
        }
        if self.nx < 2 || self.ny < 2 {
            return Err(CoreError::invalid(
                "nx, ny",
                format!("{}, {}", self.nx, self.ny),
                "need at least 2 nodes each way",
            ));
        }
        if !self.origin_m.iter().all(|v| v.is_finite()) {
            return Err(CoreError::invalid("origin_m", format!("{:?}", self.origin_m), "must be finite"));
        }
        if self.heights_m.len() != self.nx * self.ny {
            return Err(CoreError::Shape {
                name: "heights_m".into(),
                got: format!("({},)", self.heights_m.len()),
                expected: format!("({},) = nx * ny", self.nx * self.ny),
            });
        }
        if let Some(i) = self.heights_m.iter().position(|h| !h.is_finite()) {
            return Err(CoreError::invalid(format!("heights_m[{i}]"), self.heights_m[i], "must be finite"));
        }
        if self.surface.len() != (self.nx - 1) * (self.ny - 1) {
            return Err(CoreError::Shape {
                name: "surface".into(),
                got: format!("({},)", self.surface.len()),
                expected: format!("({},) = (nx - 1) * (ny - 1)", (self.nx - 1) * (self.ny - 1)),
            });
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let ok = [o.x_m, o.y_m, o.yaw_rad].iter().all(|v| v.is_finite())
                && o.radius_m.is_finite()
                && o.radius_m > 0.0
                && o.length_m.is_finite()
                && o.length_m > 0.0;
            if !ok {
                return Err(CoreError::invalid(
                    format!("obstacles[{i}]"),
                    format!("{o:?}"),
                    "need finite values and positive radius_m, length_m",
                ));
            }
        }
        Ok(())
    }

    /// World extent `[x_min, y_min, x_max, y_max]` (m).
    pub fn bounds_m(&self) -> [f64; 4] {
        let [x0, y0] = self.origin_m;
        [x0, y0, x0 + (self.nx - 1) as f64 * self.cell_m, y0 + (self.ny - 1) as f64 * self.cell_m]
    }

    /// The cell `(ix, iy)` holding world `(x, y)`, or `None` outside the terrain.
    pub fn cell_of(&self, x_m: f64, y_m: f64) -> Option<(usize, usize)> {
        let fx = (x_m - self.origin_m[0]) / self.cell_m;
        let fy = (y_m - self.origin_m[1]) / self.cell_m;
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (ix, iy) = (fx.floor() as usize, fy.floor() as usize);
        (ix < self.nx - 1 && iy < self.ny - 1).then_some((ix, iy))
    }

    /// Surface class at world `(x, y)`; bare ground outside the terrain.
    pub fn surface_at(&self, x_m: f64, y_m: f64) -> SurfaceClass {
        self.cell_of(x_m, y_m).map_or(SurfaceClass::Ground, |(ix, iy)| self.surface[iy * (self.nx - 1) + ix])
    }
}

impl Terrain {
    /// The four node heights `[h(ix, iy), h(ix + 1, iy), h(ix, iy + 1), h(ix + 1, iy + 1)]` of
    /// cell `(ix, iy)` (m); the caller keeps `ix < nx - 1`, `iy < ny - 1`.
    #[inline]
    pub fn cell_corner_heights_m(&self, ix: usize, iy: usize) -> [f64; 4] {
        let k = iy * self.nx + ix;
        let h = &self.heights_m;
        [f64::from(h[k]), f64::from(h[k + 1]), f64::from(h[k + self.nx]), f64::from(h[k + self.nx + 1])]
    }

    /// Ground height at world `(x, y)` (m) on the **triangulated** surface, clamped to the edge
    /// outside the terrain: each cell is split into two triangles along the diagonal from node
    /// `(ix, iy + 1)` to node `(ix + 1, iy)`, exactly as parry's (and so Rapier's) `HeightField`
    /// without zig-zag subdivision splits it, when parry's local x runs along our x and its local
    /// z along our y. This is the surface a collider built from the terrain has and the one the
    /// camera ray-casts; it is the one ground height of afford (physics placement, camera,
    /// heights above ground).
    pub fn surface_height_at(&self, x_m: f64, y_m: f64) -> f64 {
        let fx = ((x_m - self.origin_m[0]) / self.cell_m).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((y_m - self.origin_m[1]) / self.cell_m).clamp(0.0, (self.ny - 1) as f64);
        let ix = (fx.floor() as usize).min(self.nx - 2);
        let iy = (fy.floor() as usize).min(self.ny - 2);
        let (u, v) = (fx - ix as f64, fy - iy as f64);
        let [h00, h10, h01, h11] = self.cell_corner_heights_m(ix, iy);
        if u + v <= 1.0 {
            h00 + (h10 - h00) * u + (h01 - h00) * v
        } else {
            h11 + (h11 - h01) * (u - 1.0) + (h11 - h10) * (v - 1.0)
        }
    }

    /// Centre of an obstacle's solid cylinder in the world (m): a log's axis lies `radius_m`
    /// above the triangulated ground at `(x_m, y_m)`, a tree's centre `length_m / 2` above it.
    pub fn obstacle_center_m(&self, obstacle: &Obstacle) -> [f64; 3] {
        let ground = self.surface_height_at(obstacle.x_m, obstacle.y_m);
        let lift = match obstacle.kind {
            ObstacleKind::Log => obstacle.radius_m,
            ObstacleKind::Tree => 0.5 * obstacle.length_m,
        };
        [obstacle.x_m, obstacle.y_m, ground + lift]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_codes_are_indices_into_all() {
        for (i, class) in SurfaceClass::ALL.into_iter().enumerate() {
            assert_eq!(usize::from(class.code()), i, "{class:?}");
        }
    }

    fn flat(nx: usize, ny: usize) -> Terrain {
        Terrain {
            origin_m: [-1.0, -2.0],
            cell_m: 0.5,
            nx,
            ny,
            heights_m: (0..nx * ny).map(|i| (i % nx) as f32 * 0.1).collect(),
            surface: vec![SurfaceClass::Ground; (nx - 1) * (ny - 1)],
            obstacles: vec![],
            texture_seed: 0,
        }
    }

    #[test]
    fn height_follows_a_planar_ramp_and_clamps() {
        let t = flat(5, 4);
        t.validate().expect("a valid terrain");
        // Heights grow 0.1 m per node along x: 0.2 m per metre, a plane both triangles share.
        assert!((t.surface_height_at(-1.0, -2.0) - 0.0).abs() < 1e-9);
        assert!((t.surface_height_at(-0.75, -1.2) - 0.05).abs() < 1e-6);
        assert!((t.surface_height_at(10.0, -1.0) - 0.4).abs() < 1e-6, "clamped to the edge");
    }

    #[test]
    fn triangulated_height_matches_the_nodes_and_the_split() {
        let mut t = flat(3, 3);
        t.heights_m = vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        // Cell (0, 0) has h00 = 1: the triangle (0,0)-(1,0)-(0,1) carries it, the other is flat
        // (where the bilinear surface is not).
        let (x0, y0) = (t.origin_m[0], t.origin_m[1]);
        assert!((t.surface_height_at(x0, y0) - 1.0).abs() < 1e-12);
        assert!((t.surface_height_at(x0 + 0.25, y0 + 0.1) - 0.3).abs() < 1e-12);
        assert!(t.surface_height_at(x0 + 0.4, y0 + 0.4).abs() < 1e-12);
    }

    #[test]
    fn cells_and_bounds() {
        let t = flat(5, 4);
        assert_eq!(t.bounds_m(), [-1.0, -2.0, 1.0, -0.5]);
        assert_eq!(t.cell_of(-0.9, -1.9), Some((0, 0)));
        assert_eq!(t.cell_of(0.99, -0.51), Some((3, 2)));
        assert_eq!(t.cell_of(1.01, -1.0), None);
        assert_eq!(t.cell_of(f64::NAN, 0.0), None);
    }

    #[test]
    fn bad_sizes_are_refused() {
        let mut t = flat(5, 4);
        t.surface.pop();
        assert!(matches!(t.validate(), Err(CoreError::Shape { .. })));
        let mut t = flat(5, 4);
        t.heights_m[3] = f32::NAN;
        assert!(t.validate().expect_err("an invalid height").to_string().contains("heights_m[3]"));
    }
}
