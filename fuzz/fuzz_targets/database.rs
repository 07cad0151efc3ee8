//! Fuzz target `database`: see `rov_oc_fuzz::database`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rov_oc_fuzz::database(data));
