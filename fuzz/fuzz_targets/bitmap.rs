//! libFuzzer target `bitmap`: see [`linemorph_fuzz::bitmap`].
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| linemorph_fuzz::bitmap(data));
