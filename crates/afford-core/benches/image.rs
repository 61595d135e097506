//! Seed 002's 2D descriptor of a 200 x 200 RGB crop (target: <= 2 ms on one thread), and its
//! parts: HSV histogram + grey, the 16 GLCMs and their properties, Canny.
//!
//! `cargo bench -p afford-core --bench image`

use std::hint::black_box;

use afford_core::image::{
    canny, canny_reference, descriptor_2d, descriptor_2d_reference, glcm_properties, graycomatrix, quantize_gray,
    rgb8_to_gray, CannyConfig, Descriptor2dConfig, GlcmProperty, GrayImage, LevelImage, RgbImage,
};
use criterion::{criterion_main, Criterion};
use rand::{Rng, SeedableRng};

const SIDE: usize = 200;

/// A textured object-like crop: two flat-coloured regions with a soft disc, plus seeded noise.
fn crop() -> Vec<u8> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let mut data = Vec::with_capacity(SIDE * SIDE * 3);
    for r in 0..SIDE {
        for c in 0..SIDE {
            let (dr, dc) = (r as f64 - 100.0, c as f64 - 90.0);
            let base: [f64; 3] = if dr * dr + dc * dc < 60.0 * 60.0 {
                [200.0, 40.0, 30.0]
            } else if c < 120 {
                [60.0, 90.0, 160.0]
            } else {
                [230.0, 220.0, 200.0]
            };
            for v in base {
                data.push((v + rng.random_range(-20.0..20.0)).clamp(0.0, 255.0) as u8);
            }
        }
    }
    data
}

/// This thread's CPU time so far, ns (`/proc/thread-self/schedstat`'s first field): on a
/// loaded machine the wall time measures the other processes, the CPU time much less so.
fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

/// With `AFFORD_CPU_TIMES=1`: each case's mean CPU time per call, the cases interleaved call
/// by call so that a change in the machine's load hits them alike (the kernel updates the
/// counter at scheduler ticks, so single calls read 0 or a tick: only the mean is meaningful).
fn cpu_times(cases: &[(&str, &dyn Fn())]) {
    if std::env::var_os("AFFORD_CPU_TIMES").is_none() {
        return;
    }
    let mut samples = vec![Vec::new(); cases.len()];
    for round in 0..1000 {
        for (k, (_, f)) in cases.iter().enumerate() {
            let start = thread_cpu_ns().expect("schedstat");
            f();
            if round >= 50 {
                samples[k].push(thread_cpu_ns().expect("schedstat") - start);
            }
        }
    }
    for ((name, _), s) in cases.iter().zip(samples) {
        let mean_ms = s.iter().sum::<u64>() as f64 / s.len() as f64 / 1e6;
        println!("cpu {name}: mean {mean_ms:.3} ms over {} calls", s.len());
    }
}

fn image(c: &mut Criterion) {
    let data = crop();
    let rgb = RgbImage { height: SIDE, width: SIDE, data: &data };
    let config = Descriptor2dConfig::default();
    let gray = rgb8_to_gray(&data).expect("valid");
    let levels = quantize_gray(&gray, config.glcm_levels).expect("valid");
    let gray_image = GrayImage { height: SIDE, width: SIDE, data: &gray };
    let level_image = LevelImage { height: SIDE, width: SIDE, levels: &levels };
    let (d, a) = (&config.glcm_distances, &config.glcm_angles_rad);
    cpu_times(&[
        ("descriptor_2d", &|| drop(black_box(descriptor_2d(&rgb, &config)))),
        ("descriptor_2d_reference", &|| drop(black_box(descriptor_2d_reference(&rgb, &config)))),
        ("glcm_16_and_properties", &|| {
            drop(black_box(graycomatrix(&level_image, d, a, 32, true).and_then(|g| g.properties(&GlcmProperty::ALL))))
        }),
        ("glcm_16_and_properties_reference", &|| {
            drop(black_box(
                graycomatrix(&level_image, d, a, 32, true)
                    .and_then(|g| glcm_properties(&g.normalized(), 32, &GlcmProperty::ALL)),
            ))
        }),
        ("canny", &|| drop(black_box(canny(&gray_image, &CannyConfig::default())))),
        ("canny_reference", &|| drop(black_box(canny_reference(&gray_image, &CannyConfig::default())))),
    ]);
    // One thread: the descriptor of one crop uses no rayon.
    let mut group = c.benchmark_group("image_200x200");
    {
        group.bench_function("descriptor_2d", |b| b.iter(|| descriptor_2d(black_box(&rgb), &config).expect("valid")));
        group.bench_function("descriptor_2d_reference", |b| {
            b.iter(|| descriptor_2d_reference(black_box(&rgb), &config).expect("valid"))
        });
        group.bench_function("glcm_16_and_properties_reference", |b| {
            b.iter(|| {
                let level_image = LevelImage { height: SIDE, width: SIDE, levels: black_box(&levels) };
                graycomatrix(&level_image, &config.glcm_distances, &config.glcm_angles_rad, 32, true)
                    .and_then(|g| glcm_properties(&g.normalized(), 32, &GlcmProperty::ALL))
                    .expect("valid")
            })
        });
        group.bench_function("canny_reference", |b| {
            b.iter(|| {
                canny_reference(
                    &GrayImage { height: SIDE, width: SIDE, data: black_box(&gray) },
                    &CannyConfig::default(),
                )
                .expect("valid")
            })
        });
        group.bench_function("glcm_16_and_properties", |b| {
            b.iter(|| {
                let level_image = LevelImage { height: SIDE, width: SIDE, levels: black_box(&levels) };
                graycomatrix(&level_image, &config.glcm_distances, &config.glcm_angles_rad, 32, true)
                    .and_then(|g| g.properties(&GlcmProperty::ALL))
                    .expect("valid")
            })
        });
        group.bench_function("canny", |b| {
            b.iter(|| {
                canny(&GrayImage { height: SIDE, width: SIDE, data: black_box(&gray) }, &CannyConfig::default())
                    .expect("valid")
            })
        });
    }
    group.finish();
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::image);
}
criterion_main!(group::benches);
