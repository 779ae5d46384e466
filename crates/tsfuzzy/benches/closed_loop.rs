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
    let mut cl = ClosedLoop::new(&setup).unwrap();
    // start from a state in the middle of the run
    for _ in 0..500 {
        cl.advance();
    }
    bencher.bench_local(|| cl.advance());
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
