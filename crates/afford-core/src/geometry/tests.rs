//! The fast (analytic) and reference (parry) casts agree on random scenes and rays.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::primitive::{norm, normalized};
use super::{CastScene, Primitive};
use crate::scanner::{rotate_inverse, Rotation3};
use crate::scene::{Scene, SceneObject, Shape};

/// Distance (m) from a local surface point to the nearest edge of the primitive's faces;
/// infinity for smooth primitives.
fn edge_margin(primitive: &Primitive, p: [f64; 3]) -> f64 {
    let rho = p[0].hypot(p[1]);
    // Of several candidate surfaces, the one the point lies on is the nearest.
    let on = |candidates: &[(f64, f64)]| {
        candidates.iter().min_by(|a, b| a.0.abs().total_cmp(&b.0.abs())).map_or(f64::INFINITY, |c| c.1)
    };
    match *primitive {
        Primitive::Sphere { .. } | Primitive::Ellipsoid { .. } | Primitive::Capsule { .. } => f64::INFINITY,
        Primitive::HollowCylinder { outer_radius_m: r, inner_radius_m: ri, half_height_m: h, floor_z_m: f } => on(&[
            (rho - r, h - p[2].abs()),
            (p[2] + h, r - rho),
            (p[2] - h, (r - rho).min(rho - ri)),
            (rho - ri, (h - p[2]).min(p[2] - f)),
            (p[2] - f, ri - rho),
        ]),
        Primitive::Frustum { bottom_radius_m: rb, top_radius_m: rt, half_height_m: h } => {
            let r_at = 0.5 * (rb + rt) + (rt - rb) / (2.0 * h) * p[2];
            on(&[(rho - r_at, h - p[2].abs()), (p[2] + h, rb - rho), (p[2] - h, rt - rho)])
        }
        Primitive::Box { half_m } => {
            // Sorted distances to the three face pairs: the smallest is the face hit, the next
            // its nearest edge.
            let mut gaps = [half_m[0] - p[0].abs(), half_m[1] - p[1].abs(), half_m[2] - p[2].abs()];
            gaps.sort_by(f64::total_cmp);
            gaps[1]
        }
        Primitive::Cylinder { radius_m, half_length_m } => {
            let (side, cap) = (radius_m - p[0].hypot(p[1]), half_length_m - p[2].abs());
            // On the side the rim is `cap` away, on a cap `side` away.
            if side.abs() < cap.abs() {
                cap
            } else {
                side
            }
        }
    }
}

fn random_shape(rng: &mut ChaCha8Rng) -> Shape {
    match rng.random_range(0..10) {
        0 => {
            Shape::Box { size: [rng.random_range(0.05..1.0), rng.random_range(0.05..1.0), rng.random_range(0.05..1.0)] }
        }
        1 => Shape::Sphere { radius: rng.random_range(0.03..0.6) },
        k @ (2 | 3) => {
            Shape::Cylinder { radius: rng.random_range(0.03..0.5), length: rng.random_range(0.05..1.2), lying: k == 3 }
        }
        4 => Shape::Ellipsoid {
            semi_axes: [rng.random_range(0.03..0.5), rng.random_range(0.03..0.5), rng.random_range(0.03..0.5)],
        },
        k @ (5 | 6) => {
            let radius = rng.random_range(0.03..0.4);
            Shape::Capsule { radius, length: 2.0 * radius + rng.random_range(0.0..0.8), lying: k == 6 }
        }
        7 => {
            let outer_radius = rng.random_range(0.03..0.5);
            let height = rng.random_range(0.05..0.8);
            Shape::HollowCylinder {
                outer_radius,
                height,
                wall_thickness: outer_radius * rng.random_range(0.05..0.9),
                bottom_thickness: height * rng.random_range(0.05..0.9),
            }
        }
        _ => {
            // Either end may be the wider one, or a point (a cone).
            let (mut bottom, mut top): (f64, f64) = (rng.random_range(0.02..0.5), rng.random_range(0.0..0.5));
            if rng.random_bool(0.5) {
                std::mem::swap(&mut bottom, &mut top);
            }
            if (bottom - top).abs() < 1e-3 {
                top = 0.0;
            }
            Shape::Frustum { bottom_radius: bottom, top_radius: top, height: rng.random_range(0.05..0.8) }
        }
    }
}

