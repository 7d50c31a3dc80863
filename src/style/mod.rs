//! Drawing styles: how a portrait is inked, read from small TOML files.
//!
//! A style says what the paper looks like, how the two-tone regions (the
//! *base*) are drawn — filled, outlined, hatched or left out — how the
//! tracked feature lines (the *detail*) are stroked, and how tightly the
//! Bézier fit follows the pixel chains. Three styles are built in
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
//! # use linemorph::style::{parse_style, BaseMode};
//! let pack = "name = \"blue-ink\"\nextends = \"pen-and-ink\"\n[detail]\ncolor = \"#1a2a6c\"\n";
//! let style = parse_style(pack, &mut |_| None).unwrap();
//! assert_eq!(style.detail.color.to_hex(), "#1a2a6c");
//! assert_eq!(style.base.mode, BaseMode::Hatch); // inherited from pen-and-ink
//! ```

use std::collections::BTreeSet;
use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use toml::de::{DeTable, DeValue};
use toml::Spanned;

#[cfg(test)]
mod tests;

/// The largest style file accepted, in bytes (256 KiB). Longer texts are
/// rejected before parsing.
pub const MAX_STYLE_BYTES: usize = 256 * 1024;

/// The longest `extends` chain followed: a style may have at most this many
/// ancestors (parent, grandparent, …).
pub const MAX_EXTENDS_DEPTH: usize = 8;

/// The names of the five face windows, in the order of
/// [`MinLength::per_window`]: left eye, right eye, left cheek, right cheek,
/// forehead (the same order as `face::WindowName::ALL`).
pub const WINDOW_NAMES: [&str; 5] = ["LE", "RE", "LC", "RC", "FH"];

const BUILTINS: [(&str, &str); 3] = [
    (
        "line-drawing",
        include_str!("../../styles/line-drawing.toml"),
    ),
    ("pen-and-ink", include_str!("../../styles/pen-and-ink.toml")),
    ("two-tone", include_str!("../../styles/two-tone.toml")),
];

const BUILTIN_NAMES: [&str; 3] = [BUILTINS[0].0, BUILTINS[1].0, BUILTINS[2].0];

// ---------------------------------------------------------------------------
// Colours and keywords
// ---------------------------------------------------------------------------

/// An opaque sRGB colour, 8 bits per channel.
///
/// Parsed only from `#rrggbb` or `#rgb` (hex digits, either case), so a
/// colour written into an SVG attribute can never carry anything else.
/// Displays as `#rrggbb` in lower case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Color {
    /// Red, 0..=255.
    pub r: u8,
    /// Green, 0..=255.
    pub g: u8,
    /// Blue, 0..=255.
    pub b: u8,
}

impl Color {
    /// `#000000`.
    pub const BLACK: Color = Color::new(0, 0, 0);
    /// `#ffffff`.
    pub const WHITE: Color = Color::new(255, 255, 255);

    /// A colour from its three channels.
    pub const fn new(r: u8, g: u8, b: u8) -> Self {
        Color { r, g, b }
    }

    /// The colour as `#rrggbb`, lower case (safe to write into SVG).
    pub fn to_hex(&self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }

    /// The channels as fractions 0..=1 (for raster back ends).
    pub fn to_unit(&self) -> [f32; 3] {
        [self.r, self.g, self.b].map(|c| f32::from(c) / 255.0)
    }
}

impl fmt::Display for Color {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// A string that is not a colour of the form `#rrggbb` or `#rgb`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("invalid colour {found}: expected \"#rrggbb\" or \"#rgb\" (hex digits)")]
pub struct ColorError {
    /// The rejected text, quoted, escaped and shortened for display.
    pub found: String,
}

impl FromStr for Color {
    type Err = ColorError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = || ColorError { found: quote(s) };
        let hex = s.strip_prefix('#').ok_or_else(err)?;
        if !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(err());
        }
        let digit = |i: usize| -> u8 {
            match hex.as_bytes().get(i) {
                Some(b @ b'0'..=b'9') => b - b'0',
                Some(b @ b'a'..=b'f') => b - b'a' + 10,
                Some(b @ b'A'..=b'F') => b - b'A' + 10,
                _ => 0,
            }
        };
        match hex.len() {
            6 => Ok(Color::new(
                digit(0) * 16 + digit(1),
                digit(2) * 16 + digit(3),
                digit(4) * 16 + digit(5),
            )),
            3 => Ok(Color::new(digit(0) * 17, digit(1) * 17, digit(2) * 17)),
            _ => Err(err()),
        }
    }
}

/// A keyword-valued setting: its spellings in a style file, in variant order.
trait Keyword: Sized + Copy + 'static {
    const NAMES: &'static [&'static str];
    const VARIANTS: &'static [Self];

    fn from_index(i: usize) -> Option<Self> {
        Self::VARIANTS.get(i).copied()
    }
}

