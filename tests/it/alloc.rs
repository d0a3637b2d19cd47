//! The step loop allocates nothing: counted by a global allocator around many steps.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ruch::core::Integrator;
use ruch::run::Run;

struct Counting;

thread_local! {
    /// Allocations made by this thread: the harness's own threads allocate too, and must not count.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts one allocation on the current thread. `try_with`, because the allocator still runs while
/// a thread's locals are torn down, where `with` would panic.
fn count() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

/// Allocations the current thread has made so far.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made on this thread by `steps` steps of `run`.
fn allocations_of<const D: usize>(run: &mut Run<D>, steps: usize) -> usize {
    let before = allocations();
    for _ in 0..steps {
        run.step();
    }
    allocations() - before
}

#[test]
fn stepping_allocates_nothing() {
    let probe = allocations();
    drop(std::hint::black_box(vec![0u8; 64]));
    assert!(allocations() > probe, "the counter sees allocations");
    let integrators = Integrator::EVERY;
    for id in ["free-fall", "oscillator", "spring-chain"] {
        let lesson = ruch::lesson::builtin(id).unwrap();
        let count = ruch::with_dimension!(lesson.dimensions, D => {
            let mut run = Run::new(lesson.scene::<D>(), &integrators, lesson.dt);
            allocations_of(&mut run, 2000)
        });
        assert_eq!(count, 0, "{id}");
    }
    let mut bench = Run::new(ruch::bench::chain(1000, 0.5), &integrators, ruch::bench::DT)
        .without_bookkeeping();
    assert_eq!(allocations_of(&mut bench, 200), 0, "the benchmark chain");
}
