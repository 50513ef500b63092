#![no_main]
//! `cargo fuzz run log_reader`: the body is `waymark::fuzz::log_reader` (replayed by `cargo test`).

libfuzzer_sys::fuzz_target!(|data: &[u8]| waymark::fuzz::log_reader(data));
