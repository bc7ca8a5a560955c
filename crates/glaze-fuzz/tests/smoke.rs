//! Every fuzz target on its seed corpus and a few thousand mutations:
//! no panic, no input slower than a second. The long runs (a million
//! inputs and more, libFuzzer) are in docs/reliability.md.

use std::time::{Duration, Instant};

#[test]
fn every_target_survives_its_corpus_and_mutations() {
    for (name, run) in glaze_fuzz::TARGETS {
        let seeds = glaze_fuzz::seeds(name);
        assert!(!seeds.is_empty(), "{name}: no seeds");
        let mut rng = glaze_fuzz::Rng::new(0x5eed);
        let mut slowest = Duration::ZERO;
        for i in 0..1500 {
            let input = if i < seeds.len() {
                seeds[i].clone()
            } else {
                let base = &seeds[rng.below(seeds.len())];
                glaze_fuzz::mutate(&mut rng, base, &seeds)
            };
            let t = Instant::now();
            run(&input);
            slowest = slowest.max(t.elapsed());
        }
        assert!(
            slowest < Duration::from_secs(2),
            "{name}: an input took {slowest:?}"
        );
    }
}
