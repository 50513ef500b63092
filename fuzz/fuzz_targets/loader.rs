#![no_main]
//! `cargo fuzz run loader`: the body is `waymark::fuzz::loader` (replayed by `cargo test`).

libfuzzer_sys::fuzz_target!(|data: &[u8]| waymark::fuzz::loader(data));
