//! The seed-003 camera: geometry against analytic answers and parry, grass, texture statistics
//! of the patch features, noise, determinism and validation.

use afford_core::camera::testing::{cast_height_field, cast_obstacle};
use afford_core::camera::{Camera, CameraConfig, CameraFrame, PixelClass};
use afford_core::features::patches::{patch_features, PatchConfig, PatchImage};
use afford_core::terrain::{Obstacle, ObstacleKind, SurfaceClass, Terrain};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::{Cylinder, HeightField};
use parry3d_f64::utils::Array2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn terrain(nx: usize, ny: usize, cell_m: f64, heights_m: Vec<f32>, class: SurfaceClass) -> Terrain {
    Terrain {
        origin_m: [-2.0, -0.5 * (ny - 1) as f64 * cell_m],
        cell_m,
        nx,
        ny,
        heights_m,
        surface: vec![class; (nx - 1) * (ny - 1)],
        obstacles: vec![],
        texture_seed: 11,
    }
}

fn flat(class: SurfaceClass) -> Terrain {
    terrain(241, 161, 0.1, vec![0.0; 241 * 161], class)
}

/// Random smooth relief up to about +-0.6 m.
fn relief(rng: &mut ChaCha8Rng, nx: usize, ny: usize, cell_m: f64) -> Terrain {
    let (a, b, c) = (rng.random_range(0.5..2.0), rng.random_range(0.5..2.0), rng.random_range(0.0..6.0));
    let heights = (0..nx * ny)
        .map(|k| {
            let (x, y) = ((k % nx) as f64 * cell_m, (k / nx) as f64 * cell_m);
            (0.3 * (a * x + c).sin() * (b * y).cos() + 0.1 * rng.random_range(-1.0..1.0)) as f32
        })
        .collect();
    terrain(nx, ny, cell_m, heights, SurfaceClass::Ground)
}

fn noiseless() -> CameraConfig {
    CameraConfig {
        disparity_noise_px: 0.0,
        dropout_base: 0.0,
        dropout_far: 0.0,
        dropout_untextured: 0.0,
        ..CameraConfig::default()
    }
}

const POSE: [f64; 6] = [0.0, 0.0, 0.2, 0.0, 0.0, 0.0];

#[test]
fn flat_ground_range_is_the_pinhole_plane_intersection() {
    let mut t = flat(SurfaceClass::Ground);
    t.heights_m.iter_mut().for_each(|h| *h = 0.3);
    let camera = Camera::new(noiseless()).expect("valid input");
    let pose = [0.5, -0.3, 0.4, 0.3, 0.05, -0.04];
    let frame = camera.render(&t, pose, 0).expect("valid input");
    let (o, r) = camera.camera_pose(pose).expect("valid input");
    let [x0, y0, x1, y1] = t.bounds_m();
    let mut checked = 0;
    for (i, dir) in camera.directions().iter().enumerate() {
        let d = afford_core::scanner::rotate(&r, *dir);
        let expected = if d[2] < 0.0 { (0.3 - o[2]) / d[2] } else { f64::INFINITY };
        let p = [o[0] + d[0] * expected, o[1] + d[1] * expected];
        let inside = p[0] > x0 && p[0] < x1 && p[1] > y0 && p[1] < y1;
        if expected <= 12.0 && inside {
            assert!(frame.valid[i], "pixel {i} should see the ground at {expected} m");
            assert!((f64::from(frame.range_m[i]) - expected).abs() < 1e-4 * expected.max(1.0), "pixel {i}");
            assert!(frame.height_above_ground_m[i].abs() < 1e-4);
            assert_eq!(frame.truth_class[i], PixelClass::Ground.code());
            checked += 1;
        } else if expected > 12.5 || !expected.is_finite() {
            assert!(!frame.valid[i] && frame.range_m[i].is_nan());
        }
    }
    assert!(checked > 20_000, "{checked}");
}

