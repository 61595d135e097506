//! Episodes are reproducible from (root seed, episode id) whatever the thread count.

use afford_core::prelude::{Scanner, ScannerConfig};
use afford_sim::traversability::{collect_episodes, episode_rng, random_objects, EpisodeConfig, ObjectKind};

fn collect_with_threads(threads: usize, ids: &[u64]) -> Vec<afford_sim::traversability::EpisodeRecord> {
    let scanner = Scanner::new(ScannerConfig::default()).expect("default scanner");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
    pool.install(|| collect_episodes(&EpisodeConfig::default(), 7, ids, &scanner)).expect("collect")
}

#[test]
fn same_seed_same_episodes_for_one_and_two_threads() {
    let ids: Vec<u64> = (0..6).collect();
    let one = collect_with_threads(1, &ids);
    let two = collect_with_threads(2, &ids);
    assert_eq!(one, two);
    let bits =
        |r: &afford_sim::traversability::EpisodeRecord| r.features.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert!(one.iter().zip(&two).all(|(a, b)| bits(a) == bits(b)));
    // An episode does not depend on which batch it was collected in.
    let alone = collect_with_threads(2, &[4]);
    assert_eq!(alone[0], one[4]);
    assert_eq!(one[0].features.len(), 35_100);
}

#[test]
fn random_objects_respect_the_config() {
    let config = EpisodeConfig { kinds: vec![ObjectKind::Sphere], ..EpisodeConfig::default() };
    let objects = random_objects(&mut episode_rng(1, 2), &config).expect("placeable");
    assert_eq!(objects.len(), 10);
    for o in &objects {
        assert_eq!(ObjectKind::of(o), ObjectKind::Sphere);
        let d = o.x.hypot(o.y);
        assert!(o.x >= 0.0 && (config.min_distance_m..config.max_distance_m).contains(&d), "{o:?}");
    }
    assert_ne!(objects, random_objects(&mut episode_rng(1, 3), &config).expect("placeable"));
    assert!(ObjectKind::from_name("cone").is_err());
}
