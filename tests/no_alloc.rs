//! The RHS evaluation never allocates, and the integrator allocates only its
//! buffers, once, whatever the length of the run (a counting global allocator,
//! counting the test's own thread).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use rwiv::{AeroData, CableRivuletModel, ControlCase, OdeSystem, Params, dopri5};

struct Counting;

thread_local! {
    // Per thread, so the test harness's own threads do not count; a const-initialised
    // Cell has no destructor, so reading it inside the allocator allocates nothing.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn rhs_and_step_loop_do_not_allocate() {
    let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
    let damper = rwiv::control::build(&model, ControlCase::Passive)
        .unwrap()
        .unwrap();
    let z = model.initial_state();
    let mut dz = vec![0.0; z.len()];
    let mut system = model.system(Some(damper.as_ref()));
    let before = allocations();
    for i in 0..1000 {
        system.rhs(i as f64 * 1e-3, &z, &mut dz);
    }
    assert_eq!(allocations() - before, 0, "RHS evaluations allocated");

    let opts = model.solver_options();
    let mut count = |t_end: f64| {
        let mut y = z.clone();
        let before = allocations();
        let stats = dopri5(&mut system, 0.0, &mut y, t_end, &[], &opts, |_, _| {}).unwrap();
        (allocations() - before, stats.n_accepted)
    };
    let (short, short_steps) = count(1.0);
    let (long, long_steps) = count(20.0);
    assert!(long_steps > 10 * short_steps);
    assert_eq!(short, long, "allocations grow with the number of steps");
    assert!(short <= 3, "{short} allocations for the buffers");
}
