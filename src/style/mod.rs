//! Drawing styles: how a portrait is inked, read from small TOML files.
//!
//! A style says what the paper looks like, how the two-tone regions (the
//! *base*) are drawn — filled, outlined, hatched or left out — how the line
//! layer (the coherent lines of the whole photo) is drawn, whether the
//! photo's tone is hatched, how the tracked feature lines (the *detail*)
//! are stroked, and how tightly the Bézier fit follows the pixel chains. Three styles are built in
//! ([`builtin_names`]); a style file may `extends` a built-in or another
//! file and change only the keys it names. The file format is documented
//! key by key in `styles/README.md`.
//!
//! This module is pure: it never touches the file system. Resolving the
//! name in an `extends` to TOML text is the caller's job, through the
//! `resolve` closure of [`parse_style`]. Parsing never panics; every
//! problem in a file is reported, each with its line and column
//! ([`StyleErrors`]).
//!
//! ```
//! # use linemorph::style::parse_style;
//! let pack = "name = \"blue-ink\"\nextends = \"pen-and-ink\"\n[detail]\ncolor = \"#1a2a6c\"\n";
//! let style = parse_style(pack, &mut |_| None).unwrap();
//! assert_eq!(style.detail.color.to_hex(), "#1a2a6c");
//! assert!(style.hatch.draw); // inherited from pen-and-ink
//! ```

mod parse;
mod schema;
mod validate;

#[cfg(test)]
mod tests;

pub use parse::{parse_style, MAX_EXTENDS_DEPTH, MAX_STYLE_BYTES};
pub use schema::{
    Base, BaseMode, Cap, Color, ColorError, Detail, Dots, FitStyle, Hatch, Join, Lines, MinLength,
    NumList, Paper, Style, WINDOW_NAMES,
};
pub use validate::{StyleError, StyleErrors};

// What the unit tests (`use super::*`) reach beyond the public API.
#[cfg(test)]
use parse::parse_layer;
#[cfg(test)]
use schema::{SPECS, TABLES};
#[cfg(test)]
use validate::{edit_distance, suggest};

// ---------------------------------------------------------------------------
// Built-in styles
// ---------------------------------------------------------------------------

const BUILTINS: [(&str, &str); 3] = [
    (
        "line-drawing",
        include_str!("../../styles/line-drawing.toml"),
    ),
    ("pen-and-ink", include_str!("../../styles/pen-and-ink.toml")),
    ("two-tone", include_str!("../../styles/two-tone.toml")),
];

const BUILTIN_NAMES: [&str; 3] = [BUILTINS[0].0, BUILTINS[1].0, BUILTINS[2].0];

/// The names of the built-in styles: `["line-drawing", "pen-and-ink", "two-tone"]`.
pub fn builtin_names() -> &'static [&'static str] {
    &BUILTIN_NAMES
}

/// The TOML text of a built-in style, or `None` for an unknown name.
pub fn builtin_source(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// A built-in style, parsed; `None` for an unknown name. (The built-ins are
/// tested to parse, so `None` means only an unknown name.)
pub fn builtin(name: &str) -> Option<Style> {
    parse_style(builtin_source(name)?, &mut |_| None).ok()
}
