//! `linemorph demo`: every bundled sample through the portrait generator.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use linemorph::face::regions_json;
use linemorph::portrait::{analyze, AnalysisOptions};
use linemorph::render::{regions_overlay, render_portrait, View};

use super::input::{load, LodArgs, PhotoArgs};
use super::output::{png_bytes, write_atomic};
use super::CliError;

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
pub fn run(a: DemoArgs) -> Result<(), CliError> {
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
    let lod_args = LodArgs {
        min_length: None,
        window_min_length: Vec::new(),
        no_dots: false,
    };
    for path in &photos {
        let start = Instant::now();
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let photo = load(&PhotoArgs {
            photo: path.clone(),
            face: None,
            regions: None,
        })?;
        let analysis = analyze(&photo.luma, &photo.layout, &AnalysisOptions::default());
        let rec = lod_args.lod(&photo.layout, 1.0)?.apply(&analysis.flrec);
        let (w, h) = photo.rgb.dimensions();
        let portrait = render_portrait(&analysis.two_tone, Some(&rec), View::whole(w, h));
        write_atomic(&a.out.join(format!("{stem}.png")), &png_bytes(&portrait)?)?;
        let overlay = regions_overlay(&photo.rgb, &photo.layout);
        write_atomic(
            &a.out.join(format!("{stem}.regions.png")),
            &png_bytes(&overlay)?,
        )?;
        write_atomic(
            &a.out.join(format!("{stem}.regions.json")),
            regions_json(&photo.layout).as_bytes(),
        )?;
        write_atomic(
            &a.out.join(format!("{stem}.flrec.json")),
            rec.to_json().as_bytes(),
        )?;
        println!(
            "{stem}: {w}×{h}, threshold {}, {} lines, {} dots ({:.2} s) -> {}/{stem}.png",
            analysis.threshold,
            rec.lines.len(),
            rec.dots.len(),
            start.elapsed().as_secs_f64(),
            a.out.display()
        );
    }
    Ok(())
}
