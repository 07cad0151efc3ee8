//! Fuzz target `grid`: see `rov_oc_fuzz::grid`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rov_oc_fuzz::grid(data));
