//! libFuzzer target `style`: see [`linemorph_fuzz::style`].
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| linemorph_fuzz::style(data));
