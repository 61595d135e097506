//! Episodes are reproducible from (root seed, episode id) whatever the thread count.

use afford_core::features::traversability::traversability_features;
use afford_core::prelude::{ScanOptions, Scanner, ScannerConfig};
use afford_sim::traversability::{
    collect_episodes, episode_rng, random_objects, EpisodeConfig, ObjectKind, TraversabilityWorld,
};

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
fn each_record_is_its_episode_rebuilt_from_scratch() {
    // Enough episodes that every worker reuses its image buffer (scan_into) at least once.
    let ids: Vec<u64> = vec![3, 0, 9, 1, 4, 2];
    let records = collect_with_threads(2, &ids);
    let scanner = Scanner::new(ScannerConfig::default()).expect("default scanner");
    for (record, &id) in records.iter().zip(&ids) {
        assert_eq!((record.episode_id, record.root_seed), (id, 7));
        let objects = random_objects(&mut episode_rng(7, id), &EpisodeConfig::default()).expect("placeable");
        assert_eq!(record.objects, objects, "episode {id}: objects");
        let world = TraversabilityWorld::new(objects).expect("valid scene");
        // A fresh image per episode: a reused buffer must not leak the previous scene.
        let image = world.scan(&scanner, &ScanOptions::default()).expect("scan");
        let features = traversability_features(&image, None).expect("features");
        let same = features.iter().zip(&record.features).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same && features.len() == record.features.len(), "episode {id}: features");
        assert_eq!(record.outcomes, world.try_all_actions(), "episode {id}: outcomes");
    }
    // Different episodes are different scenes with different scans.
    assert!(records.windows(2).all(|w| w[0].objects != w[1].objects && w[0].features != w[1].features));
}

#[test]
fn random_objects_respect_the_config() {
    let config = EpisodeConfig { kinds: vec![ObjectKind::Sphere], ..EpisodeConfig::default() };
    let objects = random_objects(&mut episode_rng(1, 2), &config).expect("placeable");
    assert_eq!(objects.len(), 10);
    for o in &objects {
        assert_eq!(ObjectKind::of(o), Some(ObjectKind::Sphere));
        let d = o.x.hypot(o.y);
        assert!(o.x >= 0.0 && (config.min_distance_m..config.max_distance_m).contains(&d), "{o:?}");
    }
    assert_ne!(objects, random_objects(&mut episode_rng(1, 3), &config).expect("placeable"));
    assert!(ObjectKind::from_name("cone").is_err());
}