/// parry's HeightField of `t` (local x = our x, local z = our y, local y = up), and the centre
/// offset of its local frame.
fn parry_field(t: &Terrain) -> (HeightField, [f64; 2]) {
    let mut data = Vec::with_capacity(t.nx * t.ny);
    for ix in 0..t.nx {
        for iy in 0..t.ny {
            data.push(f64::from(t.heights_m[iy * t.nx + ix]));
        }
    }
    let [x0, y0, x1, y1] = t.bounds_m();
    let field = HeightField::new(Array2::new(t.ny, t.nx, data), Vector::new(x1 - x0, 1.0, y1 - y0));
    (field, [0.5 * (x0 + x1), 0.5 * (y0 + y1)])
}

#[test]
fn height_field_dda_agrees_with_parry_on_random_rays() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut hits, mut worst) = (0, 0.0f64);
    for trial in 0..4 {
        let (nx, ny, cell) = [(40, 30, 0.37), (241, 161, 0.1), (9, 70, 0.25), (2, 2, 3.0)][trial];
        let t = relief(&mut rng, nx, ny, cell);
        let (field, [cx, cy]) = parry_field(&t);
        let [x0, y0, x1, y1] = t.bounds_m();
        for _ in 0..3000 {
            let x = rng.random_range(x0 - 1.0..x1 + 1.0);
            let y = rng.random_range(y0 - 1.0..y1 + 1.0);
            let z = t.surface_height_at(x, y) + rng.random_range(0.05..3.0);
            let mut d: [f64; 3] =
                [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-0.8..0.15)];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            d.iter_mut().for_each(|v| *v /= n);
            let t_max = rng.random_range(1.0..30.0);
            let ours = cast_height_field(&t, [x, y, z], d, t_max);
            let ray = Ray::new(Vector::new(x - cx, z, y - cy), Vector::new(d[0], d[2], d[1]));
            let theirs = field.cast_local_ray(&ray, t_max, true);
            match (ours, theirs) {
                (None, None) => {}
                (Some((a, ground)), Some(b)) => {
                    assert!(ground);
                    worst = worst.max((a - b).abs());
                    assert!((a - b).abs() < 1e-6, "trial {trial}: ours {a}, parry {b}, ray {:?} {d:?}", [x, y, z]);
                    hits += 1;
                }
                (a, b) => panic!("trial {trial}: ours {a:?}, parry {b:?}, ray {:?} {d:?} t_max {t_max}", [x, y, z]),
            }
        }
    }
    assert!(hits > 3000, "{hits}");
    eprintln!("height field: {hits} hits agree with parry, worst |dt| = {worst:e} m");
}

#[test]
fn obstacle_casts_agree_with_parry_cylinders() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut t = relief(&mut rng, 60, 60, 0.2);
    for k in 0..20 {
        let kind = if k % 2 == 0 { ObstacleKind::Log } else { ObstacleKind::Tree };
        t.obstacles.push(Obstacle {
            kind,
            x_m: rng.random_range(0.0..8.0),
            y_m: rng.random_range(-4.0..4.0),
            yaw_rad: rng.random_range(-3.2..3.2),
            radius_m: rng.random_range(0.05..0.4),
            length_m: rng.random_range(0.3..3.0),
        });
    }
    let mut hits = 0;
    for (k, o) in t.obstacles.iter().enumerate() {
        let c = t.obstacle_center_m(o);
        let rotation = match o.kind {
            ObstacleKind::Tree => Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2),
            ObstacleKind::Log => Rotation::from_rotation_z(o.yaw_rad - std::f64::consts::FRAC_PI_2),
        };
        let pose = Pose::from_parts(Vector::new(c[0], c[1], c[2]), rotation);
        let shape = Cylinder::new(0.5 * o.length_m, o.radius_m);
        for _ in 0..300 {
            let from = [c[0] + rng.random_range(-5.0..5.0), c[1] + rng.random_range(-5.0..5.0), c[2] + 2.0];
            let to = [
                c[0] + rng.random_range(-1.0..1.0) * o.length_m,
                c[1] + rng.random_range(-1.0..1.0) * o.length_m,
                c[2] + rng.random_range(-1.0..1.0),
            ];
            let mut d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            d.iter_mut().for_each(|v| *v /= n);
            let ours = cast_obstacle(&t, k, from, d);
            let ray = Ray::new(Vector::new(from[0], from[1], from[2]), Vector::new(d[0], d[1], d[2]));
            match shape.cast_ray(&pose, &ray, 100.0, true) {
                Some(b) => {
                    assert!((ours - b).abs() < 1e-6, "obstacle {k}: ours {ours}, parry {b}");
                    hits += 1;
                }
                None => assert!(ours.is_infinite() || ours > 100.0, "obstacle {k}: ours {ours}, parry misses"),
            }
        }
    }
    assert!(hits > 500, "{hits}");
}

