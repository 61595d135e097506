//! The traversability features against a naive reference, on canonical and random scenes.

mod common;

use common::{random_scene, standard_scene};
use std::f64::consts::{FRAC_PI_2, PI};

use afford_core::features::traversability::{
    feature_index, feature_info, feature_name, traversability_features, FeatureGroup, FeatureInfo, FEATURES_PER_CELL,
    GRID_COLS, GRID_ROWS, N_BINS, N_FEATURES,
};
use afford_core::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------------------------------------
// The reference: the module docs' definition written out plainly, in f64, with asin and atan2.

/// Normals closer than this to a bin edge may land on either side of it.
const EDGE_MARGIN_RAD: f64 = 1e-6;

/// One cell of the reference.
#[derive(Debug, Default, Clone)]
struct ReferenceCell {
    dist_min: f64,
    dist_max: f64,
    dist_mean: f64,
    /// Normals whose bin is certain, per bin.
    phi: [u32; N_BINS],
    theta: [u32; N_BINS],
    /// Normals within the margin of an edge: the two bins they may land in.
    phi_either: Vec<(usize, usize)>,
    theta_either: Vec<(usize, usize)>,
    normals: u32,
    pixels: usize,
}

/// The bin of `angle` among 18 bins of `width` from `lowest`, and the two bins of the edge it
/// is within the margin of, if any. The latitude's ends are clamped, not edges; the longitude's
/// +-pi is an edge between bins 17 and 0.
fn reference_bin(angle: f64, lowest: f64, width: f64, periodic: bool) -> (usize, Option<(usize, usize)>) {
    let x = (angle - lowest) / width;
    let bin = (x.floor().max(0.0) as usize).min(N_BINS - 1);
    let edge = x.round();
    if (x - edge).abs() * width >= EDGE_MARGIN_RAD {
        return (bin, None);
    }
    let edge = edge as usize;
    if (1..N_BINS).contains(&edge) {
        (bin, Some((edge - 1, edge)))
    } else if periodic {
        (bin, Some((0, N_BINS - 1)))
    } else {
        (bin, None)
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The 900 cells of a fully scanned image, row-major.
fn reference(image: &RangeImage) -> Vec<ReferenceCell> {
    let c = image.config;
    let (h, w) = (c.height / 2, c.width / 2);
    let (ch, cw) = (h / GRID_ROWS, w / GRID_COLS);
    // Downscale: range, validity and point of every downscaled pixel.
    let mut range = vec![0.0_f64; h * w];
    let mut valid = vec![false; h * w];
    let mut point = vec![[0.0_f64; 3]; h * w];
    for r in 0..h {
        let pitch = c.pitch_top_rad - (r as f64 + 0.5) * (c.v_fov_rad / h as f64);
        for col in 0..w {
            let yaw = 0.5 * c.h_fov_rad - (col as f64 + 0.5) * (c.h_fov_rad / w as f64);
            // The 2 x 2 block, summed column by column: (tl + bl) + (tr + br).
            let (mut hit_sum, mut all_sum, mut hits) = (0.0_f64, 0.0_f64, 0);
            for dc in [0, 1] {
                let (top, bottom) = ((2 * r) * c.width + 2 * col + dc, (2 * r + 1) * c.width + 2 * col + dc);
                let (t, b) = (f64::from(image.ranges[top]), f64::from(image.ranges[bottom]));
                let hit = |i: usize, v: f64| if image.hit[i] { v } else { 0.0 };
                all_sum += t + b;
                hit_sum += hit(top, t) + hit(bottom, b);
                hits += u32::from(image.hit[top]) + u32::from(image.hit[bottom]);
            }
            let k = r * w + col;
            range[k] = if hits > 0 { hit_sum / f64::from(hits) } else { all_sum / 4.0 };
            valid[k] = hits > 0;
            let d = [pitch.cos() * yaw.cos(), pitch.cos() * yaw.sin(), pitch.sin()];
            point[k] = [range[k] * d[0], range[k] * d[1], range[k] * d[2]];
        }
    }
    let mut cells = Vec::new();
    for gr in 0..GRID_ROWS {
        for gc in 0..GRID_COLS {
            let mut cell = ReferenceCell {
                dist_min: f64::INFINITY,
                dist_max: f64::NEG_INFINITY,
                pixels: ch * cw,
                ..ReferenceCell::default()
            };
            let mut sum = 0.0;
            let rows = gr * ch..(gr + 1) * ch;
            let cols = gc * cw..(gc + 1) * cw;
            for r in rows.clone() {
                for col in cols.clone() {
                    let k = r * w + col;
                    cell.dist_min = cell.dist_min.min(range[k]);
                    cell.dist_max = cell.dist_max.max(range[k]);
                    sum += range[k];
                    if !valid[k] {
                        continue;
                    }
                    // A neighbour counts if it is valid and in the same cell.
                    let neighbour = |r: Option<usize>, col: Option<usize>| match (r, col) {
                        (Some(r), Some(col)) if rows.contains(&r) && cols.contains(&col) && valid[r * w + col] => {
                            Some(point[r * w + col])
                        }
                        _ => None,
                    };
                    let p = point[k];
                    let difference = |plus: Option<[f64; 3]>, minus: Option<[f64; 3]>| match (plus, minus) {
                        (Some(a), Some(b)) => Some(sub(a, b)),
                        (Some(a), None) => Some(sub(a, p)),
                        (None, Some(b)) => Some(sub(p, b)),
                        (None, None) => None,
                    };
                    let dh = difference(neighbour(Some(r), Some(col + 1)), neighbour(Some(r), col.checked_sub(1)));
                    let dv = difference(neighbour(Some(r + 1), Some(col)), neighbour(r.checked_sub(1), Some(col)));
                    let (Some(dh), Some(dv)) = (dh, dv) else {
                        continue;
                    };
                    let mut n = cross(dh, dv);
                    if dot(n, p) > 0.0 {
                        n = [-n[0], -n[1], -n[2]];
                    }
                    let n2 = dot(n, n);
                    let degenerate = n2 <= 1e-24 * dot(dh, dh) * dot(dv, dv) || n2.is_nan();
                    if degenerate {
                        continue;
                    }
                    cell.normals += 1;
                    let phi = (n[2] / n2.sqrt()).asin();
                    let theta = n[1].atan2(n[0]);
                    match reference_bin(phi, -FRAC_PI_2, PI / 18.0, false) {
                        (_, Some(pair)) => cell.phi_either.push(pair),
                        (bin, None) => cell.phi[bin] += 1,
                    }
                    match reference_bin(theta, -PI, 2.0 * PI / 18.0, true) {
                        (_, Some(pair)) => cell.theta_either.push(pair),
                        (bin, None) => cell.theta[bin] += 1,
                    }
                }
            }
            cell.dist_mean = sum / (ch * cw) as f64;
            cells.push(cell);
        }
    }
    cells
}

/// Counts from a histogram of frequencies.
fn counts(frequencies: &[f32], pixels: usize) -> Vec<u32> {
    frequencies
        .iter()
        .map(|&f| {
            let count = (f64::from(f) * pixels as f64).round();
            assert_eq!(count as f32 / pixels as f32, f, "{f} is not a count / {pixels}");
            count as u32
        })
        .collect()
}

/// A kernel histogram agrees with the reference: certain normals in their bins, near-edge ones
/// in either of theirs.
fn assert_histogram(kernel: &[u32], certain: &[u32; N_BINS], either: &[(usize, usize)], what: &str) {
    let total: u32 = kernel.iter().sum();
    assert_eq!(total as usize, certain.iter().sum::<u32>() as usize + either.len(), "{what}: totals");
    for b in 0..N_BINS {
        let slack = either.iter().filter(|&&(a, c)| a == b || c == b).count() as u32;
        assert!(
            kernel[b] >= certain[b] && kernel[b] <= certain[b] + slack,
            "{what}: bin {b} has {} normals, the reference {} (+{slack} near an edge); kernel {kernel:?}, reference {certain:?}",
            kernel[b],
            certain[b]
        );
    }
}

/// Returns how many normals the image has, after checking every cell against the reference.
fn assert_matches_reference(image: &RangeImage, what: &str) -> (u32, usize) {
    let features = traversability_features(image, None).expect("features");
    assert_eq!(features.len(), N_FEATURES);
    let cells = reference(image);
    let (mut normals, mut near_edges) = (0, 0);
    for (k, cell) in cells.iter().enumerate() {
        let what = format!("{what}, cell ({}, {})", k / GRID_COLS, k % GRID_COLS);
        let block = &features[k * FEATURES_PER_CELL..][..FEATURES_PER_CELL];
        assert_eq!(block[0], cell.dist_min as f32, "{what}: dist_min");
        assert_eq!(block[1], cell.dist_max as f32, "{what}: dist_max");
        assert!(
            (f64::from(block[2]) - cell.dist_mean).abs() <= 1e-6 * cell.dist_mean.abs().max(1.0),
            "{what}: dist_mean {} vs {}",
            block[2],
            cell.dist_mean
        );
        let phi = counts(&block[3..3 + N_BINS], cell.pixels);
        let theta = counts(&block[3 + N_BINS..], cell.pixels);
        assert_histogram(&phi, &cell.phi, &cell.phi_either, &format!("{what}: phi"));
        assert_histogram(&theta, &cell.theta, &cell.theta_either, &format!("{what}: theta"));
        normals += cell.normals;
        near_edges += cell.phi_either.len() + cell.theta_either.len();
    }
    (normals, near_edges)
}

// ---------------------------------------------------------------------------------------------
// Scenes.

fn random_config(rng: &mut ChaCha8Rng) -> ScannerConfig {
    let v_fov = rng.random_range(0.3..PI);
    let top = rng.random_range(-FRAC_PI_2 + v_fov..=FRAC_PI_2);
    let side = |rng: &mut ChaCha8Rng| 60 * rng.random_range(1..=6);
    ScannerConfig {
        width: side(rng),
        height: side(rng),
        h_fov_rad: if rng.random_bool(0.2) { 2.0 * PI } else { rng.random_range(0.3..6.2) },
        v_fov_rad: v_fov,
        pitch_top_rad: top,
        max_range_m: rng.random_range(1.0..12.0),
        mount_forward_m: rng.random_range(-0.3..0.3),
        mount_height_m: rng.random_range(0.05..1.5),
    }
}

fn scan(scene: &Scene, config: ScannerConfig, pose: RobotPose, options: &ScanOptions) -> RangeImage {
    Scanner::new(config).expect("valid config").scan(scene, pose, options).expect("scan")
}

fn phi_of(block: &[f32]) -> &[f32] {
    &block[3..3 + N_BINS]
}

fn theta_of(block: &[f32]) -> &[f32] {
    &block[3 + N_BINS..]
}

/// Cells whose every full-resolution pixel saw object `object`.
fn cells_inside(image: &RangeImage, object: i32) -> Vec<(usize, usize)> {
    let (ch, cw) = (image.height() / GRID_ROWS, image.width() / GRID_COLS);
    let mut cells = Vec::new();
    for r in 0..GRID_ROWS {
        for c in 0..GRID_COLS {
            let inside = (r * ch..(r + 1) * ch)
                .all(|y| (c * cw..(c + 1) * cw).all(|x| image.object_index[y * image.width() + x] == object));
            if inside {
                cells.push((r, c));
            }
        }
    }
    cells
}

// ---------------------------------------------------------------------------------------------
// Tests.

#[test]
fn kernel_equals_the_reference_on_random_scenes() {
    let mut rng = ChaCha8Rng::seed_from_u64(20_261_213);
    let (mut normals, mut near_edges) = (0, 0);
    for case in 0..60 {
        let config = random_config(&mut rng);
        let n = rng.random_range(0..12);
        let scene = random_scene(&mut rng, n);
        let pose =
            RobotPose::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-4.0..4.0));
        let options = ScanOptions {
            noise_std_m: if case % 3 == 0 { 0.01 } else { 0.0 },
            noise_seed: case,
            ..ScanOptions::default()
        };
        let image = scan(&scene, config, pose, &options);
        let (n, e) = assert_matches_reference(&image, &format!("case {case} ({config:?}, {pose:?})"));
        normals += n;
        near_edges += e;
    }
    assert!(normals > 200_000, "only {normals} normals compared");
    // The margin must not hide the comparison.
    assert!(near_edges * 20 < normals as usize, "{near_edges} of {normals} normals near an edge");
}

