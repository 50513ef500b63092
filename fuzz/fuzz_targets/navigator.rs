#![no_main]
//! `cargo fuzz run navigator`: the body is `waymark::fuzz::navigator` (replayed by `cargo test`).

libfuzzer_sys::fuzz_target!(|data: &[u8]| waymark::fuzz::navigator(data));