/// Flat ground with a band of `class` for x in [3, 7] m.
fn band(class: SurfaceClass) -> Terrain {
    let mut t = flat(SurfaceClass::Ground);
    for iy in 0..t.ny - 1 {
        for ix in 0..t.nx - 1 {
            let x = t.origin_m[0] + (ix as f64 + 0.5) * t.cell_m;
            if (3.0..7.0).contains(&x) {
                t.surface[iy * (t.nx - 1) + ix] = class;
            }
        }
    }
    t
}

#[test]
fn grass_returns_look_like_tall_structure() {
    let camera = Camera::new(CameraConfig::default()).expect("valid input");
    for class in [SurfaceClass::TallGrass, SurfaceClass::DenseGrass] {
        let frame = camera.render(&band(class), POSE, 0).expect("valid input");
        let code = if class == SurfaceClass::TallGrass { PixelClass::TallGrass } else { PixelClass::DenseGrass };
        let heights: Vec<f32> = (0..frame.grey.len())
            .filter(|&i| frame.valid[i] && frame.truth_class[i] == code.code())
            .map(|i| frame.height_above_ground_m[i])
            .collect();
        assert!(heights.len() > 3000, "{class:?}: {} grass returns", heights.len());
        let tall = heights.iter().filter(|&&h| h > 0.3).count() as f64 / heights.len() as f64;
        let top = heights.iter().copied().fold(f32::MIN, f32::max);
        eprintln!("{class:?}: {} returns, {:.2} above 0.3 m, highest {top:.2} m", heights.len(), tall);
        assert!(tall > 0.5, "{class:?}: only {tall} of the grass returns are above 0.3 m");
        assert!(top > 0.6 && top < 0.95, "{top}");
    }
}

fn chi2(a: &[f64], b: &[f64]) -> f64 {
    0.5 * a.iter().zip(b).map(|(x, y)| if x + y > 0.0 { (x - y).powi(2) / (x + y) } else { 0.0 }).sum::<f64>()
}

/// Mean texture histogram of the patches of `frame` whose pixels are at least 80 % `class`.
fn class_histogram(frame: &CameraFrame, class: PixelClass) -> (Vec<f64>, usize) {
    let image = PatchImage {
        height: frame.height,
        width: frame.width,
        points: &frame.points_m,
        valid: &frame.valid,
        grey: &frame.grey,
        heights: Some(&frame.height_above_ground_m),
    };
    let config = PatchConfig { min_valid_fraction: 0.0, ..PatchConfig::default() };
    let out = patch_features(&image, &config).expect("valid input");
    let g = out.grid;
    let mut sum = vec![0.0; 8];
    let mut n = 0;
    for (f, (&r, &c)) in out.features.iter().zip(out.patch_rows.iter().zip(&out.patch_cols)) {
        let (r0, c0) = (g.row_offset + r as usize * 12, g.col_offset + c as usize * 12);
        let same = (r0..r0 + 12)
            .flat_map(|row| (c0..c0 + 12).map(move |col| row * frame.width + col))
            .filter(|&i| frame.truth_class[i] == class.code())
            .count();
        if same * 10 >= 144 * 8 {
            sum.iter_mut().zip(&f[5..]).for_each(|(s, v)| *s += f64::from(*v));
            n += 1;
        }
    }
    sum.iter_mut().for_each(|s| *s /= n.max(1) as f64);
    (sum, n)
}

