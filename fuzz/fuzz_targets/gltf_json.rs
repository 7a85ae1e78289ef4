//! A .gltf held in memory (see envmap_fuzz::gltf_json).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| envmap_fuzz::gltf_json(data));
