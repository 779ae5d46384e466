//! The simulator's hot paths on the paper scenario (issue targets on the
//! 2-core machine): (b) one RK4 step of the closed loop, under 500 ns;
//! (c) the 10 s run, 10,000 steps, no output, under 5 ms; (d) the same run
//! with the CSV written as `tsfuzzy run` does, under 12 ms.

use tsfuzzy::output::NullSink;
use tsfuzzy::sim::ClosedLoop;
use tsfuzzy::{run, Scenario, Setup};

fn main() {
    divan::main();
}

fn paper_setup() -> Setup {
    Setup::new(&Scenario::paper()).unwrap()
}

#[divan::bench]
fn rk4_step(bencher: divan::Bencher) {
    let setup = paper_setup();
    // steps of the paper run itself (t in [0.5 s, 10 s]): past its end the
    // state decays towards subnormal numbers, which are slow on x86
    let mid_run = || {
        let mut cl = ClosedLoop::new(&setup).unwrap();
        for _ in 0..500 {
            cl.advance();
        }
        cl
    };
    let mut cl = mid_run();
    bencher.bench_local(|| {
        if cl.step_index() >= setup.steps() {
            cl = mid_run(); // once per 9,500 steps: the median ignores it
        }
        cl.advance()
    });
}

#[divan::bench(sample_count = 30)]
fn paper_run_no_output(bencher: divan::Bencher) {
    let setup = paper_setup();
    bencher.bench_local(|| divan::black_box(run(&setup, &mut NullSink).unwrap()));
}

#[divan::bench(sample_count = 30)]
fn paper_run_with_csv(bencher: divan::Bencher) {
    let setup = paper_setup();
    // the trajectory as `tsfuzzy run` writes it (the run folder's renames
    // are the tools' business and cost next to nothing)
    let path = std::env::temp_dir().join(format!("tsfuzzy-bench-{}.csv", std::process::id()));
    bencher.bench_local(|| {
        let f = std::fs::File::create(&path).unwrap();
        let mut sink = tsfuzzy::output::CsvSink::new(std::io::BufWriter::with_capacity(1 << 16, f));
        divan::black_box(run(&setup, &mut sink).unwrap())
    });
    let _ = std::fs::remove_file(&path);
}

/// Sixteen paper runs (summaries only) one by one, against the same
/// sixteen in lockstep batches of `tsfuzzy::sim::LANES` (`run_batch`).
fn sixteen_setups() -> Vec<Setup> {
    (0..16)
        .map(|i| {
            let mut sc = Scenario::paper();
            sc.deadzone.br = 0.5 + 0.03 * i as f64;
            Setup::new(&sc).unwrap()
        })
        .collect()
}

#[divan::bench(sample_count = 20)]
fn sixteen_runs_one_by_one(bencher: divan::Bencher) {
    let setups = sixteen_setups();
    bencher.bench_local(|| {
        for s in &setups {
            divan::black_box(run(s, &mut NullSink).unwrap());
        }
    });
}

#[divan::bench(sample_count = 20)]
fn sixteen_runs_batched(bencher: divan::Bencher) {
    let setups = sixteen_setups();
    let refs: Vec<&Setup> = setups.iter().collect();
    bencher.bench_local(|| divan::black_box(tsfuzzy::sim::run_batch(&refs)));
}
