//! The command-line interface: argument parsing, reading inputs, writing
//! outputs and reporting errors. The library underneath knows no files.

/// Prints a line on stderr. A closed stderr (`linemorph … 2>&1 | head`)
/// loses the line but must not stop the job, as `eprintln!` would by
/// panicking.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// Prints a line on stdout; a reader that has gone (`… | head -1`) loses
/// the rest, as with `say!`.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

pub mod animate;
pub mod batch;
pub mod demo;
pub mod edges;
pub mod input;
pub mod output;
pub mod portrait;
pub mod preview;
pub mod progress;
pub mod regions;
pub mod style;

use std::fmt;
use std::path::Path;

use clap::{Parser, Subcommand};

/// A failure to report: one line on stderr and an exit code.
#[derive(Debug)]
pub struct CliError {
    /// The file the problem is about, if any.
    pub path: Option<String>,
    /// What is wrong, and where possible what to do.
    pub message: String,
    /// 2 for usage errors, 1 for input/output errors.
    pub code: i32,
}

impl CliError {
    /// An input or output problem with a file.
    pub fn io(path: &Path, message: String) -> Self {
        CliError {
            path: Some(path.display().to_string()),
            message,
            code: 1,
        }
    }

    /// A usage problem (a bad flag value).
    pub fn usage(message: String) -> Self {
        CliError {
            path: None,
            message,
            code: 2,
        }
    }

    /// A usage problem about a file argument.
    pub fn usage_at(path: &Path, message: String) -> Self {
        CliError {
            path: Some(path.display().to_string()),
            message,
            code: 2,
        }
    }

    /// Something that should not happen; reported, never a panic.
    pub fn internal(message: String) -> Self {
        CliError {
            path: None,
            message,
            code: 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.path {
            Some(p) => write!(f, "linemorph: {p}: {}", self.message),
            None => write!(f, "linemorph: {}", self.message),
        }
    }
}

/// linemorph: line-drawing portraits from face photographs that keep the
/// fine lines of a face (wrinkles, creases, freckles).
#[derive(Parser, Debug)]
#[command(name = "linemorph", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    /// No progress bar (it is drawn only when stderr is a terminal anyway).
    #[arg(short, long, global = true)]
    quiet: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a styled portrait (SVG or PNG): the two-tone regions and the detail strokes.
    Portrait(portrait::PortraitArgs),
    /// Draw the face box and the five windows over the photo, and write them as JSON.
    Regions(regions::RegionsArgs),
    /// Contact sheet of one window and what each edge operator finds in it.
    Edges(edges::EdgesArgs),
    /// Morph through portraits of one face, two or more expressions (animated SVG, GIF, player or PNG frames).
    Animate(animate::AnimateArgs),
    /// Morph two line images directly (PNG or SVG line art of one size), by pixels or by strokes.
    Morph(animate::MorphArgs),
    /// Render every photo of a folder or list in one style, on all cores, resumable (--shard I/N for job arrays).
    Batch(batch::BatchArgs),
    /// List, check and preview style files.
    Style(style::StyleArgs),
    /// Render every bundled sample into a folder, in every built-in style.
    Demo(demo::DemoArgs),
}

impl Cli {
    /// Runs the chosen command.
    pub fn run(self) -> Result<(), CliError> {
        match self.command {
            Command::Portrait(a) => portrait::run(a),
            Command::Regions(a) => regions::run(a),
            Command::Edges(a) => edges::run(a),
            Command::Animate(a) => animate::run(a, self.quiet),
            Command::Morph(a) => animate::run_morph(a, self.quiet),
            Command::Style(a) => style::run(a),
            Command::Batch(a) => batch::run(a, self.quiet),
            Command::Demo(a) => demo::run(a, self.quiet),
        }
    }
}
