//! `linemorph edges`: a contact sheet of one window under every operator.

use std::path::PathBuf;

use clap::Args;

use linemorph::face::WindowName;
use linemorph::portrait::{crop, window_edges};
use linemorph::raster::edges::EdgeOperator;
use linemorph::raster::resize::enlarge;
use linemorph::render::edge_sheet;

use super::input::{load, AnalysisArgs, PhotoArgs};
use super::output::{check_not_input, png_bytes, write_atomic};
use super::CliError;

/// Arguments of `linemorph edges`.
#[derive(Args, Debug)]
pub struct EdgesArgs {
    #[command(flatten)]
    photo: PhotoArgs,
    /// The window to examine: LE, RE, LC, RC or FH.
    #[arg(long, value_name = "NAME", default_value = "LE", value_parser = parse_window)]
    window: WindowName,
    /// Output PNG contact sheet.
    #[arg(short, long, value_name = "SHEET.png")]
    output: PathBuf,
    #[command(flatten)]
    analysis: AnalysisArgs,
}

fn parse_window(s: &str) -> Result<WindowName, String> {
    WindowName::from_name(s)
        .ok_or_else(|| format!("unknown window `{s}`; windows are LE, RE, LC, RC, FH"))
}

/// Runs `linemorph edges`.
pub fn run(a: EdgesArgs) -> Result<(), CliError> {
    check_not_input(&a.output, &[a.photo.photo.as_path()])?;
    let mut opts = a.analysis.options()?;
    let photo = load(&a.photo)?;
    let win = *photo
        .layout
        .window(a.window)
        .ok_or_else(|| CliError::internal("the layout lacks a window".into()))?;
    let big = enlarge(&crop(&photo.luma, &win), opts.enlarge);
    let results: Vec<(String, _)> = EdgeOperator::ALL
        .iter()
        .map(|&op| {
            opts.operator = op;
            (
                op.name().to_uppercase(),
                window_edges(&photo.luma, &win, &opts),
            )
        })
        .collect();
    let label = format!("WINDOW {}", a.window.as_str());
    let sheet = edge_sheet(&big, &label, &results);
    write_atomic(&a.output, &png_bytes(&sheet)?)
}
