//! `linemorph style preview`: a style on a photo, beside the photo.

use std::path::PathBuf;

use clap::Args;
use image::{imageops, Rgb, RgbImage};

use linemorph::portrait::{analyze, portrait_drawing, style_lod, AnalysisOptions};
use linemorph::render::font::{draw_text, text_height};
use linemorph::render::paint::{render_drawing, to_rgb};
use linemorph::render::View;

use super::input::{load, PhotoArgs};
use super::output::{check_not_input, png_bytes, write_atomic};
use super::style::load_style;
use super::CliError;

/// Arguments of `linemorph style preview`.
#[derive(Args, Debug)]
pub struct PreviewArgs {
    /// The style: a built-in name or a style file.
    style: String,
    /// The photo to render (default: samples/grace_hopper.jpg).
    photo: Option<PathBuf>,
    /// Output PNG sheet.
    #[arg(short, long, value_name = "SHEET.png")]
    output: PathBuf,
}

/// Height of the face views on the sheet, pixels.
const VIEW_HEIGHT: f32 = 480.0;

/// Runs `linemorph style preview`.
pub fn run(a: PreviewArgs) -> Result<(), CliError> {
    let photo_path = a
        .photo
        .clone()
        .unwrap_or_else(|| PathBuf::from("samples/grace_hopper.jpg"));
    check_not_input(
        &a.output,
        &[photo_path.as_path(), std::path::Path::new(&a.style)],
    )?;
    let style = load_style(&a.style)?;
    let photo = load(&PhotoArgs::plain(photo_path))?;
    let (w, h) = photo.rgb.dimensions();
    let face = photo.layout.face.expanded(0.3, w, h);
    let zoom = VIEW_HEIGHT / face.h as f32;
    let view = View {
        x: face.x as f32,
        y: face.y as f32,
        w: face.w as f32,
        h: face.h as f32,
        zoom,
    };
    let opts = AnalysisOptions::default().for_style(&style);
    let analysis = analyze(&photo.luma, photo.red().as_ref(), &photo.layout, &opts);
    let mut lod = style_lod(photo.layout.face.w as f32, &style);
    lod.zoom = zoom.max(1.0);
    let (_, drawing) = portrait_drawing(&analysis, &lod, &style);
    let rendered = to_rgb(
        &render_drawing(&drawing, view)
            .ok_or_else(|| CliError::internal("cannot render the preview".into()))?,
    );
    let crop = imageops::crop_imm(&photo.rgb, face.x, face.y, face.w, face.h).to_image();
    let (ow, oh) = rendered.dimensions();
    let crop = imageops::resize(&crop, ow, oh, imageops::FilterType::Triangle);
    let label_h = text_height(2) + 12;
    let mut sheet = RgbImage::from_pixel(2 * ow + 24, oh + label_h + 8, Rgb([220, 220, 220]));
    imageops::replace(&mut sheet, &crop, 8, label_h as i64);
    imageops::replace(&mut sheet, &rendered, ow as i64 + 16, label_h as i64);
    let title = if style.name.is_empty() {
        a.style.clone()
    } else {
        style.name.clone()
    };
    draw_text(&mut sheet, 8, 6, &title, 2, Rgb([0, 0, 0]));
    write_atomic(&a.output, &png_bytes(&sheet)?)
}
