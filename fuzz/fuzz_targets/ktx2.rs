//! A KTX2 cube map, every level decoded (see envmap_fuzz::ktx2).
#![no_main]

#[cfg(fuzzing)]
#[global_allocator]
static HEAP: envmap_fuzz::Budgeted = envmap_fuzz::Budgeted;

libfuzzer_sys::fuzz_target!(|data: &[u8]| envmap_fuzz::ktx2(data));
