//! The step loop allocates nothing, and parsing a hostile file takes no more memory than the
//! documented worst case: counted by a global allocator, allocations and bytes in use.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ruch::core::Integrator;
use ruch::run::Run;

struct Counting;

thread_local! {
    /// Allocations made by this thread: the harness's own threads allocate too, and must not count.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// Bytes this thread holds now (its frees of other threads' blocks can take it below 0), and
    /// the most it has held since [`held_at_most`] began.
    static HELD: Cell<(isize, isize)> = const { Cell::new((0, 0)) };
}

/// Counts one allocation on the current thread. `try_with`, because the allocator still runs
/// while a thread's locals are torn down, where `with` would panic.
fn count() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

/// Counts `bytes` more held (fewer when negative) on the current thread.
fn hold(bytes: isize) {
    let _ = HELD.try_with(|held| {
        let (now, most) = held.get();
        held.set((now + bytes, most.max(now + bytes)));
    });
}

/// What `work` gives, and the most bytes this thread held while it ran, above what it held
/// before.
fn held_at_most<T>(work: impl FnOnce() -> T) -> (T, usize) {
    let start = HELD.with(|held| {
        let (now, _) = held.get();
        held.set((now, now));
        now
    });
    let result = work();
    (result, (HELD.with(Cell::get).1 - start).max(0) as usize)
}

/// Allocations the current thread has made so far.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        hold(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        hold(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // Counted as grown in place, as the allocator grows large blocks (by remapping them).
        hold(new_size as isize - layout.size() as isize);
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

#[test]
fn parsing_a_hostile_file_holds_no_more_than_the_documented_worst_case() {
    let held = |item: &str| {
        let text = super::limits::filled(item);
        let (parsed, held) = held_at_most(|| ruch::lesson::Lesson::parse(&text, "x.toml"));
        assert!(parsed.is_err(), "{item}: x is no key of a lesson");
        held
    };
    // docs/lessons.md, "Limits": the worst case, a 4 MiB file of one dense array, peaks at
    // 314 MiB of resident memory (a little less than the blocks asked for).
    let worst = held("1,");
    assert!(worst < 330 << 20, "{} MiB", worst >> 20);
    // Each of these once held up to 2 GB.
    for item in [
        "{a.b.c.d.e.f.g.h.i.j=1},",
        "{a=1},",
        "{a.b=1},",
        "{},",
        "[],",
        "[[]],",
        "[1],",
    ] {
        assert!(held(item) <= worst, "{item}: {} MiB", held(item) >> 20);
    }
}
