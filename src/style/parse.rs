//! Reading style files: TOML text to one [`Layer`] of settings per file,
//! every problem located by byte span, and the `extends` inheritance that
//! stacks the layers into a [`Style`].

use std::collections::BTreeSet;
use std::ops::Range;

use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::schema::{
    Color, Kind, MinLength, NumList, Spec, Style, Val, MIN_LENGTH_MAX, SPECS, TABLES, TOP_KEYS,
    WINDOW_NAMES,
};
use super::validate::{
    backquote, check_range, describe_range, locate, locate_all, quote, shorten, suggest,
    type_error, unit_suffix, valid_name, StyleError, StyleErrors,
};
use super::{builtin_source, BUILTIN_NAMES};

/// The largest style file accepted, in bytes (256 KiB). Longer texts are
/// rejected before parsing.
pub const MAX_STYLE_BYTES: usize = 256 * 1024;

/// The longest `extends` chain followed: a style may have at most this many
/// ancestors (parent, grandparent, …).
pub const MAX_EXTENDS_DEPTH: usize = 8;

// ---------------------------------------------------------------------------
// Parsing one file
// ---------------------------------------------------------------------------

/// One file's settings, before inheritance: `values[i]` is the value of
/// `SPECS[i]` if the file sets it.
pub(super) struct Layer {
    name: Option<String>,
    /// The parent's name and the byte span of the `extends` value.
    extends: Option<(String, Range<usize>)>,
    pub(super) values: Vec<Option<Val>>,
}

/// An error located by byte span, before conversion to line/column.
pub(super) struct RawError {
    pub(super) span: Range<usize>,
    pub(super) message: String,
    pub(super) suggestion: Option<String>,
}

impl RawError {
    pub(super) fn new(span: Range<usize>, message: String) -> Self {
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
pub(super) fn parse_layer(text: &str) -> (Layer, Vec<StyleError>) {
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
                                "name, extends, [paper], [base], [lines], [hatch], [detail], [fit]"
                                    .to_owned()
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
        Kind::List { min, max, unit } => parse_list(value, key, *min, *max, unit),
    }
}

fn parse_list(
    value: &Spanned<DeValue<'_>>,
    key: &str,
    min: f32,
    max: f32,
    unit: &str,
) -> Result<Val, Vec<RawError>> {
    let range = describe_range(min, max, unit);
    let expected = format!("a list of 1 to {} numbers {range}", NumList::MAX);
    let DeValue::Array(items) = value.get_ref() else {
        return Err(vec![type_error(
            value.span(),
            key,
            &expected,
            value.get_ref(),
        )]);
    };
    if items.is_empty() || items.len() > NumList::MAX {
        return Err(vec![RawError::new(
            value.span(),
            format!("`{key}` must be {expected}, found {} numbers", items.len()),
        )]);
    }
    let mut out = Vec::with_capacity(items.len());
    let mut errors = Vec::new();
    for item in items.iter() {
        match number(item.get_ref()) {
            Some(Ok(x)) => match check_range(x, min, max, key, &range) {
                Ok(x) => out.push(x),
                Err(m) => errors.push(RawError::new(item.span(), m)),
            },
            Some(Err(m)) => errors.push(RawError::new(item.span(), m)),
            None => errors.push(type_error(
                item.span(),
                key,
                &format!("a list of numbers {range}"),
                item.get_ref(),
            )),
        }
    }
    if errors.is_empty() {
        Ok(Val::List(NumList::new(&out)))
    } else {
        Err(errors)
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
