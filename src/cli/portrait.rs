//! `linemorph portrait`: the portrait as a PNG, and optionally its FLRec.

use std::path::PathBuf;

use clap::Args;

use linemorph::portrait::analyze;
use linemorph::render::{render_portrait, View};

use super::input::{load, parse_frect, AnalysisArgs, LodArgs, PhotoArgs};
use super::output::{check_not_input, png_bytes, write_atomic};
use super::CliError;

/// Arguments of `linemorph portrait`.
#[derive(Args, Debug)]
pub struct PortraitArgs {
    #[command(flatten)]
    photo: PhotoArgs,
    /// Output PNG.
    #[arg(short, long, value_name = "OUT.png")]
    output: PathBuf,
    /// Also write the feature-line record as JSON.
    #[arg(long, value_name = "FLREC.json")]
    flrec: Option<PathBuf>,
    #[command(flatten)]
    analysis: AnalysisArgs,
    #[command(flatten)]
    lod: LodArgs,
    /// Render only this region of the photo (pixels), enlarged by --zoom.
    #[arg(long, value_name = "X,Y,W,H", value_parser = parse_frect)]
    view: Option<[f32; 4]>,
    /// Zoom factor of the view; line-length thresholds shrink by it, so finer lines appear.
    #[arg(long, value_name = "Z", default_value_t = 1.0)]
    zoom: f32,
    /// Draw the two-tone illustration only (the PNG is exactly the two-tone bitmap).
    #[arg(long)]
    no_details: bool,
}

/// Runs `linemorph portrait`.
pub fn run(a: PortraitArgs) -> Result<(), CliError> {
    if !(a.zoom > 0.0 && a.zoom <= 64.0) {
        return Err(CliError::usage(format!(
            "--zoom must be within (0, 64], got {}",
            a.zoom
        )));
    }
    let mut inputs = vec![a.photo.photo.as_path()];
    if let Some(r) = &a.photo.regions {
        inputs.push(r.as_path());
    }
    check_not_input(&a.output, &inputs)?;
    if let Some(f) = &a.flrec {
        check_not_input(f, &inputs)?;
    }
    let opts = a.analysis.options()?;
    let photo = load(&a.photo)?;
    let (w, h) = photo.rgb.dimensions();
    let view = match a.view {
        Some([x, y, vw, vh]) => View {
            x,
            y,
            w: vw,
            h: vh,
            zoom: a.zoom,
        },
        None => View {
            zoom: a.zoom,
            ..View::whole(w, h)
        },
    };
    let (ow, oh) = view.output_size();
    if ow as u64 * oh as u64 > 100_000_000 {
        return Err(CliError::usage(format!(
            "the output would be {ow}×{oh} pixels; reduce --zoom or --view"
        )));
    }
    let analysis = analyze(&photo.luma, &photo.layout, &opts);
    let lod = a.lod.lod(&photo.layout, a.zoom)?;
    let rec = lod.apply(&analysis.flrec);
    let img = render_portrait(&analysis.two_tone, (!a.no_details).then_some(&rec), view);
    write_atomic(&a.output, &png_bytes(&img)?)?;
    if let Some(path) = &a.flrec {
        write_atomic(path, rec.to_json().as_bytes())?;
    }
    Ok(())
}
