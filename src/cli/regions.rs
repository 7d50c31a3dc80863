//! `linemorph regions`: the face box and windows over the photo, and as JSON.

use std::path::PathBuf;

use clap::Args;

use linemorph::face::regions_json;
use linemorph::render::regions_overlay;

use super::input::{load, PhotoArgs};
use super::output::{check_distinct, check_not_input, png_bytes, Staged};
use super::CliError;

/// Arguments of `linemorph regions`.
#[derive(Args, Debug)]
pub struct RegionsArgs {
    #[command(flatten)]
    photo: PhotoArgs,
    /// Output PNG: the photo with the labelled windows drawn over it.
    #[arg(short, long, value_name = "OVERLAY.png")]
    output: PathBuf,
    /// Also write the windows as JSON, in the form `--regions` reads back.
    #[arg(long, value_name = "REGIONS.json")]
    json: Option<PathBuf>,
}

/// Runs `linemorph regions`.
pub fn run(a: RegionsArgs) -> Result<(), CliError> {
    let mut inputs = vec![a.photo.photo.as_path()];
    if let Some(r) = &a.photo.regions {
        inputs.push(r.as_path());
    }
    check_not_input(&a.output, &inputs)?;
    if let Some(j) = &a.json {
        check_not_input(j, &inputs)?;
        check_distinct(&[&a.output, j])?;
    }
    let photo = load(&a.photo)?;
    let img = regions_overlay(&photo.rgb, &photo.layout);
    // The overlay and the JSON are renamed into place together.
    let mut out = Staged::default();
    out.add(&a.output, &png_bytes(&img)?)?;
    if let Some(path) = &a.json {
        out.add(path, regions_json(&photo.layout).as_bytes())?;
    }
    out.commit()
}
