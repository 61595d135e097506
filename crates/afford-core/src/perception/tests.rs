use super::*;
use crate::cluster::ClusterConfig;

fn grid() -> WorldGrid {
    WorldGrid { origin_m: [0.0, -5.0], cell_m: 0.1, nx: 100, ny: 100 }
}

/// A flat 24 x 36 frame of ground points ahead of the robot at (1, 0) heading +x.
type Frame = (Vec<[f32; 3]>, Vec<bool>, Vec<f32>, Vec<f32>, Vec<u8>);

fn frame(h: usize, w: usize) -> Frame {
    let mut points = Vec::new();
    for r in 0..h {
        for c in 0..w {
            points.push([2.0 + 0.1 * (h - r) as f32, 0.05 * (c as f32 - w as f32 / 2.0), 0.0]);
        }
    }
    let valid: Vec<bool> = (0..h * w).map(|i| i % 7 != 0).collect();
    let grey: Vec<f32> = (0..h * w).map(|i| ((i * 37) % 101) as f32 / 101.0).collect();
    let heights: Vec<f32> = (0..h * w).map(|i| if i % 5 == 0 { 0.4 } else { 0.01 }).collect();
    let truth: Vec<u8> = (0..h * w).map(|i| if i % 3 == 0 { 1 } else { 0 }).collect();
    (points, valid, grey, heights, truth)
}

/// `frame`'s slices as a [`FrameInput`], with its truth classes or without.
fn input(h: usize, w: usize, frame: &Frame, with_truth: bool) -> FrameInput<'_> {
    let (points, valid, grey, heights, truth) = frame;
    FrameInput {
        height: h,
        width: w,
        points_m: points,
        valid,
        grey,
        height_above_ground_m: heights,
        truth_class: with_truth.then_some(truth.as_slice()),
    }
}

#[test]
fn reregistration_is_the_identity_at_the_true_pose_and_a_shift_otherwise() {
    let pts = vec![[1.5f32, 2.0, 0.3], [f32::NAN, 0.0, 1.0]];
    let same = reregister(&pts, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[1.0, 0.0, 0.0]);
    assert_eq!(same[0], pts[0]);
    assert!(same[1][0].is_nan());
    let moved = reregister(&pts, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[1.25, -0.5, 0.0]);
    assert_eq!(moved[0], [1.75, 1.5, 0.3]);
    // A quarter turn about the true position: (0.5, 2) ahead-left becomes (-2, 0.5).
    let turned = reregister(&pts, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[1.0, 0.0, std::f64::consts::FRAC_PI_2]);
    assert!((turned[0][0] - (1.0 - 2.0)).abs() < 1e-6 && (turned[0][1] - 0.5).abs() < 1e-6);
}

#[test]
fn pixel_rows_follow_the_centred_grid() {
    let g = PatchGrid::new(24, 28, 12); // 2 x 2 patches, columns 2..26
    let rows = pixel_patch_rows(&g, 24, 28, &[3, 0]).expect("valid");
    assert_eq!(rows[0], -1); // column 0: outside
    assert_eq!(rows[2], 1); // patch 0 is the second feature
    assert_eq!(rows[12 * 28 + 14], 0); // patch 3
    assert_eq!(rows[12 * 28 + 13], -1); // patch 2: no feature
    assert!(pixel_patch_rows(&g, 24, 28, &[4]).is_err());
}

#[test]
fn a_frame_fills_the_maps_and_labels_each_feature_once() {
    let (h, w) = (24, 36);
    let pixels = frame(h, w);
    let input = input(h, w, &pixels, true);
    let mut p = Perception::new(grid(), PerceptionConfig::default()).expect("valid");
    let pose6 = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let out = p.frame(&input, &pose6, &[1.0, 0.0, 0.0], None, None).expect("frame");
    assert_eq!(out.features.len(), 6); // 2 x 3 patches, all 6/7 valid
    assert_eq!(out.tags, vec![0; 6]); // two thirds of the pixels are class 0
    assert!(out.predictions.is_none());
    assert_eq!(out.n_local, 6);
    let observed: Vec<f32> = p.elevation_m().iter().copied().filter(|v| !v.is_nan()).collect();
    assert!(!observed.is_empty() && observed.iter().all(|&v| v == 0.4 || v == 0.01));
    assert!(p.prediction().iter().all(|&v| v == NOT_PREDICTED));

    // Label the cells under every patch centre: each feature comes back exactly once.
    let centres: Vec<[f64; 2]> = (0..60)
        .flat_map(|i| (0..60).map(move |j| [1.0 + 0.1 * i as f64 + 0.05, -3.0 + 0.1 * j as f64 + 0.05]))
        .collect();
    let (x, t) = p.label(&centres).expect("finite");
    assert_eq!((x.len(), t.len()), (6, 6));
    assert_eq!(x, out.features);
    assert!(p.label(&centres).expect("finite").0.is_empty());
    assert_eq!(p.n_unlabelled(), 0);
    assert!(p.label(&[[f64::NAN, 0.0]]).is_err());

    // A fitted classifier votes: every voted cell gets a code, the rest stay NOT_PREDICTED.
    let mut model = OnlineClusterer::new(ClusterConfig::default()).expect("valid");
    model.partial_fit(out.features.as_flattened(), &[true; 6]).expect("valid");
    let voted = p.frame(&input, &pose6, &[1.0, 0.0, 0.0], Some(&model), None).expect("frame");
    assert_eq!(voted.predictions.as_deref(), Some(&[1i8; 6][..]));
    assert!(voted.n_voted > 0);
    assert_eq!(p.prediction().iter().filter(|&&v| v == 1).count(), voted.n_voted);
    assert_eq!(p.queue_len(), 2);
    assert_eq!(p.mark_blocked(&[[1.05, 0.05], [1.06, 0.06], [-10.0, 0.0]]), 1);
    assert_eq!(p.blocked().iter().filter(|&&b| b).count(), 1);
}

#[test]
fn the_queue_keeps_the_last_n_maps_and_bad_input_changes_nothing() {
    let (h, w) = (24, 36);
    let pixels = frame(h, w);
    let valid = &pixels.1;
    let input = input(h, w, &pixels, false);
    let config = PerceptionConfig { queue_size: 3, ..PerceptionConfig::default() };
    let mut p = Perception::new(grid(), config).expect("valid");
    for _ in 0..5 {
        let out = p.frame(&input, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[1.0, 0.0, 0.0], None, None).expect("frame");
        assert_eq!(out.tags, vec![NO_TAG; 6]);
    }
    assert_eq!((p.queue_len(), p.frames_pushed(), p.n_unlabelled()), (3, 5, 18));
    let short = FrameInput { valid: &valid[1..], ..input };
    assert!(p.frame(&short, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[1.0, 0.0, 0.0], None, None).is_err());
    assert!(p.frame(&input, &[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0], &[1.0, 0.0, 0.0], None, None).is_err());
    assert_eq!(p.frames_pushed(), 5);
    assert!(Perception::new(grid(), PerceptionConfig { local_side_m: 6.05, ..PerceptionConfig::default() }).is_err());
}