#[test]
fn kernel_equals_the_reference_on_the_standard_scene() {
    let scene = standard_scene();
    for (pose, noise) in [(RobotPose::default(), 0.0), (RobotPose::new(0.3, -0.2, 0.4), 0.005)] {
        let options = ScanOptions { noise_std_m: noise, noise_seed: 3, ..ScanOptions::default() };
        let image = scan(&scene, ScannerConfig::default(), pose, &options);
        let (normals, _) = assert_matches_reference(&image, &format!("standard scene from {pose:?}"));
        assert!(normals > 100_000, "only {normals} normals");
    }
}

#[test]
fn flat_ground_has_every_latitude_in_the_top_bin() {
    let image = scan(
        &Scene::new(vec![]).expect("empty scene"),
        ScannerConfig::default(),
        RobotPose::default(),
        &ScanOptions::default(),
    );
    let features = traversability_features(&image, None).expect("features");
    let mut ground_cells = 0;
    for r in 0..GRID_ROWS {
        for c in 0..GRID_COLS {
            let block = &features[feature_index(r, c)..][..FEATURES_PER_CELL];
            let phi = phi_of(block);
            assert!(phi[..N_BINS - 1].iter().all(|&f| f == 0.0), "cell ({r}, {c}): phi {phi:?}");
            let pixels = (image.height() / 60) * (image.width() / 60);
            let normals: u32 = counts(phi, pixels).iter().sum();
            assert_eq!(normals, counts(theta_of(block), pixels).iter().sum::<u32>());
            if phi[N_BINS - 1] == 1.0 {
                ground_cells += 1;
                // All ground: nothing beyond range.
                assert!(block[1] < image.config.max_range_m as f32);
            }
        }
    }
    // Everything below about 2.3 deg under the horizon sees ground within 10 m.
    assert!(ground_cells >= 25 * 30, "only {ground_cells} cells entirely of ground normals");
}

