//! Six faces as an environment (see envmap_fuzz::env_faces).
#![no_main]

#[cfg(fuzzing)]
#[global_allocator]
static HEAP: envmap_fuzz::Budgeted = envmap_fuzz::Budgeted;

libfuzzer_sys::fuzz_target!(|data: &[u8]| envmap_fuzz::env_faces(data));
