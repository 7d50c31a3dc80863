//! libFuzzer target `svg`: see [`linemorph_fuzz::svg`].
//!
//! `art::render_svg` catches panics inside usvg, resvg and tiny-skia (bugs
//! there that a document can reach) and reports them as errors, but
//! libFuzzer's panic hook aborts on every panic, caught or not. So the first
//! input installs a hook that lets those unwind to the catch and aborts on
//! any other panic, which is a bug of ours.
#![no_main]

use libfuzzer_sys::fuzz_target;

static HOOK: std::sync::Once = std::sync::Once::new();

fuzz_target!(|data: &[u8]| {
    HOOK.call_once(|| {
        let fuzzer_hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let caught = info.location().is_some_and(|l| {
                ["/usvg-", "/resvg-", "/tiny-skia"]
                    .iter()
                    .any(|dep| l.file().contains(dep))
            });
            if !caught {
                fuzzer_hook(info);
            }
        }));
    });
    linemorph_fuzz::svg(data)
});
