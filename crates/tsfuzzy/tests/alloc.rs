//! Zero allocation after set-up, and memory flat in the step count: a
//! counting global allocator (per thread, so parallel tests do not
//! interfere) watches the controller evaluation, the RK4 loop, and whole
//! runs streaming CSV to a writer.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::f64::consts::PI;
use tsfuzzy::core::Estimates;
use tsfuzzy::output::{CsvSink, NullSink};
use tsfuzzy::sim::ClosedLoop;
use tsfuzzy::{run, Scenario, Setup};

struct Counting;

thread_local! {
    static COUNT: Cell<u64> = const { Cell::new(0) };
    static LIVE: Cell<i64> = const { Cell::new(0) };
    static PEAK: Cell<i64> = const { Cell::new(0) };
}

fn note(delta: i64, new_block: bool) {
    // `try_with`: the thread-locals may be gone while a thread shuts down
    let _ = COUNT.try_with(|c| c.set(c.get() + new_block as u64));
    let _ = LIVE.try_with(|l| {
        l.set(l.get() + delta);
        let _ = PEAK.try_with(|p| p.set(p.get().max(l.get())));
    });
}

// SAFETY: every call is forwarded unchanged to the system allocator; the
// bookkeeping only touches `const`-initialized thread-locals, which never
// allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size() as i64, true);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(-(layout.size() as i64), false);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size as i64 - layout.size() as i64, true);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn allocations() -> u64 {
    COUNT.with(Cell::get)
}

/// Peak live bytes of this thread while `f` runs, above what was live before.
fn peak_during(f: impl FnOnce()) -> i64 {
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    f();
    PEAK.with(Cell::get) - base
}

#[test]
fn controller_step_and_rk4_loop_allocate_nothing() {
    let setup = Setup::new(&Scenario::paper()).unwrap();
    let ctrl = setup.controller().unwrap();
    let mut h = vec![0.0; setup.r()];
    let z = [PI / 5.0, PI / 5.0, PI / 5.0, 0.0];
    let mut cl = ClosedLoop::new(&setup).unwrap();
    let mut row = vec![0.0; 70];
    let before = allocations();
    for _ in 0..1000 {
        let out = ctrl.step(
            &z,
            Estimates {
                z_hat: setup.zhat0(),
                a_hat: setup.a_hat0(),
                b_hat: setup.b_hat0(),
                c_hat: &[],
            },
            &mut h,
        );
        std::hint::black_box(out);
        cl.advance();
        std::hint::black_box(cl.first_bad_component());
        cl.fill_row(&mut row);
    }
    assert_eq!(allocations() - before, 0, "the hot path allocated");
}

fn run_with_steps(steps_duration: f64) -> (u64, i64) {
    let mut sc = Scenario::paper();
    sc.simulation.duration = steps_duration;
    sc.simulation.record_every = 1000;
    let setup = Setup::new(&sc).unwrap();
    let mut sink = CsvSink::new(std::io::sink());
    let before = allocations();
    let mut diverged = true;
    let peak = peak_during(|| diverged = run(&setup, &mut sink).unwrap().diverged);
    assert!(!diverged);
    (allocations() - before, peak)
}

#[test]
fn whole_runs_allocate_the_same_whatever_their_length() {
    // 1e4 and 1e6 steps, CSV rows streamed every 1000 steps
    let short = run_with_steps(10.0);
    assert_flat(short, run_with_steps(1000.0));
    let short_peak = short.1;
    assert!(short_peak > 0, "the counter sees nothing");
    assert!(short_peak < 64 * 1024, "set-up took {short_peak} bytes");
}

#[test]
fn metrics_only_runs_allocate_only_their_set_up() {
    let count = |duration: f64| {
        let mut sc = Scenario::paper();
        sc.simulation.duration = duration;
        let setup = Setup::new(&sc).unwrap();
        let before = allocations();
        run(&setup, &mut NullSink).unwrap();
        allocations() - before
    };
    assert_eq!(count(1.0), count(20.0));
}

#[test]
fn batched_runs_allocate_the_same_whatever_their_length() {
    // more runs than lanes, so that lanes take new runs as others end
    let batch = |duration: f64| {
        let setups: Vec<Setup> = (0..tsfuzzy::sim::LANES + 3)
            .map(|i| {
                let mut sc = Scenario::paper();
                sc.simulation.duration = duration;
                sc.deadzone.br = 0.5 + 0.05 * i as f64;
                Setup::new(&sc).unwrap()
            })
            .collect();
        let refs: Vec<&Setup> = setups.iter().collect();
        // in lockstep where the CPU has AVX2 or AVX-512 (eleven runs of one
        // structure), one by one elsewhere
        let lockstep = tsfuzzy::sim::runs_in_lockstep(refs[0]);
        assert!(refs
            .iter()
            .all(|s| tsfuzzy::sim::runs_in_lockstep(s) == lockstep));
        let before = allocations();
        let mut results = vec![];
        let peak = peak_during(|| results = tsfuzzy::sim::run_batch(&refs));
        assert!(results
            .iter()
            .all(|r| r.as_ref().is_ok_and(|s| !s.diverged)));
        drop(results);
        (allocations() - before, peak)
    };
    assert_flat(batch(2.0), batch(40.0));
}

/// `(allocations, peak bytes)` of a short and a long run: some, and the same.
fn assert_flat((short_allocs, short_peak): (u64, i64), (long_allocs, long_peak): (u64, i64)) {
    assert!(short_allocs > 0, "the counter sees nothing");
    assert_eq!(
        short_allocs, long_allocs,
        "allocations grew with the step count"
    );
    assert_eq!(
        short_peak, long_peak,
        "peak memory grew with the step count"
    );
}
