//! The style schema: the colour and keyword types, [`Style`] and its
//! tables with their defaults, writing a style back as TOML, and the
//! table-driven description of every key (`SPECS`) that parsing and
//! writing share.

use std::fmt;
use std::str::FromStr;

use super::validate::{quote, valid_name};

/// The names of the five face windows, in the order of
/// [`MinLength::per_window`]: left eye, right eye, left cheek, right cheek,
/// forehead (the same order as `face::WindowName::ALL`).
pub const WINDOW_NAMES: [&str; 5] = ["LE", "RE", "LC", "RC", "FH"];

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
    /// Which dots a portrait draws.
    Dots {
        /// Only real marks: freckles and moles found on the skin, darker
        /// than the skin around them by a clear contrast (`"freckles"`).
        Freckles = "freckles",
        /// Every isolated pixel the tracking leaves, as the paper draws
        /// them: freckles, but also pores and noise (`"all"`).
        All = "all",
        /// No dots (`"none"`).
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
    /// How the line layer (coherent lines of the whole photo) is drawn.
    pub lines: Lines,
    /// How tone is hatched (pen and ink).
    pub hatch: Hatch,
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
    /// Fill, outline, hatch or nothing. Default [`BaseMode::None`].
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

/// The `[lines]` table: the line layer, the coherent lines (flow-based
/// difference of Gaussians) of the whole photo: eyes, brows, nose, lips,
/// jaw, hair, clothing. A line's width follows its strength, from
/// `width_min` for the faintest line drawn to `width_max` for the
/// strongest, and narrows at its ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lines {
    /// Whether the layer is drawn. Default true.
    pub draw: bool,
    /// Ink colour of the lines and solid areas. Default `#000000`.
    pub color: Color,
    /// Opacity, 0..=1. Default 1.
    pub intensity: f32,
    /// Width of the faintest line in px, 0.1..=20. Default 0.7.
    pub width_min: f32,
    /// Width of the strongest line in px, 0.1..=20 (at least `width_min`).
    /// Default 2.5.
    pub width_max: f32,
    /// Fraction of a line's length, 0..=0.5, over which it narrows at each
    /// end. Default 0.25.
    pub taper: f32,
    /// Lines shorter than this many px are not drawn, 0..=10 000. Default 6.
    pub min_length: f32,
    /// σc of the DoG across the flow, px, 0.3..=10. Default 1.
    pub sigma_c: f32,
    /// σm of the smoothing along the flow, px, 0.5..=20. Default 3.
    pub sigma_m: f32,
    /// ρ, the weight of the surround Gaussian, 0.5..=1. Default 0.99.
    pub rho: f32,
    /// ρ on the nose (below and between the eyes), 0.5..=1: nearer 1 draws
    /// its soft wings and nostrils; equal to `rho`, the nose is filtered as
    /// the rest of the face. Default 0.998.
    pub nose_rho: f32,
    /// ρ on the brows (above each eye), 0.5..=1: nearer 1 draws a brow's
    /// soft upper edge and a faint brow; equal to `rho`, the brows are
    /// filtered as the rest of the face. Default 0.995.
    pub brow_rho: f32,
    /// How much darker the lips are drawn from by their redness, grey
    /// levels at their reddest, 0..=255: their outline, a change of hue
    /// more than of lightness, then becomes a line. 0 reads luma alone.
    /// Default 48.
    pub lip_contrast: f32,
    /// The least contrast of the face, grey levels (the standard deviation
    /// of the face box's luma), 0..=128: a flatter photo is stretched up to
    /// it, by at most 1.6, before its lines are sought. 0 reads the photo as
    /// it is. Default 58.
    pub min_contrast: f32,
    /// τ, the threshold that starts a line (smaller: fewer lines), 0.01..=1.
    /// Default 0.5.
    pub tau: f32,
    /// The weaker threshold a line may continue through (hysteresis),
    /// 0.01..=1, at least `tau`. Default 0.85.
    pub tau_low: f32,
    /// FDoG passes, 1..=4: each further pass pastes the lines onto the
    /// photo and filters again, joining broken lines. Default 2.
    pub passes: u32,
}

/// A short list of numbers, as a style key's value (`[0.85, 0.65]`): at
/// most [`NumList::MAX`], stored inline so styles stay plain, copyable data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NumList {
    len: usize,
    values: [f32; NumList::MAX],
}

impl NumList {
    /// The most numbers a list holds.
    pub const MAX: usize = 8;

    /// A list of the first `MAX` of `values`.
    pub fn new(values: &[f32]) -> Self {
        let mut v = [0.0; Self::MAX];
        let len = values.len().min(Self::MAX);
        v[..len].copy_from_slice(&values[..len]);
        NumList { len, values: v }
    }