macro_rules! keyword_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal,)+ }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $name {
            $($(#[$vmeta])* $variant,)+
        }

        impl $name {
            /// The keyword as written in a style file.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }

            fn index(self) -> usize {
                Self::VARIANTS.iter().position(|&v| v == self).unwrap_or(0)
            }
        }

        impl Keyword for $name {
            const NAMES: &'static [&'static str] = &[$($text),+];
            const VARIANTS: &'static [Self] = &[$($name::$variant),+];
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

keyword_enum! {
    /// How the two-tone regions (the base) are drawn.
    BaseMode {
        /// Filled solid with the base colour (`"fill"`).
        Fill = "fill",
        /// Only their boundaries, stroked `outline_width` px wide (`"outline"`).
        Outline = "outline",
        /// Filled with parallel hatch lines (`"hatch"`).
        Hatch = "hatch",
        /// Not drawn at all: detail strokes only (`"none"`).
        None = "none",
    }
}

keyword_enum! {
    /// How an open stroke ends (SVG `stroke-linecap`).
    Cap {
        /// Flat, ending exactly at the end point (`"butt"`).
        Butt = "butt",
        /// A half disc beyond the end point (`"round"`).
        Round = "round",
        /// A half square beyond the end point (`"square"`).
        Square = "square",
    }
}

keyword_enum! {
    /// How a stroke turns a corner (SVG `stroke-linejoin`).
    Join {
        /// Sharp, pointed corners (`"miter"`).
        Miter = "miter",
        /// Rounded corners (`"round"`).
        Round = "round",
        /// Cut-off corners (`"bevel"`).
        Bevel = "bevel",
    }
}

// ---------------------------------------------------------------------------
// The resolved style
// ---------------------------------------------------------------------------

/// A fully resolved style: every setting has a value. Plain data.
///
/// [`Style::default`] is the built-in `line-drawing` style.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// The style's name as given by its `name` key (not inherited); empty
    /// when the file has none (a front end may show the file name instead).
    /// At most 64 characters: letters, digits, space, `-`, `_`, `.`.
    pub name: String,
    /// The paper.
    pub paper: Paper,
    /// How the two-tone regions are drawn.
    pub base: Base,
    /// How the detail strokes (tracked feature lines) are drawn.
    pub detail: Detail,
    /// How pixel chains are fitted with Bézier curves.
    pub fit: FitStyle,
}

/// The `[paper]` table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paper {
    /// Background colour. Default `#ffffff`.
    pub color: Color,
}

/// The `[base]` table: the two-tone regions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Base {
    /// Fill, outline, hatch or nothing. Default [`BaseMode::Outline`].
    pub mode: BaseMode,
    /// Ink colour of the regions. Default `#000000`.
    pub color: Color,
    /// Opacity of whatever the mode draws, 0..=1. Default 1.
    pub opacity: f32,
    /// Outline stroke width in px, 0..=50 (mode `outline`). Default 0.6.
    pub outline_width: f32,
    /// Hatch direction in degrees, -180..=180, 0 = horizontal, positive
    /// counter-clockwise (mode `hatch`). Default 45.
    pub hatch_angle: f32,
    /// Distance between neighbouring hatch lines in px, 0.5..=100. Default 3.
    pub hatch_spacing: f32,
    /// Hatch line width in px, 0.05..=20. Default 0.8.
    pub hatch_width: f32,
    /// Whether a second hatch set is drawn at `hatch_angle + 90`. Default false.
    pub cross_hatch: bool,
    /// Ink regions (and holes in them) smaller than this many square px are
    /// dropped, 0..=1 000 000. Default 4.
    pub min_area: u32,
}

/// The `[detail]` table: the detail strokes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detail {
    /// Stroke width in px, 0.05..=50. Default 1.
    pub width: f32,
    /// Stroke opacity, 0..=1. Default 1.
    pub intensity: f32,
    /// Stroke colour. Default `#000000`.
    pub color: Color,
    /// Fraction of a stroke's length, 0..=0.5, over which its width narrows
    /// to zero at each end (pen pressure); 0 = constant width. Default 0.
    pub taper: f32,
    /// Line cap. Default [`Cap::Round`].
    pub cap: Cap,
    /// Line join. Default [`Join::Round`].
    pub join: Join,
    /// Minimum stroke length per window. Default: unset everywhere (the
    /// caller's face-relative defaults apply).
    pub min_length: MinLength,
    /// Whether isolated dots (freckles) are drawn. Default true.
    pub dots: bool,
    /// Radius of a dot in px, 0..=20. Default 0.6.
    pub dot_radius: f32,
    /// Amplitude of the seeded hand-drawn wobble in px, 0..=5; 0 = none.
    /// Default 0.
    pub jitter: f32,
    /// Seed of the jitter's random sequence (any u64). Default 1.
    pub seed: u64,
}

/// Minimum length, in photo px (0..=10 000), a detail line needs to be
/// drawn, per face window.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MinLength {
    /// In [`WINDOW_NAMES`] order (LE, RE, LC, RC, FH); `None` = use the
    /// caller's face-relative default for that window.
    pub per_window: [Option<f32>; 5],
}

