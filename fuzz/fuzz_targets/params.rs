//! Fuzz target `params`: see `rov_oc_fuzz::params`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rov_oc_fuzz::params(data));