    /// The numbers.
    pub fn as_slice(&self) -> &[f32] {
        &self.values[..self.len]
    }
}

/// The `[hatch]` table: tone rendered as nested hatching, in full ink, so
/// every renderer and printer shows the same picture. The photo's tone
/// (its luma blurred at 1.5 % of the face width, through `gamma`) is cut at
/// `levels`; where it is darker than a level, that level's hatch lines are
/// drawn: the first level at `spacing`, the second in between (half the
/// spacing), the third across at the next of `angles`, the fourth in
/// between those, and so on. Every line of a lighter level is also in each
/// darker one, so a tone change adds or removes lines and never re-lays
/// them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hatch {
    /// Whether tone is hatched. Default false.
    pub draw: bool,
    /// Ink colour of the hatch lines. Default `#000000`.
    pub color: Color,
    /// The tone levels, luma 0..=1 from light to dark, 1 to 8 of them.
    /// Default `[0.85, 0.65, 0.45, 0.25]`.
    pub levels: NumList,
    /// Hatch directions in degrees, -180..=180 (0 = horizontal, positive
    /// counter-clockwise), 1 to 8; each serves two levels. Default
    /// `[45, -45]`.
    pub angles: NumList,
    /// Distance between the lines of the first level, px, 1..=100.
    /// Default 4.
    pub spacing: f32,
    /// Width of a hatch line, px, 0.1..=20. Default 0.9.
    pub width: f32,
    /// Amplitude of a hatch line's gentle wobble, px, 0..=5. Default 0.3.
    pub wobble: f32,
    /// How far a line runs past the edge of its tone region, px, 0..=20.
    /// Default 0.5.
    pub overshoot: f32,
    /// Length over which a line's ends narrow, px, 0..=20. Default 1.5.
    pub taper: f32,
    /// The tone curve: tone is `luma^gamma`, 0.2..=5 (below 1 darkens the
    /// mid-tones). Default 1.
    pub gamma: f32,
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
    /// Which dots are drawn. Default [`Dots::Freckles`].
    pub dots: Dots,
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
                mode: BaseMode::None,
                color: Color::BLACK,
                opacity: 1.0,
                outline_width: 0.6,
                hatch_angle: 45.0,
                hatch_spacing: 3.0,
                hatch_width: 0.8,
                cross_hatch: false,
                min_area: 4,
            },
            lines: Lines {
                draw: true,
                color: Color::BLACK,
                intensity: 1.0,
                width_min: 0.7,
                width_max: 2.5,
                taper: 0.25,
                min_length: 6.0,
                sigma_c: 1.0,
                sigma_m: 3.0,
                rho: 0.99,
                nose_rho: 0.998,
                brow_rho: 0.995,
                lip_contrast: 48.0,
                min_contrast: 58.0,
                tau: 0.5,
                tau_low: 0.85,
                passes: 2,
            },
            hatch: Hatch {
                draw: false,
                color: Color::BLACK,
                levels: NumList::new(&[0.85, 0.65, 0.45, 0.25]),
                angles: NumList::new(&[45.0, -45.0]),
                spacing: 4.0,
                width: 0.9,
                wobble: 0.3,
                overshoot: 0.5,
                taper: 1.5,
                gamma: 1.0,
            },
            detail: Detail {
                width: 1.0,
                intensity: 1.0,
                color: Color::BLACK,
                taper: 0.0,
                cap: Cap::Round,
                join: Join::Round,
                min_length: MinLength::UNSET,
                dots: Dots::Freckles,
                dot_radius: 0.6,
                jitter: 0.0,
                seed: 1,
            },
            fit: FitStyle {
                tolerance: 0.9,
                corner_angle: 60.0,
            },
        }
    }
}

impl Style {
    /// The style as a complete TOML style file (every key written, no
    /// `extends`), which [`parse_style`](super::parse_style) reads back to an equal style.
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
                    Val::List(l) => {
                        let items: Vec<String> =
                            l.as_slice().iter().map(|x| format!("{x:?}")).collect();
                        format!("[{}]", items.join(", "))
                    }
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

// ---------------------------------------------------------------------------
// The schema
// ---------------------------------------------------------------------------

pub(super) const TABLES: [&str; 6] = ["paper", "base", "lines", "hatch", "detail", "fit"];
pub(super) const TOP_KEYS: [&str; 2] = ["name", "extends"];

/// One parsed value of a key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Val {
    Num(f32),
    Int(u64),
    Bool(bool),
    Color(Color),
    Word(usize),
    MinLen(MinLength),
    List(NumList),
}

pub(super) enum Kind {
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
    /// A list of 1 to [`NumList::MAX`] numbers, each in an inclusive range.
    List {
        min: f32,
        max: f32,
        unit: &'static str,
    },
}