impl MinLength {
    /// Every window unset.
    pub const UNSET: MinLength = MinLength {
        per_window: [None; 5],
    };

    /// The same length for every window.
    pub const fn uniform(px: f32) -> Self {
        MinLength {
            per_window: [Some(px); 5],
        }
    }

    /// The lengths with each unset window taken from `defaults` (same order).
    pub fn resolve(&self, defaults: [f32; 5]) -> [f32; 5] {
        let mut out = defaults;
        for (o, v) in out.iter_mut().zip(self.per_window) {
            if let Some(v) = v {
                *o = v;
            }
        }
        out
    }

    /// Whether no window is set.
    pub fn is_unset(&self) -> bool {
        self.per_window.iter().all(Option::is_none)
    }
}

/// The `[fit]` table: the Bézier fit of pixel chains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitStyle {
    /// Maximum distance in px between a fitted curve and its pixels,
    /// 0.05..=10. Default 0.75.
    pub tolerance: f32,
    /// Turning angle in degrees, 1..=179, above which a point stays a sharp
    /// corner. Default 60.
    pub corner_angle: f32,
}

impl Default for Style {
    /// The built-in `line-drawing` style (white paper, thin black outlines
    /// of the two-tone regions, constant 1 px black detail strokes).
    fn default() -> Self {
        Style {
            name: "line-drawing".to_owned(),
            paper: Paper {
                color: Color::WHITE,
            },
            base: Base {
                mode: BaseMode::Outline,
                color: Color::BLACK,
                opacity: 1.0,
                outline_width: 0.6,
                hatch_angle: 45.0,
                hatch_spacing: 3.0,
                hatch_width: 0.8,
                cross_hatch: false,
                min_area: 4,
            },
            detail: Detail {
                width: 1.0,
                intensity: 1.0,
                color: Color::BLACK,
                taper: 0.0,
                cap: Cap::Round,
                join: Join::Round,
                min_length: MinLength::UNSET,
                dots: true,
                dot_radius: 0.6,
                jitter: 0.0,
                seed: 1,
            },
            fit: FitStyle {
                tolerance: 0.75,
                corner_angle: 60.0,
            },
        }
    }
}

impl Style {
    /// The style as a complete TOML style file (every key written, no
    /// `extends`), which [`parse_style`] reads back to an equal style.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        if !self.name.is_empty() && valid_name(&self.name).is_ok() {
            out.push_str(&format!("name = \"{}\"\n", self.name));
        }
        for table in TABLES {
            out.push_str(&format!("\n[{table}]\n"));
            for spec in SPECS.iter().filter(|s| s.table == table) {
                let value = match (spec.get)(self) {
                    Val::Num(x) => format!("{x:?}"),
                    Val::Int(x) => x.to_string(),
                    Val::Bool(x) => x.to_string(),
                    Val::Color(c) => format!("\"{c}\""),
                    Val::Word(i) => match &spec.kind {
                        Kind::Word(names) => format!("\"{}\"", names.get(i).unwrap_or(&"")),
                        _ => continue,
                    },
                    Val::MinLen(m) => match min_length_toml(&m) {
                        Some(text) => text,
                        None => continue,
                    },
                };
                out.push_str(&format!("{} = {value}\n", spec.key));
            }
        }
        out
    }
}

fn min_length_toml(m: &MinLength) -> Option<String> {
    let set: Vec<String> = WINDOW_NAMES
        .iter()
        .zip(m.per_window)
        .filter_map(|(n, v)| v.map(|v| format!("{n} = {v:?}")))
        .collect();
    match m.per_window {
        _ if set.is_empty() => None,
        [Some(a), Some(b), Some(c), Some(d), Some(e)] if [b, c, d, e].iter().all(|&x| x == a) => {
            Some(format!("{a:?}"))
        }
        _ => Some(format!("{{ {} }}", set.join(", "))),
    }
}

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

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

/// One problem in a style file.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct StyleError {
    /// 1-based line of the offending key or value in the file parsed.
    pub line: usize,
    /// 1-based column (in characters) on that line.
    pub column: usize,
    /// What is wrong, with the allowed range or values where there are some.
    pub message: String,
    /// The closest valid spelling, for a misspelt key, table or keyword.
    pub suggestion: Option<String>,
}

impl fmt::Display for StyleError {
    /// `line L, column C: message (did you mean `x`?)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "line {}, column {}: {}",
            self.line, self.column, self.message
        )?;
        if let Some(s) = &self.suggestion {
            write!(f, " (did you mean `{s}`?)")?;
        }
        Ok(())
    }
}

/// Every problem found in a style file (never empty when returned as an
/// error), sorted by position. Displays one error per line.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct StyleErrors(pub Vec<StyleError>);

impl fmt::Display for StyleErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// The schema
// ---------------------------------------------------------------------------

const TABLES: [&str; 4] = ["paper", "base", "detail", "fit"];
const TOP_KEYS: [&str; 2] = ["name", "extends"];

