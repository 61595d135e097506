//! The reference path: one parry ray per pixel through a BVH of the scene's classic primitives
//! (box, sphere, cylinder), plus the ground half-space; the other shapes through the geometry
//! core's parry reference casts ([`crate::geometry::CastScene::cast_part_reference`]). Slow and
//! obviously right; the fast path is tested against it.

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::{HalfSpace, SharedShape};
use rayon::prelude::*;

use super::fast::ImageOut;
use super::range_image::{OBJECT_INDEX_GROUND, OBJECT_INDEX_NOTHING};
use super::{PixelRect, RobotPose, ScannerConfig};
use crate::geometry::CastScene;
use crate::scene::Scene;

pub(crate) fn scan_reference(
    config: &ScannerConfig,
    scene: &Scene,
    pose: &RobotPose,
    origin: [f64; 3],
    rects: &[PixelRect],
    out: ImageOut<'_>,
) {
    let classic: Vec<usize> = (0..scene.len()).filter(|&i| scene.objects()[i].shape.is_classic()).collect();
    let shapes: Vec<(Pose, SharedShape)> =
        classic.iter().map(|&i| (scene.objects()[i].parry_pose(), scene.objects()[i].parry_shape())).collect();
    let cast_scene = CastScene::new(scene);
    let general: Vec<usize> = (0..cast_scene.parts().len())
        .filter(|&p| !scene.objects()[cast_scene.parts()[p].object].shape.is_classic())
        .collect();
    let aabbs: Vec<Aabb> = shapes.iter().map(|(pose, shape)| shape.compute_aabb(pose)).collect();
    let bvh = Bvh::from_leaves(BvhBuildStrategy::default(), &aabbs);
    let ground = HalfSpace::new(Vector::Z);
    let ground_pose = Pose::IDENTITY;
    let (sin_yaw, cos_yaw) = pose.yaw.sin_cos();
    let ray_origin = Vector::new(origin[0], origin[1], origin[2]);
    let w = config.width;
    let rows = out
        .ranges
        .par_chunks_mut(w)
        .zip(out.hit.par_chunks_mut(w))
        .zip(out.object_index.par_chunks_mut(w))
        .zip(out.scanned.par_chunks_mut(w));
    rows.enumerate().for_each(|(r, (((ranges, hit), object_index), scanned))| {
        let (sp, cp) = config.row_pitch_rad(r).sin_cos();
        for rect in rects.iter().filter(|rect| rect.row0 <= r && r < rect.row1) {
            for c in rect.col0..rect.col1 {
                let (sy, cy) = config.col_yaw_rad(c).sin_cos();
                let (lx, ly) = (cp * cy, cp * sy);
                let dir = Vector::new(cos_yaw * lx - sin_yaw * ly, sin_yaw * lx + cos_yaw * ly, sp);
                let ray = Ray::new(ray_origin, dir);
                let mut best = (f64::INFINITY, OBJECT_INDEX_NOTHING);
                if let Some(t) = ground.cast_ray(&ground_pose, &ray, config.max_range_m, true) {
                    best = (t, OBJECT_INDEX_GROUND);
                }
                let object_hit = bvh.cast_ray(&ray, config.max_range_m, |leaf, best_so_far| {
                    let (pose, shape) = &shapes[leaf as usize];
                    shape.cast_ray(pose, &ray, best_so_far, true)
                });
                if let Some((leaf, t)) = object_hit {
                    if t < best.0 {
                        best = (t, classic[leaf as usize] as i32);
                    }
                }
                let o = [origin[0], origin[1], origin[2]];
                for &p in &general {
                    if let Some(h) = cast_scene.cast_part_reference(p, o, [dir.x, dir.y, dir.z]) {
                        if h.t_m < best.0 && h.t_m <= config.max_range_m {
                            best = (h.t_m, h.object as i32);
                        }
                    }
                }
                let is_hit = best.0.is_finite();
                ranges[c] = if is_hit { best.0 as f32 } else { config.max_range_m as f32 };
                (hit[c], object_index[c], scanned[c]) = (is_hit, best.1, true);
            }
        }
    });
}
