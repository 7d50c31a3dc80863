//! `linemorph batch`: every photo of a folder (or a list) rendered in one
//! style to a folder, on all cores, resumable, with a report; `--shard I/N`
//! splits one sorted list across machines (a job array).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use rayon::prelude::*;

use linemorph::render::paint::render_drawing;
use linemorph::render::pdf::{drawing_pdf, PageSetup};
use linemorph::render::svg::{gzip, to_svg};
use linemorph::render::View;

use super::input::{load, PhotoArgs};
use super::output::{pixmap_png, write_atomic};
use super::progress::Progress;
use super::style::StyleArg;
use super::CliError;

/// Arguments of `linemorph batch`.
#[derive(Args, Debug)]
pub struct BatchArgs {
    /// A folder of photos, or a text file listing one photo per line (relative to the list's folder; # starts a comment).
    input: PathBuf,
    /// The folder the portraits go to (created if missing): NAME.FORMAT for each photo NAME.*.
    #[arg(short, long, value_name = "OUT_DIR")]
    output: PathBuf,
    #[command(flatten)]
    style: StyleArg,
    /// The formats to write, comma-separated: svg, svgz, png, pdf.
    #[arg(long, value_name = "LIST", default_value = "svg")]
    format: String,
    /// Photos rendered at once (default: one per core).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Take only every N-th photo of the sorted list, starting at I (0-based): one shard of a job array.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard takes I/N with 0 <= I < N, got {s:?}");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

const FORMATS: [&str; 4] = ["svg", "svgz", "png", "pdf"];
const PHOTO_EXTENSIONS: [&str; 10] = [
    "jpg", "jpeg", "png", "webp", "bmp", "tif", "tiff", "gif", "svg", "svgz",
];

/// The photos to render, sorted, before sharding.
fn photos(input: &Path) -> Result<Vec<PathBuf>, CliError> {
    let cannot = |e: std::io::Error| CliError::io(input, format!("cannot read: {e}"));
    let meta = std::fs::metadata(input).map_err(cannot)?;
    let mut list: Vec<PathBuf> = if meta.is_dir() {
        std::fs::read_dir(input)
            .map_err(cannot)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.is_file()
                    && p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                        PHOTO_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str())
                    })
            })
            .collect()
    } else {
        let text = std::fs::read_to_string(input).map_err(cannot)?;
        let base = input.parent().unwrap_or(Path::new("."));
        text.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(|l| base.join(l))
            .collect()
    };
    list.sort();
    list.dedup();
    Ok(list)
}

/// What became of one photo.
struct Outcome {
    input: PathBuf,
    outputs: Vec<PathBuf>,
    seconds: f64,
    result: Result<bool, String>,
}

/// Renders one photo to every format, each output written whole or not at
/// all; `Ok(false)` when every output was already there.
fn render_one(
    photo: &Path,
    outputs: &[(PathBuf, &str)],
    style: &linemorph::style::Style,
) -> Result<bool, CliError> {
    if outputs.iter().all(|(p, _)| p.is_file()) {
        return Ok(false);
    }
    let loaded = load(&PhotoArgs::plain(photo.to_path_buf()))?;
    let portrait = loaded.into_portrait(photo)?;
    let (w, h) = portrait.size();
    let view = View::whole(w, h);
    let drawing = portrait.drawing(style).rounded(1);
    for (path, fmt) in outputs {
        if path.is_file() {
            continue;
        }
        let bytes = match *fmt {
            "svg" => to_svg(&drawing, view).into_bytes(),
            "svgz" => gzip(&to_svg(&drawing, view)),
            "pdf" => drawing_pdf(
                &drawing,
                PageSetup::Native {
                    dpi: 96.0,
                    margin: 0.0,
                },
            ),
            _ => {
                let pixmap = render_drawing(&drawing, view)
                    .ok_or_else(|| CliError::io(photo, "too large to render as PNG".into()))?;
                pixmap_png(&pixmap)?
            }
        };
        write_atomic(path, &bytes)?;
    }
    Ok(true)
}