fn random_object(rng: &mut ChaCha8Rng) -> SceneObject {
    let shape = if rng.random_bool(0.2) {
        // A compound of tilted parts around its origin.
        let n = rng.random_range(1..4);
        let parts = (0..n)
            .map(|_| {
                SceneObject::new(
                    random_shape(rng),
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-4.0..4.0),
                )
                .at_height(rng.random_range(-0.2..0.3))
                .tilted(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0))
            })
            .collect();
        Shape::Compound { parts }
    } else {
        random_shape(rng)
    };
    SceneObject::new(shape, rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5), rng.random_range(-4.0..4.0))
        .at_height(rng.random_range(0.0..1.0))
}

/// A unit vector uniformly on the sphere.
fn random_unit(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let v = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let n = norm(v);
        if n > 0.1 && n <= 1.0 {
            return normalized(v);
        }
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Compares both paths on every ray of a `side x side` grid from a random 6-DoF viewpoint
/// looking at the scene; returns the number of hits.
fn compare(scene: &Scene, rng: &mut ChaCha8Rng, side: usize) -> usize {
    let cast = CastScene::new(scene);
    let origin = {
        let u = random_unit(rng);
        let r = rng.random_range(3.5..6.0);
        [u[0] * r, u[1] * r, u[2] * r + 0.5]
    };
    // A camera frame looking at the scene centre, rolled at random.
    let forward = normalized([-origin[0], -origin[1], 0.5 - origin[2]]);
    let side_axis = normalized(cross(forward, random_unit(rng)));
    let up = cross(side_axis, forward);
    let fov = rng.random_range(0.3..0.8);
    let mut hits = 0;
    for i in 0..side {
        for j in 0..side {
            let (a, b) = ((i as f64 + 0.5) / side as f64 - 0.5, (j as f64 + 0.5) / side as f64 - 0.5);
            let (a, b) = (a * fov, b * fov);
            let dir = normalized([
                forward[0] + a * side_axis[0] + b * up[0],
                forward[1] + a * side_axis[1] + b * up[1],
                forward[2] + a * side_axis[2] + b * up[2],
            ]);
            let (fast, reference) = (cast.cast(origin, dir), cast.cast_reference(origin, dir));
            match (fast, reference) {
                (None, None) => {}
                (Some(f), Some(r)) => {
                    hits += 1;
                    assert!((f.t_m - r.t_m).abs() <= 1e-4, "t {} vs {} ({f:?} {r:?})", f.t_m, r.t_m);
                    // Parry's surface point lies in the box the renderer's screen bounds project.
                    let he = cast.parts()[r.part].primitive.half_extents_m();
                    assert!(
                        (0..3).all(|k| r.point_local[k].abs() <= he[k] + 1e-6),
                        "{:?} outside the half extents {he:?} of {:?}",
                        r.point_local,
                        cast.parts()[r.part].primitive
                    );
                    if f.part != r.part {
                        // Two parts at the same distance (touching): either is right.
                        continue;
                    }
                    let part = &cast.parts()[f.part];
                    if edge_margin(&part.primitive, f.point_local) > 1e-4 {
                        let dn = norm([
                            f.normal_world[0] - r.normal_world[0],
                            f.normal_world[1] - r.normal_world[1],
                            f.normal_world[2] - r.normal_world[2],
                        ]);
                        assert!(
                            dn <= 1e-6,
                            "normals {:?} vs {:?} ({f:?} {:?})",
                            f.normal_world,
                            r.normal_world,
                            part.primitive
                        );
                    }
                    let dl = norm([
                        f.point_local[0] - r.point_local[0],
                        f.point_local[1] - r.point_local[1],
                        f.point_local[2] - r.point_local[2],
                    ]);
                    assert!(dl <= 1e-4, "local points {:?} vs {:?}", f.point_local, r.point_local);
                    assert!(super::primitive::dot(f.normal_world, dir) <= 1e-12, "the normal faces the ray");
                }
                (f, r) => panic!("hit / miss differ: fast {f:?}, reference {r:?}, ray {origin:?} {dir:?}"),
            }
        }
    }
    hits
}

#[test]
fn fast_and_reference_agree_on_a_thousand_random_scenes() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut hits = 0;
    for _ in 0..1000 {
        let n = rng.random_range(1..6);
        let objects: Vec<_> = (0..n).map(|_| random_object(&mut rng)).collect();
        // Overlaps do not matter to a ray cast; physics-style scenes skip that check.
        let scene = Scene::from_physics(objects).expect("valid objects");
        hits += compare(&scene, &mut rng, 20);
    }
    assert!(hits > 40_000, "too few hits to mean anything: {hits}");
}

