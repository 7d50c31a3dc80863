//! `linemorph demo`: every bundled sample through the portrait generator,
//! in every built-in style.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use linemorph::face::regions_json;
use linemorph::portrait::{
    analyze, line_art_scene, portrait_drawing, style_lod, Analysis, AnalysisOptions,
};
use linemorph::render::drawing::decimals_for;
use linemorph::render::paint::render_drawing;
use linemorph::render::styling::style_scene;
use linemorph::render::svg::to_svg;
use linemorph::render::{regions_overlay, View};
use linemorph::style::{builtin, builtin_names};

use super::animate::AnimateArgs;
use super::input::{load, PhotoArgs};
use super::output::{pixmap_png, png_bytes, write_atomic};
use super::CliError;

/// The two photos of one face that the demo morphs.
const MORPH_PAIR: (&str, &str) = ("woman_crying.png", "woman_smile.png");

/// Arguments of `linemorph demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Folder of sample photos.
    #[arg(long, value_name = "DIR", default_value = "samples")]
    samples: PathBuf,
    /// Output folder (created if missing).
    #[arg(short, long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
}

/// Runs `linemorph demo`.
pub fn run(a: DemoArgs, quiet: bool) -> Result<(), CliError> {
    let entries = std::fs::read_dir(&a.samples).map_err(|e| {
        CliError::io(
            &a.samples,
            format!("cannot read the samples folder ({e}); run from the repository root or give --samples DIR"),
        )
    })?;
    let mut photos: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            matches!(
                p.extension()
                    .and_then(|e| e.to_str())
                    .map(str::to_ascii_lowercase)
                    .as_deref(),
                Some("png" | "jpg" | "jpeg")
            )
        })
        .collect();
    photos.sort();
    if photos.is_empty() {
        return Err(CliError::io(
            &a.samples,
            "no JPEG or PNG photos in this folder".into(),
        ));
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| CliError::io(&a.out, format!("cannot create the folder: {e}")))?;
    for path in &photos {
        let start = Instant::now();
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let photo = load(&PhotoArgs::plain(path.clone()))?;
        let (w, h) = photo.rgb.dimensions();
        let out = |name: String| a.out.join(name);
        let overlay = regions_overlay(&photo.rgb, &photo.layout);
        write_atomic(&out(format!("{stem}.regions.png")), &png_bytes(&overlay)?)?;
        write_atomic(
            &out(format!("{stem}.regions.json")),
            regions_json(&photo.layout).as_bytes(),
        )?;
        let (mut lines, mut threshold) = (0, 0);
        // Styles that ask for the same analysis share it.
        let mut analysed: Option<(AnalysisOptions, Analysis)> = None;
        let mut red = None;
        for &style_name in builtin_names() {
            let style = builtin(style_name).ok_or_else(|| {
                CliError::internal(format!("built-in style {style_name} is missing"))
            })?;
            let opts = AnalysisOptions::default().for_style(&style);
            if analysed.as_ref().is_none_or(|(o, _)| *o != opts) {
                let red = red.get_or_insert_with(|| photo.red());
                let analysis = analyze(&photo.luma, red.as_ref(), &photo.layout, &opts);
                analysed = Some((opts, analysis));
            }
            let Some((_, analysis)) = &analysed else {
                continue;
            };
            threshold = analysis.threshold;
            let lod = style_lod(photo.layout.face.w as f32, &style);
            let (rec, drawing) = portrait_drawing(analysis, &lod, &style);
            lines = rec.lines.len();
            let view = View::whole(w, h);
            // Rounded as the SVG writes it, so the PNG draws the same points.
            let drawing = drawing.rounded(decimals_for(view.zoom));
            write_atomic(
                &out(format!("{stem}.{style_name}.svg")),
                to_svg(&drawing, view).as_bytes(),
            )?;
            let pixmap = render_drawing(&drawing, view)
                .ok_or_else(|| CliError::internal("cannot render".into()))?;
            write_atomic(
                &out(format!("{stem}.{style_name}.png")),
                &pixmap_png(&pixmap)?,
            )?;
            if style_name == "line-drawing" {
                write_atomic(&out(format!("{stem}.flrec.json")), rec.to_json().as_bytes())?;
            }
        }
        out!(
            "{stem}: {w}×{h}, threshold {}, {lines} lines ({:.2} s) -> {}/{stem}.*",
            threshold,
            start.elapsed().as_secs_f64(),
            a.out.display()
        );
    }
    // Line art as input: the second photo's line drawing, read back from
    // its SVG and restyled.
    if let Some(stem) = photos.last().and_then(|p| p.file_stem()) {
        let stem = stem.to_string_lossy();
        let svg = a.out.join(format!("{stem}.line-drawing.svg"));
        let art = load(&PhotoArgs::plain(svg.clone()))?;
        let style = builtin("pen-and-ink")
            .ok_or_else(|| CliError::internal("built-in style pen-and-ink is missing".into()))?;
        let drawing = style_scene(&line_art_scene(&art.luma, &style), &style);
        let (w, h) = art.rgb.dimensions();
        let pixmap = render_drawing(&drawing, View::whole(w, h))
            .ok_or_else(|| CliError::internal("cannot render".into()))?;
        let out = a.out.join(format!("{stem}.line-drawing.restyled.png"));
        write_atomic(&out, &pixmap_png(&pixmap)?)?;
        out!(
            "line art {} restyled in pen-and-ink -> {}",
            svg.display(),
            out.display()
        );
    }
    // The bundled expression pair, morphed.
    let (ma, mb) = (a.samples.join(MORPH_PAIR.0), a.samples.join(MORPH_PAIR.1));
    if ma.exists() && mb.exists() {
        for ext in ["svg", "gif"] {
            let start = Instant::now();
            let out = a.out.join(format!("morph.{ext}"));
            super::animate::run(
                AnimateArgs::defaults(ma.clone(), mb.clone(), out.clone()),
                quiet,
            )?;
            let size = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
            out!(
                "morph {} -> {}: {} ({} bytes, {:.2} s)",
                MORPH_PAIR.0,
                MORPH_PAIR.1,
                out.display(),
                size,
                start.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
