//! The `linemorph` command: thin on purpose. It parses arguments, calls the
//! library through `cli`, and turns errors into one line on stderr and an
//! exit code (2 for usage errors, 1 for input and output errors).

#[macro_use]
mod cli;

use std::panic;

use clap::error::ErrorKind;
use clap::Parser;

/// One line: the lines of a message, trimmed, joined by `; ` (a message
/// without line breaks is kept as it is).
fn one_line(text: &str) -> String {
    if !text.contains(['\n', '\r']) {
        return text.to_string();
    }
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// The first paragraph of a clap error (what is wrong, with the arguments
/// it lists on the following lines) and its tip, as one line; the usage
/// block that follows is what `--help` is for.
fn clap_message(e: &clap::Error) -> String {
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand | ErrorKind::MissingSubcommand
    ) {
        return "no command given".into();
    }
    let text = e.to_string();
    let mut head: Vec<String> = Vec::new();
    let mut tips: Vec<String> = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if line.is_empty() {
            continue;
        }
        if let Some(tip) = line.strip_prefix("tip:") {
            tips.push(tip.trim().to_string());
        } else {
            head.push(
                line.strip_prefix("error:")
                    .unwrap_or(line)
                    .trim()
                    .to_string(),
            );
        }
    }
    let mut msg = match head.split_first() {
        Some((first, rest)) if !rest.is_empty() => format!("{first} {}", rest.join(", ")),
        Some((first, _)) => first.clone(),
        None => "invalid arguments".into(),
    };
    for t in tips {
        msg.push_str(&format!("; {t}"));
    }
    one_line(&msg)
}

fn main() {
    // A panic is a bug, but the user still gets one line and exit code 1.
    // The hook only records it: a panic the library catches itself (one
    // inside the SVG renderer, reported as an error) must print nothing.
    panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        *LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()) = Some(format!(
            "linemorph: internal error: {}{at} (this is a bug; please report it)",
            one_line(&what)
        ));
    }));
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return;
        }
        Err(e) => {
            say!("linemorph: {} (see linemorph --help)", clap_message(&e));
            std::process::exit(2);
        }
    };
    match panic::catch_unwind(panic::AssertUnwindSafe(|| args.run())) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => {
            say!("{}", one_line(&e.to_string()));
            std::process::exit(e.code);
        }
        Err(_) => {
            // The report is taken out first: printing it must not hold the
            // lock the hook takes, should printing itself panic.
            let line = LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()).take();
            if let Some(line) = line {
                say!("{line}");
            }
            std::process::exit(1)
        }
    }
}

/// The last panic's one-line report, printed if it reaches `main`.
static LAST_PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);