fn json_str(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

/// Runs `linemorph batch`.
pub fn run(a: BatchArgs, quiet: bool) -> Result<(), CliError> {
    let formats: Vec<&str> = a.format.split(',').map(str::trim).collect();
    if let Some(bad) = formats.iter().find(|f| !FORMATS.contains(f)) {
        return Err(CliError::usage(format!(
            "--format: unknown format {bad:?}; use svg, svgz, png or pdf, comma-separated"
        )));
    }
    let style = a.style.load()?;
    let mut list = photos(&a.input)?;
    if let Some((i, n)) = a.shard {
        list = list.into_iter().skip(i).step_by(n).collect();
    }
    // Two photos whose outputs would share a name.
    let mut stems: Vec<(String, &PathBuf)> = list
        .iter()
        .map(|p| {
            (
                p.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                p,
            )
        })
        .collect();
    stems.sort();
    if let Some(w) = stems.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(CliError::usage(format!(
            "{} and {} would write the same outputs ({}.*); rename one",
            w[0].1.display(),
            w[1].1.display(),
            w[0].0
        )));
    }
    std::fs::create_dir_all(&a.output)
        .map_err(|e| CliError::io(&a.output, format!("cannot create the folder: {e}")))?;
    let jobs = a.jobs.unwrap_or_else(rayon::current_num_threads).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::internal(format!("cannot start {jobs} workers: {e}")))?;
    let progress = Progress::new(!quiet, list.len() as u64, "photos");
    let done = std::sync::atomic::AtomicUsize::new(0);
    let start = Instant::now();
    let outcomes: Vec<Outcome> = pool.install(|| {
        list.par_iter()
            .map(|photo| {
                let stem = photo
                    .file_stem()
                    .map(|s| s.to_os_string())
                    .unwrap_or_default();
                let outputs: Vec<(PathBuf, &str)> = formats
                    .iter()
                    .map(|f| {
                        let mut name = stem.clone();
                        name.push(format!(".{f}"));
                        (a.output.join(name), *f)
                    })
                    .collect();
                let t = Instant::now();
                let result = render_one(photo, &outputs, &style).map_err(|e| e.to_string());
                progress.set(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                Outcome {
                    input: photo.clone(),
                    outputs: outputs.into_iter().map(|(p, _)| p).collect(),
                    seconds: t.elapsed().as_secs_f64(),
                    result,
                }
            })
            .collect()
    });
    progress.finish();
    let count = |f: fn(&Outcome) -> bool| outcomes.iter().filter(|o| f(o)).count();
    let (rendered, skipped, failed) = (
        count(|o| matches!(o.result, Ok(true))),
        count(|o| matches!(o.result, Ok(false))),
        count(|o| o.result.is_err()),
    );
    let entries: Vec<String> = outcomes
        .iter()
        .map(|o| {
            let outs: Vec<String> = o.outputs.iter().map(|p| json_str(&p.display().to_string())).collect();
            let (status, error) = match &o.result {
                Ok(true) => ("rendered", String::new()),
                Ok(false) => ("skipped", String::new()),
                Err(e) => ("failed", format!(",\"error\":{}", json_str(e))),
            };
            format!(
                "{{\"input\":{},\"status\":\"{status}\",\"outputs\":[{}],\"seconds\":{:.3}{error}}}",
                json_str(&o.input.display().to_string()),
                outs.join(","),
                o.seconds
            )
        })
        .collect();
    let report = format!(
        "{{\"photos\":{},\"rendered\":{rendered},\"skipped\":{skipped},\"failed\":{failed},\"jobs\":{jobs},\"seconds\":{:.3},\"results\":[\n{}\n]}}\n",
        outcomes.len(),
        start.elapsed().as_secs_f64(),
        entries.join(",\n")
    );
    let name = match a.shard {
        Some((i, n)) => format!("batch-{i}-of-{n}.json"),
        None => "batch.json".into(),
    };
    write_atomic(&a.output.join(name), report.as_bytes())?;
    if !quiet {
        say!(
            "linemorph: {rendered} rendered, {skipped} already there, {failed} failed, in {:.1} s",
            start.elapsed().as_secs_f64()
        );
    }
    if failed > 0 {
        for o in outcomes.iter().filter(|o| o.result.is_err()) {
            if let Err(e) = &o.result {
                say!("{e}");
            }
        }
        return Err(CliError::io(
            &a.output,
            format!(
                "{failed} of {} photos failed; see the report",
                outcomes.len()
            ),
        ));
    }
    Ok(())
}