fn class_scene(class: PixelClass, variant: usize) -> Terrain {
    let v = variant as f64;
    match class {
        PixelClass::Ground => flat(SurfaceClass::Ground),
        PixelClass::TallGrass => flat(SurfaceClass::TallGrass),
        PixelClass::DenseGrass => flat(SurfaceClass::DenseGrass),
        PixelClass::Log => {
            let mut t = flat(SurfaceClass::Ground);
            for k in 0..12 {
                t.obstacles.push(Obstacle {
                    kind: ObstacleKind::Log,
                    x_m: 2.0 + 0.4 * k as f64 + 0.1 * v,
                    y_m: 0.0,
                    yaw_rad: std::f64::consts::FRAC_PI_2 + 0.05 * v,
                    radius_m: 0.15 + 0.03 * (k % 3) as f64,
                    length_m: 8.0,
                });
            }
            t
        }
        PixelClass::Tree => {
            let mut t = flat(SurfaceClass::Ground);
            for k in 0..40 {
                t.obstacles.push(Obstacle {
                    kind: ObstacleKind::Tree,
                    x_m: 2.0 + 0.4 * (k / 8) as f64 + 0.1 * v,
                    y_m: -2.4 + 0.6 * (k % 8) as f64 + 0.2 * (k / 8 % 2) as f64,
                    yaw_rad: 0.0,
                    radius_m: 0.12 + 0.02 * (k % 3) as f64,
                    length_m: 4.0,
                });
            }
            t
        }
        PixelClass::Sky => unreachable!(),
    }
}

#[test]
fn texture_histograms_separate_the_classes_but_barely_the_grasses() {
    let camera = Camera::new(CameraConfig::default()).expect("valid input");
    let classes =
        [PixelClass::Ground, PixelClass::TallGrass, PixelClass::DenseGrass, PixelClass::Log, PixelClass::Tree];
    let mut means = Vec::new();
    let mut within: f64 = 0.0;
    let mut grass_within: f64 = 0.0;
    for class in classes {
        let mut hists = Vec::new();
        for variant in 0..2 {
            let pose = [0.3 * variant as f64, 0.5 * variant as f64, 0.2, 0.1 * variant as f64, 0.0, 0.0];
            let frame = camera.render(&class_scene(class, variant), pose, variant as u64).expect("valid input");
            let (h, n) = class_histogram(&frame, class);
            assert!(n >= 20, "{class:?}: only {n} patches");
            eprintln!(
                "{:>11} v{variant} n={n:3} {}",
                class.name(),
                h.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(" ")
            );
            hists.push(h);
        }
        within = within.max(chi2(&hists[0], &hists[1]));
        if matches!(class, PixelClass::TallGrass | PixelClass::DenseGrass) {
            grass_within = grass_within.max(chi2(&hists[0], &hists[1]));
        }
        means.push(hists.iter().fold(vec![0.0; 8], |acc, h| acc.iter().zip(h).map(|(a, b)| a + 0.5 * b).collect()));
    }
    let mut between = f64::INFINITY;
    for i in 0..classes.len() {
        for j in i + 1..classes.len() {
            let d = chi2(&means[i], &means[j]);
            eprintln!("chi2({}, {}) = {d:.4}", classes[i].name(), classes[j].name());
            if (i, j) != (1, 2) {
                between = between.min(d);
            }
        }
    }
    let grasses = chi2(&means[1], &means[2]);
    eprintln!("within-class spread (max) {within:.4} (grasses {grass_within:.4}), smallest between-class {between:.4}, tall vs dense {grasses:.4}");
    assert!(between > 4.0 * within, "between {between} vs within {within}");
    assert!(grasses < between, "tall vs dense grass {grasses} should be the hardest pair (< {between})");
    assert!(
        grasses > 2.0 * grass_within,
        "tall and dense grass should still differ a little ({grasses} vs {grass_within})"
    );
}

