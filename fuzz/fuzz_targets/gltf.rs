#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| crepuscular_fuzz_targets::gltf(data));
