//! Checking values and reporting problems: ranges and their wording,
//! type errors, the error types [`StyleError`] and [`StyleErrors`],
//! turning byte spans into lines and columns, quoting, and "did you mean"
//! suggestions.

use std::fmt;
use std::ops::Range;

use toml::de::DeValue;

use super::parse::RawError;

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
// Ranges, types and names
// ---------------------------------------------------------------------------

pub(super) fn check_range(
    x: f32,
    min: f32,
    max: f32,
    key: &str,
    range: &str,
) -> Result<f32, String> {
    if x.is_finite() && x >= min && x <= max {
        Ok(x)
    } else {
        Err(format!("`{key}` must be {range}, found {x}"))
    }
}

pub(super) fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

pub(super) fn describe_range(min: f32, max: f32, unit: &str) -> String {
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

pub(super) fn type_error(
    span: Range<usize>,
    key: &str,
    expected: &str,
    found: &DeValue<'_>,
) -> RawError {
    RawError::new(
        span,
        format!("`{key}` must be {expected}, found {}", type_name(found)),
    )
}

pub(super) fn valid_name(s: &str) -> Result<(), String> {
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
// Helpers: positions, quoting, suggestions
// ---------------------------------------------------------------------------

pub(super) fn locate(text: &str, e: &RawError) -> StyleError {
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
pub(super) fn locate_all(text: &str, raws: &[RawError]) -> Vec<StyleError> {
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
pub(super) fn shorten(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if s.chars().nth(40).is_some() {
        out.push('…');
    }
    out
}

/// `s` in double quotes, escaped, shortened.
pub(super) fn quote(s: &str) -> String {
    format!("\"{}\"", shorten(&s.escape_debug().to_string()))
}

/// `s` in backquotes, escaped, shortened.
pub(super) fn backquote(s: &str) -> String {
    format!("`{}`", shorten(&s.escape_debug().to_string()))
}

/// The closest of `candidates` to `word`: within an edit distance of 2
/// (ignoring case), or one a prefix of the other (at least 3 characters).
pub(super) fn suggest(word: &str, candidates: &[&str]) -> Option<String> {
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
pub(super) fn edit_distance(a: &str, b: &str) -> usize {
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
