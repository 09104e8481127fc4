//! The stepping loop allocates nothing: a counting global allocator around
//! `CoupledStepper::step` (this test binary only).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn coupled_step_allocates_nothing() {
    // Two trucks with damped tyres (the Woodbury path) on a rough deck, and
    // the undamped rigid bar of Example 1.
    for (config, overrides) in [
        ("two-trucks.toml", &[][..]),
        ("example1-case1.toml", &[]),
        ("moving-force.toml", &[]),
        ("example2.toml", &[]),
        // Continuous three-span plate, two lanes, independent wheel tracks,
        // named probes; and the same deck as independent spans.
        ("three-span-two-lane.toml", &[]),
        (
            "three-span-two-lane.toml",
            &["bridge.continuity=\"simple-spans\""],
        ),
    ] {
        let (_, sc) = common::scenario(config, overrides);
        let mut stepper =
            vbi::solver::coupled::CoupledStepper::new(&sc.model.problem, sc.dt).expect("stepper");
        stepper.step();
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let steps = sc.steps.min(2000);
        let mut checksum = 0.0;
        for _ in 0..steps {
            stepper.step();
            let snap = stepper.snapshot();
            checksum += sc.model.probe.dynamic(snap).0 + sc.model.probe.static_deflection(snap);
            for p in &sc.model.probes {
                checksum += p.dynamic(snap).0;
            }
        }
        let after = ALLOCATIONS.load(Ordering::Relaxed);
        assert!(checksum.is_finite());
        assert_eq!(
            after - before,
            0,
            "{config}: {} allocations in {steps} steps",
            after - before
        );
        println!("{config}: {steps} steps, 0 allocations");
    }
}
