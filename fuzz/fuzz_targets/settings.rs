//! Fuzz target `settings`: see `rov_oc_fuzz::settings`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rov_oc_fuzz::settings(data));
