//! Every fuzz target on its seed corpus and a few thousand mutations: no
//! panic. How long an input may take is no test's business (a loaded
//! machine makes any bound flaky): the slowest input of each target is
//! printed, and the long runs (a million inputs and more, libFuzzer) are
//! in docs/reliability.md. What made one input slow — did-you-mean over
//! a huge name — is fixed at its root and tested where it lives
//! (glaze-diag).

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
        eprintln!("{name}: slowest input {slowest:?}");
    }
}