/// One parsed value of a key.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Val {
    Num(f32),
    Int(u64),
    Bool(bool),
    Color(Color),
    Word(usize),
    MinLen(MinLength),
}

enum Kind {
    /// A number (integer or float), inclusive range, unit for messages.
    Num {
        min: f32,
        max: f32,
        unit: &'static str,
    },
    /// A non-negative integer, inclusive range.
    Int {
        min: u64,
        max: u64,
        unit: &'static str,
    },
    Bool,
    Color,
    Word(&'static [&'static str]),
    MinLen,
}

struct Spec {
    table: &'static str,
    key: &'static str,
    kind: Kind,
    set: fn(&mut Style, Val),
    get: fn(&Style) -> Val,
}

macro_rules! spec {
    (num $t:literal . $k:literal, $min:literal ..= $max:literal $unit:literal, $($f:ident).+) => {
        Spec {
            table: $t,
            key: $k,
            kind: Kind::Num { min: $min, max: $max, unit: $unit },
            set: |s, v| {
                if let Val::Num(x) = v {
                    s.$($f).+ = x;
                }
            },
            get: |s| Val::Num(s.$($f).+),
        }
    };
    (int $t:literal . $k:literal, $min:literal ..= $max:expr, $unit:literal, $ty:ty, $($f:ident).+) => {
        Spec {
            table: $t,
            key: $k,
            kind: Kind::Int { min: $min, max: $max, unit: $unit },
            set: |s, v| {
                if let Val::Int(x) = v {
                    if let Some(x) = narrow::<$ty>(x) {
                        s.$($f).+ = x;
                    }
                }
            },
            get: |s| Val::Int(u64::from(s.$($f).+)),
        }
    };
    (bool $t:literal . $k:literal, $($f:ident).+) => {
        Spec {
            table: $t,
            key: $k,
            kind: Kind::Bool,
            set: |s, v| {
                if let Val::Bool(x) = v {
                    s.$($f).+ = x;
                }
            },
            get: |s| Val::Bool(s.$($f).+),
        }
    };
    (color $t:literal . $k:literal, $($f:ident).+) => {
        Spec {
            table: $t,
            key: $k,
            kind: Kind::Color,
            set: |s, v| {
                if let Val::Color(x) = v {
                    s.$($f).+ = x;
                }
            },
            get: |s| Val::Color(s.$($f).+),
        }
    };
    (word $t:literal . $k:literal, $ty:ty, $($f:ident).+) => {
        Spec {
            table: $t,
            key: $k,
            kind: Kind::Word(<$ty as Keyword>::NAMES),
            set: |s, v| {
                if let Val::Word(i) = v {
                    if let Some(x) = <$ty as Keyword>::from_index(i) {
                        s.$($f).+ = x;
                    }
                }
            },
            get: |s| Val::Word(s.$($f).+.index()),
        }
    };
}

fn narrow<T: TryFrom<u64>>(x: u64) -> Option<T> {
    T::try_from(x).ok()
}

/// Every key of every table, in the order `Style::to_toml` writes them.
static SPECS: &[Spec] = &[
    spec!(color "paper"."color", paper.color),
    spec!(word "base"."mode", BaseMode, base.mode),
    spec!(color "base"."color", base.color),
    spec!(num "base"."opacity", 0.0..=1.0 "", base.opacity),
    spec!(num "base"."outline_width", 0.0..=50.0 "px", base.outline_width),
    spec!(num "base"."hatch_angle", -180.0..=180.0 "degrees", base.hatch_angle),
    spec!(num "base"."hatch_spacing", 0.5..=100.0 "px", base.hatch_spacing),
    spec!(num "base"."hatch_width", 0.05..=20.0 "px", base.hatch_width),
    spec!(bool "base"."cross_hatch", base.cross_hatch),
    spec!(int "base"."min_area", 0..=1_000_000, "square px", u32, base.min_area),
    spec!(num "detail"."width", 0.05..=50.0 "px", detail.width),
    spec!(num "detail"."intensity", 0.0..=1.0 "", detail.intensity),
    spec!(color "detail"."color", detail.color),
    spec!(num "detail"."taper", 0.0..=0.5 "", detail.taper),
    spec!(word "detail"."cap", Cap, detail.cap),
    spec!(word "detail"."join", Join, detail.join),
    Spec {
        table: "detail",
        key: "min_length",
        kind: Kind::MinLen,
        set: |s, v| {
            if let Val::MinLen(m) = v {
                s.detail.min_length = m;
            }
        },
        get: |s| Val::MinLen(s.detail.min_length),
    },
    spec!(bool "detail"."dots", detail.dots),
    spec!(num "detail"."dot_radius", 0.0..=20.0 "px", detail.dot_radius),
    spec!(num "detail"."jitter", 0.0..=5.0 "px", detail.jitter),
    spec!(int "detail"."seed", 0..=u64::MAX, "", u64, detail.seed),
    spec!(num "fit"."tolerance", 0.05..=10.0 "px", fit.tolerance),
    spec!(num "fit"."corner_angle", 1.0..=179.0 "degrees", fit.corner_angle),
];

