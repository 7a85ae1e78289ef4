//! `peak TARGET FILE...`: replay inputs through a target's code and print those whose
//! peak heap (or largest single allocation) goes over the fuzzing budget: libFuzzer on
//! stable (no sanitizer, so no malloc hooks) only sees the resident size afterwards,
//! and not which input made it grow.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static LARGEST: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((target, files)) = args.split_first() else {
        eprintln!("usage: peak TARGET FILE...");
        std::process::exit(2);
    };
    let run: fn(&[u8]) = match target.as_str() {
        "env_image" => envmap_fuzz::env_image,
        "env_faces" => envmap_fuzz::env_faces,
        "gltf_json" => envmap_fuzz::gltf_json,
        "glb" => envmap_fuzz::glb,
        other => panic!("unknown target {other}"),
    };
    let limit = 2 * envmap_fuzz::BUDGET as usize;
    let mut over = 0;
    for f in files {
        let Ok(bytes) = std::fs::read(f) else { continue };
        let base = LIVE.load(Ordering::Relaxed);
        PEAK.store(base, Ordering::Relaxed);
        LARGEST.store(0, Ordering::Relaxed);
        let _ = std::panic::catch_unwind(|| run(&bytes));
        let peak = PEAK.load(Ordering::Relaxed) - base;
        let largest = LARGEST.load(Ordering::Relaxed);
        if peak > limit {
            over += 1;
            println!("{f}: peak {} MiB, largest allocation {} MiB", peak >> 20, largest >> 20);
        }
    }
    eprintln!("{} inputs, {over} over {} MiB", files.len(), limit >> 20);
}
