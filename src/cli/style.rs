//! `linemorph style`: list, check and preview style files; and the one
//! place the other commands turn `--style NAME|FILE` into a style.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};

use linemorph::style::{
    builtin, builtin_names, builtin_source, parse_style, Style, StyleErrors, MAX_STYLE_BYTES,
};

use super::CliError;

/// Reads a style file's text, refusing files over the size limit before
/// reading them.
fn read_style_text(path: &Path) -> Result<String, CliError> {
    let meta =
        std::fs::metadata(path).map_err(|e| CliError::io(path, format!("cannot read: {e}")))?;
    if meta.len() > MAX_STYLE_BYTES as u64 {
        return Err(CliError::io(
            path,
            format!(
                "the style file is {} bytes; the limit is {MAX_STYLE_BYTES}",
                meta.len()
            ),
        ));
    }
    std::fs::read_to_string(path).map_err(|e| CliError::io(path, format!("cannot read: {e}")))
}

/// Parses a style file; `extends` names a built-in or a file relative to
/// this file's folder.
fn parse_style_file(path: &Path) -> Result<Result<Style, StyleErrors>, CliError> {
    let text = read_style_text(path)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut resolve = |name: &str| -> Option<String> {
        if let Some(src) = builtin_source(name) {
            return Some(src.to_string());
        }
        read_style_text(&dir.join(name)).ok()
    };
    Ok(parse_style(&text, &mut resolve))
}

/// `-s`/`--style`, as every command that draws takes it.
#[derive(clap::Args, Debug, Clone)]
pub struct StyleArg {
    /// Style: a built-in name (line-drawing, pen-and-ink, two-tone) or a style file.
    #[arg(
        short = 's',
        long = "style",
        value_name = "NAME|FILE",
        default_value = "line-drawing"
    )]
    pub name: String,
}

impl Default for StyleArg {
    fn default() -> Self {
        StyleArg {
            name: "line-drawing".into(),
        }
    }
}

impl StyleArg {
    /// The style it names, read and checked.
    pub fn load(&self) -> Result<Style, CliError> {
        load_style(&self.name)
    }
}

/// The style named by `--style`: a built-in name, or a style file.
pub fn load_style(arg: &str) -> Result<Style, CliError> {
    if let Some(s) = builtin(arg) {
        return Ok(s);
    }
    let path = Path::new(arg);
    if !path.exists() {
        return Err(CliError::usage(format!(
            "no style `{arg}`: not a built-in ({}) and no such file",
            builtin_names().join(", ")
        )));
    }
    match parse_style_file(path)? {
        Ok(s) => Ok(s),
        Err(errors) => {
            let first = errors.0.first().map(|e| e.to_string()).unwrap_or_default();
            let more = errors.0.len().saturating_sub(1);
            let tail = if more > 0 {
                format!(" (and {more} more; `linemorph style check {arg}` lists them)")
            } else {
                String::new()
            };
            Err(CliError::io(path, format!("{first}{tail}")))
        }
    }
}

/// Arguments of `linemorph style`.
#[derive(Args, Debug)]
pub struct StyleArgs {
    #[command(subcommand)]
    command: StyleCommand,
}

#[derive(Subcommand, Debug)]
enum StyleCommand {
    /// List the built-in styles and the style files in a folder.
    List {
        /// Folder of style files (*.toml).
        #[arg(default_value = "styles")]
        dir: PathBuf,
    },
    /// Check a style file: exit 0 when valid, else print every error with line and column.
    Check {
        /// The style file.
        file: PathBuf,
    },
    /// Render a style on a photo (default: the bundled Grace Hopper sample) as a PNG sheet.
    Preview(super::preview::PreviewArgs),
}

/// Runs `linemorph style`.
pub fn run(a: StyleArgs) -> Result<(), CliError> {
    match a.command {
        StyleCommand::List { dir } => list(&dir),
        StyleCommand::Check { file } => check(&file),
        StyleCommand::Preview(p) => super::preview::run(p),
    }
}

fn list(dir: &Path) -> Result<(), CliError> {
    for name in builtin_names() {
        out!("{name:<24} built-in");
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for f in files {
        let state = match parse_style_file(&f) {
            Ok(Ok(s)) if !s.name.is_empty() => format!("ok ({})", s.name),
            Ok(Ok(_)) => "ok".to_string(),
            Ok(Err(e)) => format!("{} error(s)", e.0.len()),
            Err(e) => e.message,
        };
        out!("{:<24} {state}", f.display());
    }
    Ok(())
}

fn check(file: &Path) -> Result<(), CliError> {
    match parse_style_file(file)? {
        Ok(s) => {
            let name = if s.name.is_empty() {
                String::new()
            } else {
                format!(" ({})", s.name)
            };
            out!("{}: ok{name}", file.display());
            Ok(())
        }
        Err(errors) => {
            for e in &errors.0 {
                let hint = e
                    .suggestion
                    .as_ref()
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                say!(
                    "linemorph: {}:{}:{}: {}{hint}",
                    file.display(),
                    e.line,
                    e.column,
                    e.message
                );
            }
            Err(CliError {
                path: Some(file.display().to_string()),
                message: format!("{} error(s)", errors.0.len()),
                code: 1,
            })
        }
    }
}