const MIN_LENGTH_MAX: f32 = 10_000.0;

// ---------------------------------------------------------------------------
// Parsing one file
// ---------------------------------------------------------------------------

/// One file's settings, before inheritance: `values[i]` is the value of
/// `SPECS[i]` if the file sets it.
struct Layer {
    name: Option<String>,
    /// The parent's name and the byte span of the `extends` value.
    extends: Option<(String, Range<usize>)>,
    values: Vec<Option<Val>>,
}

/// An error located by byte span, before conversion to line/column.
struct RawError {
    span: Range<usize>,
    message: String,
    suggestion: Option<String>,
}

impl RawError {
    fn new(span: Range<usize>, message: String) -> Self {
        RawError {
            span,
            message,
            suggestion: None,
        }
    }

    fn suggest(mut self, suggestion: Option<String>) -> Self {
        self.suggestion = suggestion;
        self
    }
}

/// Parses one file (no inheritance). Errors are sorted by position.
fn parse_layer(text: &str) -> (Layer, Vec<StyleError>) {
    let mut layer = Layer {
        name: None,
        extends: None,
        values: vec![None; SPECS.len()],
    };
    if text.len() > MAX_STYLE_BYTES {
        let e = StyleError {
            line: 1,
            column: 1,
            message: format!(
                "style file is {} bytes; the limit is {MAX_STYLE_BYTES} bytes (256 KiB)",
                text.len()
            ),
            suggestion: None,
        };
        return (layer, vec![e]);
    }

    let (root, syntax) = DeTable::parse_recoverable(text);
    let syntax: Vec<RawError> = syntax
        .iter()
        .map(|e| {
            let span = e.span().unwrap_or(0..0);
            let mut message = e.message().to_owned();
            if message == "duplicate key" {
                if let Some(key) = text.get(span.clone()) {
                    message = format!("duplicate key {}", quote(key));
                }
            }
            RawError::new(span, message)
        })
        .collect();
    let mut syntax_errors = locate_all(text, &syntax);

    let mut raw = Vec::new();
    walk_root(root.get_ref(), &mut layer, &mut raw);

    // A recovered parse can hold placeholder values where the syntax was
    // broken: report only the syntax error on such a line.
    let broken: BTreeSet<usize> = syntax_errors.iter().map(|e| e.line).collect();
    let mut errors: Vec<StyleError> = locate_all(text, &raw)
        .into_iter()
        .filter(|e| !broken.contains(&e.line))
        .collect();
    errors.append(&mut syntax_errors);
    errors.sort_by_key(|e| (e.line, e.column));
    errors.dedup();
    (layer, errors)
}

fn walk_root(root: &DeTable<'_>, layer: &mut Layer, errors: &mut Vec<RawError>) {
    for (key, value) in root.iter() {
        let k: &str = key.get_ref();
        match k {
            "name" => match value.get_ref() {
                DeValue::String(s) => match valid_name(s) {
                    Ok(()) => layer.name = Some(s.to_string()),
                    Err(m) => errors.push(RawError::new(value.span(), m)),
                },
                other => errors.push(type_error(value.span(), "name", "a string", other)),
            },
            "extends" => match value.get_ref() {
                DeValue::String(s) => {
                    if s.is_empty() || s.len() > 1024 || s.chars().any(char::is_control) {
                        errors.push(RawError::new(
                            value.span(),
                            "`extends` must name a built-in style or a file: 1 to 1024 \
                             characters, no control characters"
                                .to_owned(),
                        ));
                    } else {
                        layer.extends = Some((s.to_string(), value.span()));
                    }
                }
                other => errors.push(type_error(
                    value.span(),
                    "extends",
                    "a string (a built-in style name or a file path)",
                    other,
                )),
            },
            _ if TABLES.contains(&k) => match value.get_ref() {
                DeValue::Table(t) => walk_table(k, t, layer, errors),
                other => errors.push(type_error(value.span(), k, "a table", other)),
            },
            _ => {
                let (what, suggestion) = if matches!(value.get_ref(), DeValue::Table(_)) {
                    ("table", suggest(k, &TABLES))
                } else {
                    let mut top: Vec<&str> = TOP_KEYS.to_vec();
                    top.extend(TABLES);
                    let s = suggest(k, &top).or_else(|| {
                        SPECS
                            .iter()
                            .find(|s| s.key == k)
                            .map(|s| format!("[{}] {}", s.table, s.key))
                    });
                    ("key", s)
                };
                errors.push(
                    RawError::new(
                        key.span(),
                        format!(
                            "unknown {what} {} (expected one of: {})",
                            backquote(k),
                            if what == "table" {
                                TABLES.join(", ")
                            } else {
                                "name, extends, [paper], [base], [detail], [fit]".to_owned()
                            }
                        ),
                    )
                    .suggest(suggestion),
                );
            }
        }
    }
}