/// The `-x` face of a box at `yaw`, seen from the origin: every normal of the cells inside the
/// face, and which bins their angles fill.
fn box_face(yaw: f64) -> (Vec<Vec<f32>>, Vec<Vec<f32>>) {
    let scene = Scene::new(vec![SceneObject::new(Shape::Box { size: [0.3, 1.6, 1.2] }, 2.0, 0.0, yaw)]).expect("scene");
    let image = scan(&scene, ScannerConfig::default(), RobotPose::default(), &ScanOptions::default());
    let cells = cells_inside(&image, 0);
    assert!(cells.len() >= 20, "only {} cells inside the face", cells.len());
    let selection = CellSelection::new(cells).expect("cells");
    let features = traversability_features(&image, Some(&selection)).expect("features");
    let blocks: Vec<&[f32]> = features.chunks(FEATURES_PER_CELL).collect();
    (blocks.iter().map(|b| phi_of(b).to_vec()).collect(), blocks.iter().map(|b| theta_of(b).to_vec()).collect())
}

#[test]
fn a_box_face_seen_straight_on_has_longitude_180_degrees() {
    let (phi, theta) = box_face(0.0);
    for (phi, theta) in phi.iter().zip(&theta) {
        // Every pixel of the cell has a normal, pointing back to -x: theta = +-180 deg, on the
        // edge between bins 17 and 0; phi = 0, on the edge between bins 8 and 9.
        assert_eq!(theta[N_BINS - 1] + theta[0], 1.0, "theta {theta:?}");
        assert_eq!(phi[8] + phi[9], 1.0, "phi {phi:?}");
    }
    // Turned 10 deg either way, the face's normal is inside the bin containing +-180 deg.
    for (yaw, bin) in [(-10f64.to_radians(), N_BINS - 1), (10f64.to_radians(), 0)] {
        let (_, theta) = box_face(yaw);
        for theta in theta {
            assert_eq!(theta[bin], 1.0, "yaw {yaw}: theta {theta:?}");
        }
    }
}