pub(super) struct Spec {
    pub(super) table: &'static str,
    pub(super) key: &'static str,
    pub(super) kind: Kind,
    pub(super) set: fn(&mut Style, Val),
    pub(super) get: fn(&Style) -> Val,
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
    (list $t:literal . $k:literal, $min:literal ..= $max:literal $unit:literal, $($f:ident).+) => {
        Spec {
            table: $t,
            key: $k,
            kind: Kind::List { min: $min, max: $max, unit: $unit },
            set: |s, v| {
                if let Val::List(x) = v {
                    s.$($f).+ = x;
                }
            },
            get: |s| Val::List(s.$($f).+),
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
pub(super) static SPECS: &[Spec] = &[
    spec!(color "paper"."color", paper.color),
    spec!(word "base"."mode", BaseMode, base.mode),
    spec!(color "base"."color", base.color),
    spec!(num "base"."opacity", 0.0..=1.0 "", base.opacity),
    // Not 0: a stroke of width 0 is a hairline to tiny-skia and nothing to
    // an SVG renderer, so the PNG and the SVG would differ.
    spec!(num "base"."outline_width", 0.05..=50.0 "px", base.outline_width),
    spec!(num "base"."hatch_angle", -180.0..=180.0 "degrees", base.hatch_angle),
    spec!(num "base"."hatch_spacing", 0.5..=100.0 "px", base.hatch_spacing),
    spec!(num "base"."hatch_width", 0.05..=20.0 "px", base.hatch_width),
    spec!(bool "base"."cross_hatch", base.cross_hatch),
    spec!(int "base"."min_area", 0..=1_000_000, "square px", u32, base.min_area),
    spec!(bool "lines"."draw", lines.draw),
    spec!(color "lines"."color", lines.color),
    spec!(num "lines"."intensity", 0.0..=1.0 "", lines.intensity),
    spec!(num "lines"."width_min", 0.1..=20.0 "px", lines.width_min),
    spec!(num "lines"."width_max", 0.1..=20.0 "px", lines.width_max),
    spec!(num "lines"."taper", 0.0..=0.5 "", lines.taper),
    spec!(num "lines"."min_length", 0.0..=10_000.0 "px", lines.min_length),
    spec!(num "lines"."sigma_c", 0.3..=10.0 "px", lines.sigma_c),
    spec!(num "lines"."sigma_m", 0.5..=20.0 "px", lines.sigma_m),
    spec!(num "lines"."rho", 0.5..=1.0 "", lines.rho),
    spec!(num "lines"."nose_rho", 0.5..=1.0 "", lines.nose_rho),
    spec!(num "lines"."brow_rho", 0.5..=1.0 "", lines.brow_rho),
    spec!(num "lines"."lip_contrast", 0.0..=255.0 "grey levels", lines.lip_contrast),
    spec!(num "lines"."min_contrast", 0.0..=128.0 "grey levels", lines.min_contrast),
    spec!(num "lines"."tau", 0.01..=1.0 "", lines.tau),
    spec!(num "lines"."tau_low", 0.01..=1.0 "", lines.tau_low),
    spec!(int "lines"."passes", 1..=4, "", u32, lines.passes),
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
    spec!(word "detail"."dots", Dots, detail.dots),
    spec!(num "detail"."dot_radius", 0.0..=20.0 "px", detail.dot_radius),
    spec!(num "detail"."jitter", 0.0..=5.0 "px", detail.jitter),
    spec!(int "detail"."seed", 0..=u64::MAX, "", u64, detail.seed),
    // After [detail], so a misplaced `width` is suggested as the detail
    // stroke's.
    spec!(bool "hatch"."draw", hatch.draw),
    spec!(color "hatch"."color", hatch.color),
    spec!(list "hatch"."levels", 0.0..=1.0 "", hatch.levels),
    spec!(list "hatch"."angles", -180.0..=180.0 "degrees", hatch.angles),
    spec!(num "hatch"."spacing", 1.0..=100.0 "px", hatch.spacing),
    spec!(num "hatch"."width", 0.1..=20.0 "px", hatch.width),
    spec!(num "hatch"."wobble", 0.0..=5.0 "px", hatch.wobble),
    spec!(num "hatch"."overshoot", 0.0..=20.0 "px", hatch.overshoot),
    spec!(num "hatch"."taper", 0.0..=20.0 "px", hatch.taper),
    spec!(num "hatch"."gamma", 0.2..=5.0 "", hatch.gamma),
    spec!(num "fit"."tolerance", 0.05..=10.0 "px", fit.tolerance),
    spec!(num "fit"."corner_angle", 1.0..=179.0 "degrees", fit.corner_angle),
];

pub(super) const MIN_LENGTH_MAX: f32 = 10_000.0;