fn walk_table(table: &str, t: &DeTable<'_>, layer: &mut Layer, errors: &mut Vec<RawError>) {
    for (key, value) in t.iter() {
        let k: &str = key.get_ref();
        let Some(index) = SPECS.iter().position(|s| s.table == table && s.key == k) else {
            let keys: Vec<&str> = SPECS
                .iter()
                .filter(|s| s.table == table)
                .map(|s| s.key)
                .collect();
            let suggestion = suggest(k, &keys).or_else(|| {
                SPECS
                    .iter()
                    .find(|s| s.key == k)
                    .map(|s| format!("[{}] {}", s.table, s.key))
            });
            errors.push(
                RawError::new(
                    key.span(),
                    format!(
                        "unknown key {} in [{table}] (expected one of: {})",
                        backquote(k),
                        keys.join(", ")
                    ),
                )
                .suggest(suggestion),
            );
            continue;
        };
        let spec = &SPECS[index];
        match parse_value(spec, value) {
            Ok(v) => layer.values[index] = Some(v),
            Err(mut e) => errors.append(&mut e),
        }
    }
}

fn parse_value(spec: &Spec, value: &Spanned<DeValue<'_>>) -> Result<Val, Vec<RawError>> {
    let span = value.span();
    let key = spec.key;
    let one = |e: RawError| vec![e];
    match &spec.kind {
        Kind::Num { min, max, unit } => {
            let range = describe_range(*min, *max, unit);
            match number(value.get_ref()) {
                Some(Ok(x)) => check_range(x, *min, *max, key, &range)
                    .map(Val::Num)
                    .map_err(|m| one(RawError::new(span, m))),
                Some(Err(m)) => Err(one(RawError::new(span, m))),
                None => Err(one(type_error(
                    span,
                    key,
                    &format!("a number ({range})"),
                    value.get_ref(),
                ))),
            }
        }
        Kind::Int { min, max, unit } => {
            let range = if *max == u64::MAX {
                format!("an integer {min} or more")
            } else {
                format!("an integer between {min} and {max}{}", unit_suffix(unit))
            };
            match value.get_ref() {
                DeValue::Integer(i) => {
                    let text = i.as_str();
                    match u64::from_str_radix(text, i.radix()) {
                        Ok(x) if x >= *min && x <= *max => Ok(Val::Int(x)),
                        _ => Err(one(RawError::new(
                            span,
                            format!("`{key}` must be {range}, found {}", shorten(text)),
                        ))),
                    }
                }
                other => Err(one(type_error(span, key, &range, other))),
            }
        }
        Kind::Bool => match value.get_ref() {
            DeValue::Boolean(b) => Ok(Val::Bool(*b)),
            other => Err(one(type_error(span, key, "true or false", other))),
        },
        Kind::Color => match value.get_ref() {
            DeValue::String(s) => s.parse::<Color>().map(Val::Color).map_err(|e| {
                one(RawError::new(
                    span,
                    format!(
                        "`{key}` must be a colour \"#rrggbb\" or \"#rgb\" (hex digits), found {}",
                        e.found
                    ),
                ))
            }),
            other => Err(one(type_error(
                span,
                key,
                "a colour string \"#rrggbb\"",
                other,
            ))),
        },
        Kind::Word(names) => {
            let expected = names
                .iter()
                .map(|n| format!("\"{n}\""))
                .collect::<Vec<_>>()
                .join(", ");
            match value.get_ref() {
                DeValue::String(s) => match names.iter().position(|n| *n == s.as_ref()) {
                    Some(i) => Ok(Val::Word(i)),
                    None => Err(one(RawError::new(
                        span,
                        format!("`{key}` must be one of {expected}, found {}", quote(s)),
                    )
                    .suggest(suggest(s, names)))),
                },
                other => Err(one(type_error(
                    span,
                    key,
                    &format!("one of {expected}"),
                    other,
                ))),
            }
        }
        Kind::MinLen => parse_min_length(value),
    }
}

fn parse_min_length(value: &Spanned<DeValue<'_>>) -> Result<Val, Vec<RawError>> {
    let range = describe_range(0.0, MIN_LENGTH_MAX, "px");
    let one_number = |v: &Spanned<DeValue<'_>>, name: &str| -> Result<Option<f32>, RawError> {
        match number(v.get_ref()) {
            Some(Ok(x)) => check_range(x, 0.0, MIN_LENGTH_MAX, name, &range)
                .map(Some)
                .map_err(|m| RawError::new(v.span(), m)),
            Some(Err(m)) => Err(RawError::new(v.span(), m)),
            None => Err(type_error(
                v.span(),
                name,
                &format!("a number ({range})"),
                v.get_ref(),
            )),
        }
    };
    match value.get_ref() {
        DeValue::Table(t) => {
            let mut m = MinLength::UNSET;
            let mut errors = Vec::new();
            for (key, v) in t.iter() {
                let k: &str = key.get_ref();
                match WINDOW_NAMES.iter().position(|w| *w == k) {
                    Some(i) => match one_number(v, &format!("min_length.{k}")) {
                        Ok(x) => m.per_window[i] = x,
                        Err(e) => errors.push(e),
                    },
                    None => errors.push(
                        RawError::new(
                            key.span(),
                            format!(
                                "unknown window {} in `min_length` (expected one of: {})",
                                backquote(k),
                                WINDOW_NAMES.join(", ")
                            ),
                        )
                        .suggest(suggest(k, &WINDOW_NAMES)),
                    ),
                }
            }
            if errors.is_empty() {
                Ok(Val::MinLen(m))
            } else {
                Err(errors)
            }
        }
        DeValue::Integer(_) | DeValue::Float(_) => one_number(value, "min_length")
            .map(|x| Val::MinLen(MinLength { per_window: [x; 5] }))
            .map_err(|e| vec![e]),
        other => Err(vec![type_error(
            value.span(),
            "min_length",
            &format!("a number ({range}) or a table of windows such as {{ LE = 5, LC = 12 }}"),
            other,
        )]),
    }
}

