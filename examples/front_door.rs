//! A portrait and an animation through the library's front door:
//! `cargo run --release --example front_door -- A.jpg B.jpg OUT_DIR`
//! writes `portrait.svg`, `portrait.png`, `morph.svg` and `morph.gif`.

use linemorph::style::Style;
use linemorph::{Animation, AnimationOptions, Portrait};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [a, b, out] = args.as_slice() else {
        return Err("usage: front_door A.jpg B.jpg OUT_DIR".into());
    };
    let out = std::path::Path::new(out);
    let style: Style = linemorph::style::builtin("line-drawing").ok_or("no such style")?;
    let pa = Portrait::from_photo(&image::open(a)?.to_rgb8());
    let pb = Portrait::from_photo(&image::open(b)?.to_rgb8());

    std::fs::write(out.join("portrait.svg"), pa.svg(&style))?;
    pa.raster(&style)
        .ok_or("too large")?
        .save(out.join("portrait.png"))?;

    let opts = AnimationOptions {
        steps: 20,
        ..AnimationOptions::default()
    };
    let anim = Animation::from_portraits(&[pa, pb], &style, opts, true)?;
    std::fs::write(out.join("morph.svg"), anim.svg()?)?;
    let gif = std::fs::File::create(out.join("morph.gif"))?;
    anim.gif(std::io::BufWriter::new(gif), &mut |_| {})?;
    println!("{} frames of {:?}", anim.frame_count(), anim.size());
    Ok(())
}
