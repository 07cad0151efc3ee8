//! Fuzz target `import`: see `rov_oc_fuzz::import`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rov_oc_fuzz::import(data));