#[test]
fn restricted_cells_give_the_full_scans_blocks() {
    let scene = standard_scene();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for case in 0..6_u64 {
        let pose =
            RobotPose::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5), rng.random_range(-1.0..1.0));
        let cells: Vec<_> = (0..rng.random_range(1..200))
            .map(|_| (rng.random_range(0..GRID_ROWS), rng.random_range(0..GRID_COLS)))
            .collect();
        let selection = CellSelection::new(cells).expect("cells");
        let noise = if case % 2 == 0 { 0.0 } else { 0.01 };
        let full_options = ScanOptions { noise_std_m: noise, noise_seed: case, ..ScanOptions::default() };
        let restricted_options = ScanOptions { cells: Some(selection.clone()), ..full_options.clone() };
        let config = ScannerConfig::default();
        let full = traversability_features(&scan(&scene, config, pose, &full_options), None).expect("full");
        let restricted_image = scan(&scene, config, pose, &restricted_options);
        assert!(!restricted_image.is_full());
        let restricted = traversability_features(&restricted_image, Some(&selection)).expect("restricted");
        assert_eq!(restricted.len(), selection.cells().len() * FEATURES_PER_CELL);
        for (block, &(r, c)) in restricted.chunks(FEATURES_PER_CELL).zip(selection.cells()) {
            let expected = &full[feature_index(r, c)..][..FEATURES_PER_CELL];
            assert_eq!(
                block.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                expected.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "case {case}, cell ({r}, {c})"
            );
        }
    }
}