#[test]
fn noise_grows_with_range() {
    let t = flat(SurfaceClass::Ground);
    let clean = Camera::new(CameraConfig { disparity_noise_px: 0.0, ..CameraConfig::default() }).expect("valid input");
    let noisy = Camera::new(CameraConfig::default()).expect("valid input");
    let (a, b) = (clean.render(&t, POSE, 4).expect("valid input"), noisy.render(&t, POSE, 4).expect("valid input"));
    assert_eq!(a.valid, b.valid, "dropouts do not depend on the noise level");
    let (mut near, mut far) = (Vec::new(), Vec::new());
    for i in 0..a.valid.len() {
        if a.valid[i] {
            let (r, e) = (a.range_m[i], f64::from(b.range_m[i] - a.range_m[i]));
            if r < 2.5 {
                near.push(e);
            } else if r > 7.0 {
                far.push(e);
            }
        }
    }
    let rms = |v: &[f64]| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt();
    let (n, f) = (rms(&near), rms(&far));
    eprintln!("range noise rms: {n:.4} m below 2.5 m ({} px), {f:.4} m beyond 7 m ({} px)", near.len(), far.len());
    assert!(n > 0.001 && n < 0.03, "{n}");
    assert!(f > 5.0 * n, "{f} vs {n}");
    // Far pixels drop out more often.
    let dropout = |lo: f32, hi: f32| {
        let all: Vec<usize> =
            (0..a.valid.len()).filter(|&i| clean_range(&clean, &t, i).is_some_and(|r| r >= lo && r < hi)).collect();
        all.iter().filter(|&&i| !a.valid[i]).count() as f64 / all.len() as f64
    };
    let (dn, df) = (dropout(0.0, 3.0), dropout(9.0, 12.0));
    eprintln!("dropout: {dn:.3} below 3 m, {df:.3} at 9-12 m");
    assert!(df > dn + 0.1);
}

/// The noiseless, dropout-free range of pixel `i`.
fn clean_range(_camera: &Camera, t: &Terrain, i: usize) -> Option<f32> {
    thread_local! {
        static FRAME: std::cell::RefCell<Option<CameraFrame>> = const { std::cell::RefCell::new(None) };
    }
    FRAME.with(|f| {
        let mut f = f.borrow_mut();
        let frame = f.get_or_insert_with(|| {
            Camera::new(noiseless()).expect("valid input").render(t, POSE, 4).expect("valid input")
        });
        frame.valid[i].then_some(frame.range_m[i])
    })
}

#[test]
fn frames_repeat_bit_identically_at_any_thread_count() {
    let mut t = band(SurfaceClass::TallGrass);
    t.obstacles.push(Obstacle {
        kind: ObstacleKind::Log,
        x_m: 2.0,
        y_m: 0.5,
        yaw_rad: 1.0,
        radius_m: 0.2,
        length_m: 2.0,
    });
    t.obstacles.push(Obstacle {
        kind: ObstacleKind::Tree,
        x_m: 4.0,
        y_m: -1.0,
        yaw_rad: 0.0,
        radius_m: 0.15,
        length_m: 3.0,
    });
    let camera = Camera::new(CameraConfig { seed: 9, ..CameraConfig::default() }).expect("valid input");
    let run = |threads: usize, frame: u64| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("valid input");
        pool.install(|| camera.render(&t, POSE, frame).expect("valid input"))
    };
    let bits = |f: &CameraFrame| -> Vec<u32> {
        f.points_m
            .iter()
            .flatten()
            .chain(&f.range_m)
            .chain(&f.grey)
            .chain(&f.height_above_ground_m)
            .map(|v| v.to_bits())
            .collect()
    };
    let (one, two, again) = (run(1, 3), run(2, 3), run(2, 3));
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(bits(&one), bits(&again));
    assert_eq!((one.valid.clone(), one.truth_class.clone()), (two.valid.clone(), two.truth_class.clone()));
    let other = run(2, 4);
    assert_ne!(bits(&one), bits(&other), "another frame index draws other noise");
    assert_eq!(one.grey, other.grey, "texture and grass depend on the world only");
    assert_eq!(one.truth_class, other.truth_class);
}