#[test]
fn a_mug_is_one_object_of_two_parts_and_its_cavity_is_seen_from_above() {
    use crate::scene::Appearance;
    let white = Appearance::uniform([0.9, 0.9, 0.9]);
    let red = Appearance::uniform([0.8, 0.1, 0.1]);
    // A cup 10 cm tall, 4 cm outer radius, 5 mm wall, 8 mm bottom; a handle standing sideways
    // (a lying capsule pitched upright) 5.5 cm off its axis.
    let cup = SceneObject::new(
        Shape::HollowCylinder { outer_radius: 0.04, height: 0.1, wall_thickness: 0.005, bottom_thickness: 0.008 },
        0.0,
        0.0,
        0.0,
    )
    .with_appearance(white);
    let handle = SceneObject::new(Shape::Capsule { radius: 0.006, length: 0.06, lying: true }, 0.052, 0.0, 0.0)
        .at_height(0.05 - 0.006)
        .tilted(std::f64::consts::FRAC_PI_2, 0.0)
        .with_appearance(red);
    let table = SceneObject::new(Shape::Box { size: [1.0, 0.6, 0.04] }, 1.0, 0.0, 0.0).at_height(0.71).with_fixed(true);
    let mug = SceneObject::new(Shape::Compound { parts: vec![cup, handle] }, 1.0, 0.0, 0.3).at_height(0.75);
    let scene = Scene::new(vec![table, mug]).expect("the mug rests on the table");
    let cast = CastScene::new(&scene);
    assert_eq!(cast.parts().iter().map(|p| (p.object, p.part_in_object)).collect::<Vec<_>>(), [(0, 0), (1, 0), (1, 1)]);
    // Straight down into the cup: through the opening onto its floor at 0.75 + 0.008.
    let down = [0.0, 0.0, -1.0];
    let hit = cast.cast([1.0, 0.0, 2.0], down).expect("the floor");
    assert_eq!((hit.object, hit.part), (1, 1));
    assert!((hit.t_m - (2.0 - 0.758)).abs() < 1e-12, "{hit:?}");
    assert!((hit.normal_world[2] - 1.0).abs() < 1e-12);
    assert_eq!(cast.parts()[hit.part].appearance, white);
    // Onto the rim: the wall's top at 0.85.
    let (s, c) = 0.3f64.sin_cos();
    let rim = [1.0 + 0.0375 * c, 0.0375 * s, 2.0];
    let hit = cast.cast(rim, down).expect("the rim");
    assert!((hit.t_m - 1.15).abs() < 1e-12, "{hit:?}");
    // The handle, on the compound's local +x (turned by its yaw 0.3), seen from above.
    let over_handle = [1.0 + 0.052 * c, 0.052 * s, 2.0];
    let hit = cast.cast(over_handle, down).expect("the handle");
    assert_eq!((hit.object, hit.part), (1, 2));
    assert!((hit.t_m - (2.0 - (0.75 + 0.05 + 0.03))).abs() < 1e-9, "{hit:?}");
    assert_eq!(cast.parts()[hit.part].appearance, red);
    // Beside the table: the ground is not a part.
    assert!(cast.cast([3.0, 0.0, 2.0], down).is_none());
    assert_eq!(super::ground_t([3.0, 0.0, 2.0], down), Some(2.0));
}

#[test]
fn parts_carry_object_index_bounds_and_appearance() {
    let grey = crate::scene::Appearance::uniform([0.2, 0.3, 0.4]);
    let scene = Scene::new(vec![
        SceneObject::new(Shape::Sphere { radius: 0.2 }, 1.0, 0.0, 0.0),
        SceneObject::new(Shape::Cylinder { radius: 0.1, length: 0.6, lying: true }, 0.0, 2.0, 0.5)
            .at_height(0.75)
            .with_appearance(grey),
    ])
    .expect("scene");
    let cast = CastScene::new(&scene);
    assert_eq!(cast.parts().len(), 2);
    let p = &cast.parts()[1];
    assert_eq!((p.object, p.appearance), (1, grey));
    assert!((p.bound_center_m[2] - 0.85).abs() < 1e-15);
    // The lying cylinder's local z (its axis) points along its yaw in the world.
    let axis_local = rotate_inverse(&p.rotation as &Rotation3, [0.5f64.cos(), 0.5f64.sin(), 0.0]);
    assert!((axis_local[2] - 1.0).abs() < 1e-12, "{axis_local:?}");
    // Straight down onto the cylinder's top from above: t = 2 - 0.95, normal up.
    let hit = cast.cast([0.0, 2.0, 2.0], [0.0, 0.0, -1.0]).expect("hit");
    assert_eq!(hit.object, 1);
    assert!((hit.t_m - 1.05).abs() < 1e-12 && (hit.normal_world[2] - 1.0).abs() < 1e-12, "{hit:?}");
    assert!(cast.cast([0.0, 2.0, 2.0], [0.0, 0.0, 1.0]).is_none());
}
