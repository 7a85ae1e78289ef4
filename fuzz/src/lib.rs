//! The fuzz targets: their bodies are envmap-testkit's (`envmap_testkit::fuzz`), which
//! envmap-core's regression test replays too; here is the allocator they run under.

pub use envmap_testkit::fuzz::*;
#[cfg(fuzzing)]
use std::alloc::{GlobalAlloc, Layout, System};
#[cfg(fuzzing)]
use std::sync::atomic::{AtomicUsize, Ordering};

/// The targets' allocator: the system's, refusing any allocation that would take the
/// live heap over [`HEAP_LIMIT`]. A refusal aborts (Rust's allocation-failure handler),
/// which libFuzzer saves as a crash with the input that caused it: on stable there are
/// no sanitizer malloc hooks, and the RSS limit alone cannot say which input grew.
/// (Fuzz builds only, `cfg(fuzzing)`: the regression replay uses the usual allocator.)
#[cfg(fuzzing)]
pub struct Budgeted;

#[cfg(fuzzing)]
static LIVE: AtomicUsize = AtomicUsize::new(0);

#[cfg(fuzzing)]
unsafe impl GlobalAlloc for Budgeted {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size() > HEAP_LIMIT {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size() > HEAP_LIMIT {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let grow = new_size.saturating_sub(layout.size());
        if LIVE.fetch_add(grow, Ordering::Relaxed) + grow > HEAP_LIMIT {
            LIVE.fetch_sub(grow, Ordering::Relaxed);
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            LIVE.fetch_sub(grow, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(layout.size().saturating_sub(new_size), Ordering::Relaxed);
        }
        p
    }
}
