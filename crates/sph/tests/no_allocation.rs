//! A warm run allocates nothing per step (issue 4: "no allocation in the step"): every buffer
//! of the step, the pair pass and the neighbour search is kept and reused. Counted with a
//! global allocator that tallies every allocation on every thread while steps run. (The search
//! grows its grid and pair list with headroom when the cloud's box or pair count grows; a
//! steady run stays inside it.)

// A counting global allocator must implement the unsafe `GlobalAlloc`.
#![allow(unsafe_code)]

use ricochet_sph::{fixtures, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded unchanged to the system allocator, which upholds
// `GlobalAlloc`'s contract; the counter has no effect on the memory returned.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The benchmark block with every option on: strength, artificial stress, Balsara, XSPH (or a
/// gas with Balsara and XSPH, held in a box of fixed particles: a free gas expands, and its
/// growing box legitimately grows the search grid).
fn block(n: usize, solid: bool) -> Simulation<3> {
    let mut s = fixtures::block::<3>(n, solid).unwrap();
    s.options.balsara = true;
    s.options.xsph = Some(0.1);
    if !solid {
        let wall = 2.0 / n as f64;
        let p = &mut s.particles;
        for i in 0..p.len() {
            if p.x[i].iter().any(|&c| c < wall || c > 1.0 - wall) {
                p.fixed[i] = true;
                p.v[i] = [0.0; 3];
            }
        }
    }
    s
}

/// The steps run inside a two-thread pool, as the run driver does: a parallel loop started
/// from outside a rayon pool goes through rayon's injector queue, which allocates a block now
/// and then (a scheduler detail, not a buffer of the step).
#[test]
fn warm_steps_allocate_nothing() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        for solid in [false, true] {
            check(block(16, solid), &format!("solid = {solid}"));
        }
        check(ring_block(64), "r-z");
    });
}

/// The 2-D solid block as an r-z body against the axis (ring masses 2 pi r rho dA), so that
/// the axis images and the axis factor's sums are in every step.
fn ring_block(n: usize) -> Simulation<2> {
    let mut s = fixtures::block::<2>(n, true).unwrap();
    let p = &mut s.particles;
    for i in 0..p.len() {
        p.mass[i] *= std::f64::consts::TAU * p.x[i][0];
    }
    s.options.axisymmetric = true;
    s
}

fn check<const D: usize>(mut s: Simulation<D>, case: &str) {
    // 16^3 = 4096 particles (64^2 in r-z): enough pairs for the pass to run on every thread.
    for _ in 0..3 {
        s.step().unwrap();
    }
    let builds = s.list_builds;
    ALLOCATIONS.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::Relaxed);
    for _ in 0..10 {
        s.step().unwrap();
    }
    // A stretch beyond the skin (a uniform shift would not do: the list follows relative
    // motion): the next step must rebuild the list.
    for x in &mut s.particles.x {
        x[0] *= 1.05;
    }
    s.step().unwrap();
    COUNTING.store(false, Ordering::Relaxed);
    assert!(s.list_builds > builds);
    let n = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(n, 0, "{case}: {n} allocations in 11 warm steps");
}
