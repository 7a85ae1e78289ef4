//! Scene-file text (see envmap_fuzz::scene_file).
#![no_main]

#[cfg(fuzzing)]
#[global_allocator]
static HEAP: envmap_fuzz::Budgeted = envmap_fuzz::Budgeted;

libfuzzer_sys::fuzz_target!(|data: &[u8]| envmap_fuzz::scene_file(data));