#[test]
fn features_are_bit_identical_whatever_the_thread_count() {
    let image =
        scan(&standard_scene(), ScannerConfig::default(), RobotPose::new(0.1, 0.2, 0.3), &ScanOptions::default());
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| traversability_features(&image, None).expect("features"))
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    let one = run(1);
    for threads in [2, 3, 8] {
        assert!(one == run(threads), "{threads} threads differ from one");
    }
    assert!(one == run(1), "two runs on one thread differ");
}

fn invalid_name(result: Result<Vec<f32>, CoreError>) -> String {
    match result {
        Err(CoreError::InvalidParameter { name, .. }) => name,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn bad_images_and_cells_are_refused() {
    let scene = standard_scene();
    let small = ScannerConfig { width: 120, height: 120, ..ScannerConfig::default() };
    // Sides must be multiples of 60.
    for (width, height) in [(90, 120), (120, 150), (30, 60), (720, 719)] {
        let image =
            scan(&scene, ScannerConfig { width, height, ..small }, RobotPose::default(), &ScanOptions::default());
        assert_eq!(invalid_name(traversability_features(&image, None)), "image", "{width}x{height}");
    }
    // A restricted scan: the whole image is refused, unscanned cells are refused, scanned ones
    // are fine.
    let selection = CellSelection::new(vec![(3, 4), (20, 7)]).expect("cells");
    let options = ScanOptions { cells: Some(selection.clone()), ..ScanOptions::default() };
    let restricted = scan(&scene, small, RobotPose::default(), &options);
    assert_eq!(invalid_name(traversability_features(&restricted, None)), "image");
    let wider = CellSelection::new(vec![(3, 4), (3, 5)]).expect("cells");
    assert_eq!(invalid_name(traversability_features(&restricted, Some(&wider))), "cells");
    assert!(traversability_features(&restricted, Some(&selection)).is_ok());
    assert_eq!(traversability_features(&restricted, Some(&CellSelection::new(vec![]).expect("none"))), Ok(vec![]));
    // Readings that are not ranges.
    let image = scan(&scene, small, RobotPose::default(), &ScanOptions::default());
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.5] {
        let mut broken = image.clone();
        broken.ranges[50 * 120 + 61] = bad;
        let error = traversability_features(&broken, None).expect_err("bad reading");
        assert!(
            matches!(&error, CoreError::InvalidParameter { name, value, .. } if name == "image" && value.contains("(50, 61)")),
            "{error:?}"
        );
    }
    let mut zero = image.clone();
    zero.ranges[50 * 120 + 61] = -0.0;
    assert!(traversability_features(&zero, None).is_ok());
    // Arrays of the wrong length.
    let mut short = image.clone();
    short.hit.pop();
    assert!(matches!(traversability_features(&short, None), Err(CoreError::Shape { name, .. }) if name == "image.hit"));
}

#[test]
fn layout_names_and_indices_round_trip() {
    for (index, name, info) in [
        (0, "r00c00_dist_min", (0, 0, FeatureGroup::DistanceMin, 0)),
        (1, "r00c00_dist_max", (0, 0, FeatureGroup::DistanceMax, 0)),
        (2, "r00c00_dist_mean", (0, 0, FeatureGroup::DistanceMean, 0)),
        (3, "r00c00_phi_b00", (0, 0, FeatureGroup::Phi, 0)),
        (21, "r00c00_theta_b00", (0, 0, FeatureGroup::Theta, 0)),
        (38, "r00c00_theta_b17", (0, 0, FeatureGroup::Theta, 17)),
        (39, "r00c01_dist_min", (0, 1, FeatureGroup::DistanceMin, 0)),
        ((12 * 30 + 15) * 39 + 3 + 7, "r12c15_phi_b07", (12, 15, FeatureGroup::Phi, 7)),
        (35_099, "r29c29_theta_b17", (29, 29, FeatureGroup::Theta, 17)),
    ] {
        let (row, col, group, bin) = info;
        assert_eq!(feature_name(index).as_deref(), Some(name));
        assert_eq!(feature_info(index), Some(FeatureInfo { row, col, group, bin }));
        let offset = index - feature_index(row, col);
        assert!(offset < FEATURES_PER_CELL);
    }
    assert_eq!(feature_index(12, 15), 14_625);
    assert_eq!(feature_index(29, 29) + FEATURES_PER_CELL, N_FEATURES);
    assert_eq!((feature_info(N_FEATURES), feature_name(N_FEATURES)), (None, None));
}
