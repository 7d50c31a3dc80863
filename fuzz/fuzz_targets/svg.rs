//! libFuzzer target `svg`: see [`linemorph_fuzz::svg`].
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| linemorph_fuzz::svg(data));