#[test]
fn bad_values_are_refused_by_name() {
    let check = |config: CameraConfig, name: &str| {
        let e = Camera::new(config).expect_err("refused").to_string();
        assert!(e.contains(name), "{e}");
    };
    let d = CameraConfig::default();
    check(CameraConfig { width: 0, ..d }, "width");
    check(CameraConfig { h_fov_rad: f64::NAN, ..d }, "h_fov_rad");
    check(CameraConfig { h_fov_rad: 3.0, ..d }, "h_fov_rad");
    check(CameraConfig { mount_pitch_down_rad: 2.0, ..d }, "mount_pitch_down_rad");
    check(CameraConfig { max_range_m: -1.0, ..d }, "max_range_m");
    check(CameraConfig { render_range_m: 5.0, ..d }, "render_range_m");
    check(CameraConfig { dropout_base: 1.5, ..d }, "dropout_base");
    check(CameraConfig { disparity_noise_px: -0.1, ..d }, "disparity_noise_px");
    check(CameraConfig { baseline_m: 0.0, ..d }, "baseline_m");
    let camera = Camera::new(d).expect("valid input");
    let t = flat(SurfaceClass::Ground);
    let e = camera.render(&t, [0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0], 0).expect_err("refused").to_string();
    assert!(e.contains("robot_pose[3] (yaw)"), "{e}");
    let e = camera.render(&t, [0.0, 0.0, 0.0, 0.0, 2.0, 0.0], 0).expect_err("refused").to_string();
    assert!(e.contains("robot_pose[4] (pitch)"), "{e}");
    let mut bad = t.clone();
    bad.heights_m[5] = f32::INFINITY;
    assert!(camera.render(&bad, POSE, 0).expect_err("refused").to_string().contains("heights_m[5]"));
}

#[test]
fn every_pixel_is_the_nearest_of_all_casts() {
    // The obstacle pre-filter and the composition of casts against brute force: every obstacle
    // and the height field cast for every pixel.
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut t = relief(&mut rng, 121, 81, 0.1);
    for iy in 0..t.ny - 1 {
        for ix in 0..t.nx - 1 {
            t.surface[iy * (t.nx - 1) + ix] = SurfaceClass::ALL[(ix / 20 + iy / 20) % 3];
        }
    }
    for k in 0..25 {
        t.obstacles.push(Obstacle {
            kind: if k % 2 == 0 { ObstacleKind::Log } else { ObstacleKind::Tree },
            x_m: rng.random_range(-1.5..9.0),
            y_m: rng.random_range(-3.5..3.5),
            yaw_rad: rng.random_range(-3.2..3.2),
            radius_m: rng.random_range(0.05..0.3),
            length_m: rng.random_range(0.5..3.0),
        });
    }
    let camera = Camera::new(noiseless()).expect("config");
    let pose = [-1.0, 0.3, 0.1, 0.2, -0.05, 0.03];
    let frame = camera.render(&t, pose, 0).expect("render");
    let (o, r) = camera.camera_pose(pose).expect("pose");
    let mut obstacle_pixels = 0;
    for (i, dir) in camera.directions().iter().enumerate() {
        let d = afford_core::scanner::rotate(&r, *dir);
        let (mut best, mut class) = (40.0, PixelClass::Sky);
        for (k, ob) in t.obstacles.iter().enumerate() {
            let tk = cast_obstacle(&t, k, o, d);
            if tk < best {
                best = tk;
                class = if ob.kind == ObstacleKind::Log { PixelClass::Log } else { PixelClass::Tree };
            }
        }
        if let Some((tf, ground)) = cast_height_field(&t, o, d, best) {
            best = tf;
            class = if ground { PixelClass::Ground } else { PixelClass::TallGrass };
        }
        let got = frame.truth_class[i];
        match class {
            PixelClass::TallGrass => assert!(got == 1 || got == 2, "pixel {i}: {got}"),
            c => assert_eq!(got, c.code(), "pixel {i}"),
        }
        if matches!(class, PixelClass::Log | PixelClass::Tree) {
            obstacle_pixels += 1;
        }
        if best <= 12.0 {
            assert!((f64::from(frame.range_m[i]) - best).abs() < 1e-4 * best.max(1.0), "pixel {i}");
        }
    }
    assert!(obstacle_pixels > 1000, "{obstacle_pixels}");
}
