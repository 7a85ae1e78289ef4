//! A .gltf held in memory (see envmap_fuzz::gltf_json).
#![no_main]

#[cfg(fuzzing)]
#[global_allocator]
static HEAP: envmap_fuzz::Budgeted = envmap_fuzz::Budgeted;

libfuzzer_sys::fuzz_target!(|data: &[u8]| envmap_fuzz::gltf_json(data));
