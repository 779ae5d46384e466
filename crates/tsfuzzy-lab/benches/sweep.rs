//! 1,000 paper-scenario runs (10 s each, summaries only) as a sweep, on 1
//! and on 2 threads (issue target on the 2-core machine: under 5 s on all
//! cores, at least 1.8x faster than on one). A plain timing harness: each
//! configuration is timed twice and the faster time is reported.

use std::time::Instant;
use tsfuzzy_lab::sweep::{run_sweep, Sweep, SweepOptions};

fn main() {
    if std::env::args().any(|a| a == "--list" || a == "--test") {
        return; // `cargo test --benches` and IDE probes
    }
    let dir = std::env::temp_dir().join(format!("tsfuzzy-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 1000 runs: 10 grid values x 100 draws
    let text = "seed = 1\nsamples = 100\n\
                [[axis]]\nkey = \"deadzone.br\"\nvalues = [0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95]\n\
                [[axis]]\nkey = \"plant.params.k\"\nuniform = [39.0, 41.0]\n";
    let sweep = Sweep::from_toml(text, &dir).unwrap();
    assert_eq!(sweep.total, 1000);
    let mut best = [f64::INFINITY; 2];
    for _ in 0..2 {
        for (slot, threads) in [1usize, 2].iter().enumerate() {
            let out = dir.join(format!("t{threads}"));
            let opts = SweepOptions {
                threads: Some(*threads),
                force: true,
                chunk: std::env::var("CHUNK")
                    .ok()
                    .and_then(|c| c.parse().ok())
                    .unwrap_or(256),
                ..Default::default()
            };
            let start = Instant::now();
            run_sweep(&sweep, &out, opts, &|_, _| {}).unwrap();
            best[slot] = best[slot].min(start.elapsed().as_secs_f64());
        }
    }
    println!("sweep of 1000 paper runs, summaries only:");
    println!("  1 thread:  {:.3} s", best[0]);
    println!("  2 threads: {:.3} s", best[1]);
    println!("  speed-up:  {:.2}x", best[0] / best[1]);
    let _ = std::fs::remove_dir_all(&dir);
}
