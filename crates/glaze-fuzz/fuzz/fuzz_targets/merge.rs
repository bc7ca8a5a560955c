#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| glaze_fuzz::merge(data));
