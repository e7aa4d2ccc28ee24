//! A global allocator that counts allocations, for the "no allocation after warm-up" tests.
//! A test crate that uses it installs it with `#[global_allocator]` and holds a single test.
//!
//! Two counts, neither of which sees the test harness's own threads: libtest's main thread
//! allocates when it first blocks waiting for the test's result, and on a loaded machine that
//! can fall inside a measured window (CI, stop 18: 4 such allocations failed the integrators'
//! test). [`thread_allocations`] counts the calling thread; [`counted_allocations`] counts
//! every thread that called [`count_this_thread`] (the test's thread and the workers of a
//! rayon pool built with `start_handler(|_| count_this_thread())`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

pub struct Counting;
static COUNTED_ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Allocations made so far by this thread (const-initialised: reading it never allocates).
    static THREAD_ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// Whether this thread's allocations go into [`COUNTED_ALLOCATIONS`].
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

/// Adds the calling thread's future allocations to [`counted_allocations`].
#[allow(dead_code)]
pub fn count_this_thread() {
    COUNTED.with(|counted| counted.set(true));
}

/// Allocations made so far by the threads that called [`count_this_thread`].
#[allow(dead_code)]
pub fn counted_allocations() -> usize {
    COUNTED_ALLOCATIONS.load(Ordering::Relaxed)
}

/// Allocations made so far by the calling thread: for code that runs on one thread (a
/// one-thread rayon pool, or code without threads).
#[allow(dead_code)]
pub fn thread_allocations() -> usize {
    THREAD_ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: a thread being torn down has no thread-locals left, and still allocates.
        let _ = THREAD_ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        if COUNTED.try_with(Cell::get).unwrap_or(false) {
            COUNTED_ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}
