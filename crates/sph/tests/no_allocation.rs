//! A warm run allocates nothing per step (issue 4: "no allocation in the step"): every buffer
//! of the step, the pair pass and the neighbour search is kept and reused. Counted with a
//! global allocator that tallies every allocation on every thread while steps run. (The search
//! grows its grid and pair list with headroom when the cloud's box or pair count grows; a
//! steady run stays inside it.)

use ricochet_sph::{
    ArtificialStress, Eos, Options, Particles, Simulation, SphMaterial, Strength, Yield,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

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

/// A block of n^3 particles with a shear-and-compression velocity field, as a solid with every
/// option on (strength, artificial stress, Balsara, XSPH) or as a gas.
fn block(n: usize, solid: bool) -> Simulation<3> {
    let dx = 1.0 / n as f64;
    let mut p = Particles::<3>::default();
    for k in 0..n * n * n {
        let x = [
            ((k % n) as f64 + 0.5) * dx,
            ((k / n % n) as f64 + 0.5) * dx,
            ((k / (n * n)) as f64 + 0.5) * dx,
        ];
        let v = [0.05 * (6.0 * x[1]).sin(), -0.02 * x[1], 0.01 * x[0]];
        p.push(x, v, dx.powi(3), 1.0, 0.1, 1.3 * dx, 0, 0);
    }
    let mut o = Options {
        balsara: true,
        xsph: Some(0.1),
        ..Options::default()
    };
    let mat = if solid {
        o.artificial_stress = Some(ArtificialStress {
            epsilon: 0.3,
            exponent: 4,
            spacing: dx,
        });
        SphMaterial {
            name: "solid",
            eos: Eos::MieGruneisen {
                rho0: 1.0,
                c0: 1.0,
                s: 1.3,
                gamma0: 2.0,
                p_min: -0.1,
            },
            density_bounds: (0.1, 10.0),
            strength: Some(Strength {
                shear_modulus: 0.3,
                yield_model: Yield::VonMises(0.01),
                damage: None,
            }),
        }
    } else {
        SphMaterial::fluid("gas", Eos::IdealGas { gamma: 1.4 }, (1e-3, 1e3))
    };
    Simulation::new(p, vec![mat], o).unwrap()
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
            check(solid);
        }
    });
}

fn check(solid: bool) {
    // 16^3 = 4096 particles: enough pairs for the pass to run on every thread.
    let mut s = block(16, solid);
    for _ in 0..3 {
        s.step().unwrap();
    }
    let builds = s.list_builds;
    ALLOCATIONS.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::Relaxed);
    for _ in 0..10 {
        s.step().unwrap();
    }
    // A uniform shift beyond the skin: the next step must rebuild the list.
    for x in &mut s.particles.x {
        x[0] += 0.05;
    }
    s.step().unwrap();
    COUNTING.store(false, Ordering::Relaxed);
    assert!(s.list_builds > builds);
    let n = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(n, 0, "solid = {solid}: {n} allocations in 11 warm steps");
}
