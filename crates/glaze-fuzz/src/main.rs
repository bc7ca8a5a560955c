//! `glaze-fuzz TARGET [--inputs N] [--seed S]`: runs a fuzz target on its
//! seed corpus and N deterministic mutations of it, reporting the slowest
//! input; a panic aborts with the input that caused it written to
//! `target/fuzz-current-TARGET` (the slowest so far in
//! `target/fuzz-slowest-TARGET`). For coverage-guided fuzzing use `cargo
//! fuzz` (docs/reliability.md).

use std::time::{Duration, Instant};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(target) = args.first() else {
        eprintln!(
            "usage: glaze-fuzz TARGET [--inputs N] [--seed S]; targets: {}",
            glaze_fuzz::TARGETS
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        );
        std::process::exit(2);
    };
    let opt = |name: &str, default: u64| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let inputs = opt("--inputs", 10_000);
    let seed = opt("--seed", 1);
    let Some((_, run)) = glaze_fuzz::TARGETS.iter().find(|(n, _)| n == target) else {
        eprintln!("unknown target `{target}`");
        std::process::exit(2);
    };
    let seeds = glaze_fuzz::seeds(target);
    let mut rng = glaze_fuzz::Rng::new(seed);
    let start = Instant::now();
    let mut slowest = (Duration::ZERO, 0usize);
    let mut bytes = 0usize;
    for i in 0..inputs as usize {
        let input = if i < seeds.len() {
            seeds[i].clone()
        } else {
            let base = &seeds[rng.below(seeds.len())];
            glaze_fuzz::mutate(&mut rng, base, &seeds)
        };
        bytes += input.len();
        let _ = std::fs::write(format!("target/fuzz-current-{target}"), &input);
        let t = Instant::now();
        run(&input);
        let dt = t.elapsed();
        if dt > slowest.0 {
            slowest = (dt, input.len());
            let _ = std::fs::write(format!("target/fuzz-slowest-{target}"), &input);
        }
        if (i + 1) % 100_000 == 0 {
            eprintln!(
                "{target}: {} inputs, {:.0} s",
                i + 1,
                start.elapsed().as_secs_f64()
            );
        }
    }
    let _ = std::fs::remove_file(format!("target/fuzz-current-{target}"));
    println!(
        "{target}: {inputs} inputs ({} seeds, seed {seed}), {:.1} MB, {:.1} s, slowest {:.1} ms ({} bytes), no panic",
        seeds.len(),
        bytes as f64 / 1e6,
        start.elapsed().as_secs_f64(),
        slowest.0.as_secs_f64() * 1e3,
        slowest.1
    );
}
