//! The paper's controller on a Cortex-M4F: `#![no_std]`, `#![no_main]`,
//! no allocator, no runtime crate. Reset enables the FPU and the cycle
//! counter, runs 10 s of the paper's loop at 1 kHz in f32
//! ([`closed_loop::run`]), and leaves the final state, the step count and
//! the largest cycle count of one controller step in [`RESULTS`] for a
//! debugger (or the emulator script `count.py`) to read.
#![no_std]
#![no_main]

use core::sync::atomic::{AtomicU32, Ordering};
use tsfuzzy_core::discrete::{DiscreteController, DiscreteOutput};
use tsfuzzy_core::CoreError;

#[path = "closed_loop.rs"]
mod closed_loop;
/// The controller, generated: `tsfuzzy export scenarios/chen-yu.toml --lang
/// rust --out examples/embedded/src/paper.rs`.
#[path = "paper.rs"]
#[rustfmt::skip]
#[allow(dead_code, clippy::approx_constant)]
mod paper;
#[path = "plant.rs"]
mod plant;

/// `[z1, z2, z3, z4 (f32 bits), samples run, max cycles per step, status,
/// done]`; in a NOLOAD section, written before it is read.
#[no_mangle]
#[link_section = ".uninit.results"]
pub static RESULTS: [AtomicU32; 8] = [const { AtomicU32::new(0) }; 8];

const DEMCR: *mut u32 = 0xE000_EDFC as *mut u32;
const DWT_CTRL: *mut u32 = 0xE000_1000 as *mut u32;
const DWT_CYCCNT: *const u32 = 0xE000_1004 as *const u32;
const CPACR: *mut u32 = 0xE000_ED88 as *mut u32;

fn cycles() -> u32 {
    // SAFETY: DWT_CYCCNT is a readable core register on every Cortex-M4.
    unsafe { core::ptr::read_volatile(DWT_CYCCNT) }
}

/// One controller sample, kept out of line so that its cost can be
/// measured (by the cycle counter here, by `count.py` in an emulator).
#[no_mangle]
#[inline(never)]
pub fn tsfuzzy_control_step(
    dc: &DiscreteController<'_, f32>,
    z: &[f32],
    theta: &mut [f32],
    h: &mut [f32],
    scratch: &mut [f32],
) -> Result<DiscreteOutput<f32>, CoreError> {
    let t0 = cycles();
    let out = dc.step(z, paper::SAMPLE_PERIOD as f32, theta, h, scratch);
    let spent = cycles().wrapping_sub(t0);
    RESULTS[5].fetch_max(spent, Ordering::Relaxed);
    RESULTS[4].fetch_add(1, Ordering::Relaxed);
    out
}

/// The reset handler: the stack pointer is set by the hardware from the
/// vector table; nothing in .data or .bss needs initializing.
#[no_mangle]
pub extern "C" fn reset() -> ! {
    // SAFETY: the architecture's documented start-up writes: full access to
    // CP10/CP11 (the FPU) and the trace enable of the cycle counter.
    unsafe {
        core::ptr::write_volatile(CPACR, core::ptr::read_volatile(CPACR) | (0xF << 20));
        core::arch::asm!("dsb", "isb");
        core::ptr::write_volatile(DEMCR, core::ptr::read_volatile(DEMCR) | (1 << 24));
        core::ptr::write_volatile(DWT_CTRL, core::ptr::read_volatile(DWT_CTRL) | 1);
    }
    for r in &RESULTS {
        r.store(0, Ordering::Relaxed);
    }
    // opaque to the optimizer: every variant's code stays in the program
    #[allow(unused_mut)]
    let mut variant = closed_loop::Variant::PAPER;
    #[cfg(feature = "rk4")]
    {
        variant.integrator = tsfuzzy_core::discrete::Integrator::Rk4;
    }
    let variant = core::hint::black_box(variant);
    let status = match closed_loop::run(10_000, variant, tsfuzzy_control_step) {
        Ok((z, _u)) => {
            for (slot, v) in RESULTS.iter().zip(z) {
                slot.store(v.to_bits(), Ordering::Relaxed);
            }
            0
        }
        Err(_) => 1,
    };
    RESULTS[6].store(status, Ordering::Relaxed);
    RESULTS[7].store(1, Ordering::SeqCst);
    loop {
        core::hint::spin_loop();
    }
}

extern "C" fn trap() -> ! {
    loop {
        core::hint::spin_loop();
    }
}

/// Reset, NMI, HardFault and the other 11 system exceptions (all trap).
#[no_mangle]
#[link_section = ".vector_table.exceptions"]
pub static VECTORS: [extern "C" fn() -> !; 15] = {
    let mut v: [extern "C" fn() -> !; 15] = [trap; 15];
    v[0] = reset;
    v
};

#[cfg(not(feature = "panic-check"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    trap()
}

/// With `--features panic-check` the panic handler calls a function that
/// does not exist: the program links only if the optimizer removed every
/// path to a panic, i.e. none is reachable.
#[cfg(feature = "panic-check")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    extern "C" {
        fn tsfuzzy_a_panic_is_reachable() -> !;
    }
    // SAFETY: never called when the program links.
    unsafe { tsfuzzy_a_panic_is_reachable() }
}
