//! A .glb held in memory (see envmap_fuzz::glb).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| envmap_fuzz::glb(data));
