//! Fuzz target `scenario`: see `rov_oc_fuzz::scenario`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rov_oc_fuzz::scenario(data));
