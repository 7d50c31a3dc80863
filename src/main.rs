//! The `linemorph` command: thin on purpose. It parses arguments, calls the
//! library through `cli`, and turns errors into one line on stderr and an
//! exit code (2 for usage errors, 1 for input and output errors).

mod cli;

use clap::Parser;

fn main() {
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return;
        }
        Err(e) => {
            // clap's first line says what is wrong; the usage block that
            // follows is what `--help` is for.
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("linemorph: {first} (see linemorph --help)");
            std::process::exit(2);
        }
    };
    if let Err(e) = args.run() {
        eprintln!("{e}");
        std::process::exit(e.code);
    }
}
