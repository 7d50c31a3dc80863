//! libFuzzer target `photo`: see [`linemorph_fuzz::photo`].
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| linemorph_fuzz::photo(data));
