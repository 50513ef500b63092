#![no_main]
//! `cargo fuzz run hall_decoder`: the body is `waymark::fuzz::hall_decoder` (replayed by `cargo test`).

libfuzzer_sys::fuzz_target!(|data: &[u8]| waymark::fuzz::hall_decoder(data));
