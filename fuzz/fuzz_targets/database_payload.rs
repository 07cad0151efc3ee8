//! Fuzz target `database_payload`: see `rov_oc_fuzz::database_payload`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rov_oc_fuzz::database_payload(data));