/// A TOML integer or float as f32: `None` if the value is not a number,
/// `Some(Err)` if it does not parse.
fn number(v: &DeValue<'_>) -> Option<Result<f32, String>> {
    match v {
        DeValue::Integer(i) => Some(
            i64::from_str_radix(i.as_str(), i.radix())
                .map(|x| x as f32)
                .map_err(|_| format!("integer {} is too large", shorten(i.as_str()))),
        ),
        DeValue::Float(f) => Some(
            f.as_str()
                .parse::<f32>()
                .map_err(|_| format!("{} is not a valid number", shorten(f.as_str()))),
        ),
        _ => None,
    }
}

fn check_range(x: f32, min: f32, max: f32, key: &str, range: &str) -> Result<f32, String> {
    if x.is_finite() && x >= min && x <= max {
        Ok(x)
    } else {
        Err(format!("`{key}` must be {range}, found {x}"))
    }
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

fn describe_range(min: f32, max: f32, unit: &str) -> String {
    format!("between {min} and {max}{}", unit_suffix(unit))
}

fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

fn type_error(span: Range<usize>, key: &str, expected: &str, found: &DeValue<'_>) -> RawError {
    RawError::new(
        span,
        format!("`{key}` must be {expected}, found {}", type_name(found)),
    )
}

fn valid_name(s: &str) -> Result<(), String> {
    let n = s.chars().count();
    let ok_char = |c: char| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_' | '.');
    if n == 0 || n > 64 || !s.chars().all(ok_char) {
        Err(format!(
            "`name` must be 1 to 64 characters of letters, digits, space, `-`, `_` or `.`, \
             found {}",
            quote(s)
        ))
    } else {
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Inheritance
// ---------------------------------------------------------------------------

/// Parses and resolves a style.
///
/// `text` is the style file's TOML. `resolve(name)` returns the TOML text
/// of the parent named by an `extends` (a built-in name or a path: the
/// caller decides, e.g. relative to the file's folder), or `None` if it
/// knows no such style; when it returns `None` for a built-in name, the
/// built-in's text is used, so `&mut |_| None` resolves built-ins only.
///
/// Keys are inherited one by one: a file sets only the keys it names, its
/// parent (recursively) supplies the rest, and a file without `extends`
/// starts from [`Style::default`] (line-drawing). `name` is not inherited.
/// `min_length` is one key: a file's value replaces the parent's whole.
///
/// # Errors
///
/// Every problem found, in this file and in its ancestors: syntax errors,
/// unknown keys and tables (with suggestions), wrong types, values out of
/// range, a text over [`MAX_STYLE_BYTES`], an unknown parent, an `extends`
/// cycle or a chain over [`MAX_EXTENDS_DEPTH`]. Errors in an ancestor are
/// reported at this file's `extends` value, naming the ancestor and the
/// position inside it.
pub fn parse_style(
    text: &str,
    resolve: &mut dyn FnMut(&str) -> Option<String>,
) -> Result<Style, StyleErrors> {
    let (child, mut errors) = parse_layer(text);
    let name = child.name.clone();
    let mut chain: Vec<String> = Vec::new();
    let mut next = child.extends.clone();
    let anchor = child.extends.as_ref().map(|(_, span)| span.clone());
    let mut layers = vec![child];

    while let Some((parent, _)) = next.take() {
        let at = anchor.clone().unwrap_or(0..0);
        let err = |message: String, suggestion: Option<String>| {
            locate(
                text,
                &RawError {
                    span: at.clone(),
                    message,
                    suggestion,
                },
            )
        };
        if chain.contains(&parent) {
            chain.push(parent);
            errors.push(err(
                format!("`extends` cycle: {}", show_chain(&chain)),
                None,
            ));
            break;
        }
        chain.push(parent.clone());
        if chain.len() > MAX_EXTENDS_DEPTH {
            errors.push(err(
                format!(
                    "`extends` chain is deeper than {MAX_EXTENDS_DEPTH} levels: {}",
                    show_chain(&chain)
                ),
                None,
            ));
            break;
        }
        let Some(source) = resolve(&parent).or_else(|| builtin_source(&parent).map(String::from))
        else {
            let what = if chain.len() == 1 {
                format!("unknown parent style {}", quote(&parent))
            } else {
                format!(
                    "unknown style {} (in the chain {})",
                    quote(&parent),
                    show_chain(&chain)
                )
            };
            errors.push(err(
                format!(
                    "{what}: not a built-in ({}) and not found",
                    BUILTIN_NAMES.join(", ")
                ),
                suggest(&parent, &BUILTIN_NAMES),
            ));
            break;
        };
        let (layer, parent_errors) = parse_layer(&source);
        for e in parent_errors {
            errors.push(err(
                format!(
                    "in parent {}, line {}, column {}: {}",
                    show_chain(&chain),
                    e.line,
                    e.column,
                    e.message
                ),
                e.suggestion,
            ));
        }
        next = layer.extends.clone();
        layers.push(layer);
    }

    if !errors.is_empty() {
        errors.sort_by_key(|e| (e.line, e.column));
        return Err(StyleErrors(errors));
    }

    let mut style = Style::default();
    for layer in layers.iter().rev() {
        for (spec, value) in SPECS.iter().zip(&layer.values) {
            if let Some(v) = value {
                (spec.set)(&mut style, *v);
            }
        }
    }
    style.name = name.unwrap_or_default();
    Ok(style)
}

fn show_chain(chain: &[String]) -> String {
    chain
        .iter()
        .map(|s| quote(s))
        .collect::<Vec<_>>()
        .join(" -> ")
}

// ---------------------------------------------------------------------------
// Helpers: positions, quoting, suggestions
// ---------------------------------------------------------------------------

fn locate(text: &str, e: &RawError) -> StyleError {
    locate_all(text, std::slice::from_ref(e))
        .pop()
        .unwrap_or_else(|| StyleError {
            line: 1,
            column: 1,
            message: e.message.clone(),
            suggestion: e.suggestion.clone(),
        })
}

/// The errors with their byte offsets turned into 1-based lines and
/// columns (in characters), in one pass over `text` however many there are.
fn locate_all(text: &str, raws: &[RawError]) -> Vec<StyleError> {
    let mut order: Vec<usize> = (0..raws.len()).collect();
    order.sort_by_key(|&i| raws[i].span.start);
    let mut positions = vec![(1, 1); raws.len()];
    let mut chars = text.char_indices().peekable();
    let (mut line, mut column) = (1, 1);
    for i in order {
        let offset = raws[i].span.start;
        while let Some(&(at, c)) = chars.peek() {
            if at >= offset {
                break;
            }
            if c == '\n' {
                line += 1;
                column = 1;
            } else {
                column += 1;
            }
            chars.next();
        }
        positions[i] = (line, column);
    }
    raws.iter()
        .zip(positions)
        .map(|(e, (line, column))| StyleError {
            line,
            column,
            message: e.message.clone(),
            suggestion: e.suggestion.clone(),
        })
        .collect()
}

/// At most 40 characters of `s`, with `…` when cut.
fn shorten(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if s.chars().nth(40).is_some() {
        out.push('…');
    }
    out
}

/// `s` in double quotes, escaped, shortened.
fn quote(s: &str) -> String {
    format!("\"{}\"", shorten(&s.escape_debug().to_string()))
}

/// `s` in backquotes, escaped, shortened.
fn backquote(s: &str) -> String {
    format!("`{}`", shorten(&s.escape_debug().to_string()))
}

/// The closest of `candidates` to `word`: within an edit distance of 2
/// (ignoring case), or one a prefix of the other (at least 3 characters).
fn suggest(word: &str, candidates: &[&str]) -> Option<String> {
    let w = word.to_lowercase();
    let wlen = w.chars().count();
    if wlen == 0 || wlen > 64 {
        return None;
    }
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let cl = c.to_lowercase();
        let clen = cl.chars().count();
        if clen.abs_diff(wlen) > 2 {
            continue;
        }
        let d = edit_distance(&w, &cl);
        if d <= 2 && d < wlen.max(clen) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    if let Some((_, c)) = best {
        return Some((*c).to_owned());
    }
    candidates
        .iter()
        .find(|c| {
            let cl = c.to_lowercase();
            (wlen >= 3 && cl.starts_with(&w)) || (cl.len() >= 3 && w.starts_with(&cl))
        })
        .map(|c| (*c).to_owned())
}

/// Optimal string alignment distance (Levenshtein plus transpositions).
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let width = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * width];
    for i in 0..=a.len() {
        d[i * width] = i;
    }
    for (j, cell) in d.iter_mut().enumerate().take(width) {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * width + j] + 1)
                .min(d[i * width + j - 1] + 1)
                .min(d[(i - 1) * width + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * width + j - 2] + 1);
            }
            d[i * width + j] = v;
        }
    }
    d[a.len() * width + b.len()]
}
