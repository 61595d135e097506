//! The object tracker's window search (seed 002, section 5.2) on a 640 x 480 Kinect-sized
//! image. `cargo bench -p afford-core --bench tracking`
//!
//! The image: a textured background (a hash of the pixel) with a 60 x 100 px object of its
//! own colour; the likelihood table marks that colour 1 and every other 0. `track`: the search
//! while tracking (a window of the box widened by 40 px / three quarters of its size on each
//! side, nine sizes, stride 4, then the fine pass); `detect`: the whole image at five sizes,
//! stride 15 (the search while lost). `histograms`: the box's and its ring's colour counts.

use afford_core::image::RgbImage;
use afford_core::tracking::{box_histograms, colour_bin, search_window, PixelBox, WindowSearch};
use criterion::{criterion_main, Criterion, Throughput};

const W: usize = 640;
const H: usize = 480;

fn picture(object: PixelBox) -> Vec<u8> {
    let mut data = vec![0_u8; W * H * 3];
    for v in 0..H {
        for u in 0..W {
            let p = (v * W + u) * 3;
            if (object.u0..=object.u1).contains(&u) && (object.v0..=object.v1).contains(&v) {
                data[p..p + 3].copy_from_slice(&[40, 200, 60]);
            } else {
                let hash = (u as u32).wrapping_mul(2_654_435_761) ^ (v as u32).wrapping_mul(40_503);
                data[p..p + 3].copy_from_slice(&[
                    (hash >> 8) as u8 | 0x80,
                    (hash >> 16) as u8 & 0x7f,
                    (hash >> 24) as u8,
                ]);
            }
        }
    }
    data
}

fn benches(c: &mut Criterion) {
    let object = PixelBox { u0: 300, v0: 150, u1: 359, v1: 249 };
    let data = picture(object);
    let image = RgbImage { width: W, height: H, data: &data };
    let mut lut = vec![0.0_f32; 512];
    lut[colour_bin([40, 200, 60], 5, 8)] = 1.0;
    let scales = [0.9, 1.0, 1.1];
    let track_sizes: Vec<(usize, usize)> = scales
        .iter()
        .flat_map(|sx| scales.iter().map(move |sy| ((60.0 * sx) as usize, (100.0 * sy) as usize)))
        .collect();
    let track = WindowSearch {
        window: PixelBox { u0: 255, v0: 75, u1: 404, v1: 324 },
        sizes: &track_sizes,
        stride: 4,
        fine_scales: &scales,
    };
    let detect_sizes: Vec<(usize, usize)> =
        [0.5, 0.7, 1.0, 1.4, 2.0].iter().map(|s| ((60.0 * s) as usize, (100.0 * s) as usize)).collect();
    let detect = WindowSearch {
        window: PixelBox { u0: 0, v0: 0, u1: W - 1, v1: H - 1 },
        sizes: &detect_sizes,
        stride: 15,
        fine_scales: &scales,
    };
    let mut group = c.benchmark_group("tracking");
    group.throughput(Throughput::Elements(1));
    group.bench_function("track", |b| b.iter(|| search_window(&image, &lut, 8, &track)));
    group.bench_function("detect", |b| b.iter(|| search_window(&image, &lut, 8, &detect)));
    group.bench_function("histograms", |b| b.iter(|| box_histograms(&image, object, (30, 50), 8)));
    group.finish();
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::benches);
}
criterion_main!(group::benches);
