//! libFuzzer target `regions`: see [`linemorph_fuzz::regions`].
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| linemorph_fuzz::regions(data));
