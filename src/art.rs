//! SVG line art as input: a drawing (ours, or one made in any editor)
//! parsed by usvg and rendered by resvg onto white paper, under limits.
//!
//! Like a photo decoder this is a boundary to untrusted bytes, so every
//! resource is bounded before it is spent: the file size, the XML node
//! count, the nesting depth (checked without recursion, so 10000 nested
//! groups are an error, not a stack overflow) and the rendered size. Nothing
//! outside the document is read: `<image>` elements are dropped, whether
//! they link a file, a URL or embed data, and text is not drawn (no fonts
//! are loaded). Filters and markers are not applied either (their cost is
//! not bounded by the document's size: a blur of radius 1e5 on every
//! shape; a marker of a thousand shapes on every vertex of a long path).
//! All four are reported as notes. What the renderer expands (clip paths,
//! masks and patterns converted per element using them, `<use>`) is
//! estimated and held to the node limit before conversion.

use image::RgbImage;

use crate::photo::DecodeLimits;
use crate::{Error, Limit, SvgLimit};

/// Limits on an SVG document, checked before it is converted or rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SvgLimits {
    /// Largest accepted file, bytes.
    pub max_bytes: u64,
    /// Largest accepted number of XML nodes (elements, attributes' owners,
    /// text runs).
    pub max_nodes: u32,
    /// Deepest accepted element nesting.
    pub max_depth: u32,
}

impl SvgLimits {
    /// The defaults: 16 MiB, 1 000 000 nodes, 256 levels.
    pub const DEFAULT: SvgLimits = SvgLimits {
        max_bytes: 16 << 20,
        max_nodes: 1_000_000,
        max_depth: 256,
    };
}

impl Default for SvgLimits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Rendered line art with what was left out of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Art {
    /// The drawing on white, one pixel per SVG user unit (CSS pixel).
    pub rgb: RgbImage,
    /// What was not drawn, one sentence each (linked or embedded images,
    /// text, filters), for the caller to show as warnings.
    pub notes: Vec<String>,
}

/// Whether `data` looks like an SVG document rather than a photo: after an
/// optional byte-order mark and white space it starts with `<`. Photos
/// (JPEG, PNG) never do. O(1) in practice.
pub fn looks_like_svg(data: &[u8]) -> bool {
    let data = data.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(data);
    data.iter()
        .find(|b| !b.is_ascii_whitespace())
        .is_some_and(|&b| b == b'<')
}

/// Parses an SVG document and renders it on white at its own size (its
/// `width` and `height`, or its `viewBox`, in CSS pixels). `size` bounds the
/// rendered image the way it bounds a decoded photo, and it must be at
/// least 32×32 like a photo. Cost: O(bytes) to parse, O(pixels × paths) to
/// render at worst.
pub fn render_svg(data: &[u8], limits: &SvgLimits, size: &DecodeLimits) -> Result<Art, Error> {
    let bad = |m: String| Error::Svg(m);
    let over = |limit, message| Error::SvgLimit { limit, message };
    if data.len() as u64 > limits.max_bytes {
        return Err(over(
            SvgLimit::Bytes,
            format!(
                "the SVG is {} bytes; the most accepted is {} bytes",
                data.len(),
                limits.max_bytes
            ),
        ));
    }
    let text = std::str::from_utf8(data).map_err(|e| {
        bad(format!(
            "the SVG is not UTF-8 text (invalid byte at offset {})",
            e.valid_up_to()
        ))
    })?;
    let xml_opt = usvg::roxmltree::ParsingOptions {
        // A DTD can define entities that expand without bound; SVG line art
        // has no use for them.
        allow_dtd: false,
        nodes_limit: limits.max_nodes,
        // No external entities: nothing outside the document is read.
        entity_resolver: None,
    };
    let doc =
        usvg::roxmltree::Document::parse_with_options(text, xml_opt).map_err(|e| match e {
            usvg::roxmltree::Error::NodesLimitReached => over(
                SvgLimit::Nodes,
                format!(
                    "the SVG has more than {} XML nodes, the most accepted",
                    limits.max_nodes
                ),
            ),
            usvg::roxmltree::Error::DtdDetected => {
                bad("the SVG has a <!DOCTYPE> with a DTD, which is not read; remove it".to_string())
            }
            e => bad(format!("the SVG is not well-formed XML: {e}")),
        })?;
    let root = doc.root_element();
    if root.tag_name().name() != "svg" {
        return Err(bad(format!(
            "the document's root element is <{}>, not <svg>",
            root.tag_name().name()
        )));
    }
    check_depth(&doc, limits.max_depth).map_err(|m| over(SvgLimit::Depth, m))?;
    let expanded = expanded_nodes(&doc);
    if expanded > limits.max_nodes as u64 {
        return Err(over(
            SvgLimit::Nodes,
            format!(
                "the SVG draws about {expanded} nodes once its references (clip paths, \
                 masks, patterns, <use>) are expanded for every element using them; \
                 the most accepted is {}",
                limits.max_nodes
            ),
        ));
    }
    let notes = notes(&doc);

    let opt = usvg::Options {
        resources_dir: None,
        image_href_resolver: usvg::ImageHrefResolver {
            resolve_data: Box::new(|_, _, _| None),
            resolve_string: Box::new(|_, _| None),
        },
        // One more than ours so that our own check, with its clearer
        // message, always comes first.
        max_depth: limits.max_depth.saturating_add(1),
        // Filters and markers are off. Line art needs neither, and both
        // cost what the document does not show: a blur or morphology of
        // huge radius, or turbulence of a thousand octaves, takes minutes
        // per element; a marker of a thousand shapes on every vertex of a
        // 10000-vertex path is ten million shapes (from a 100 KB file: two
        // minutes and 6 GB). The injected sheet outranks the document.
        style_sheet: Some(
            "* { filter: none !important; marker-start: none !important; \
             marker-mid: none !important; marker-end: none !important; }"
                .to_string(),
        ),
        ..usvg::Options::default()
    };
    let tree =
        guarded("converting it", || usvg::Tree::from_xmltree(&doc, &opt))?.map_err(
            |e| match e {
                usvg::Error::InvalidSize => bad(
                    "the SVG has no usable size: give it width and height, or a viewBox"
                        .to_string(),
                ),
                // usvg's own caps on what `<use>` expands to: a fixed 1 000 000
                // elements, and our depth (plus one). Only the depth can be raised.
                usvg::Error::ElementsLimitReached
                | usvg::Error::ParsingFailed(usvg::roxmltree::Error::NodesLimitReached) => over(
                    SvgLimit::Depth,
                    format!(
                        "the SVG's <use> references expand to more than 1000000 elements \
                 or nest more than {} deep",
                        limits.max_depth
                    ),
                ),
                e => bad(format!("cannot read the SVG: {e}")),
            },
        )?;
    drop(doc);
    check_extent(tree.root(), 1.0, size).map_err(bad)?;

    let s = tree.size();
    let (fw, fh) = (s.width().ceil(), s.height().ceil());
    let cost = draw_cost(tree.root(), fw, fh);
    let budget = DRAW_BUDGET * (fw as f64 * fh as f64).max(1e6);
    if cost.is_nan() || cost > budget {
        return Err(bad(format!(
            "the SVG would take about {:.0} times its canvas in pixels painted to draw; \
             the most drawn is {DRAW_BUDGET:.0} times",
            cost / (fw as f64 * fh as f64).max(1.0)
        )));
    }
    // Checked as floats first: a declared size can be any number.
    let side = fw.max(fh);
    let (w, h) = (
        fw.min(u32::MAX as f32) as u32,
        fh.min(u32::MAX as f32) as u32,
    );
    if side > size.max_side as f32 {
        return Err(Error::TooLarge {
            width: w,
            height: h,
            limit: Limit::Side { max: size.max_side },
        });
    }
    size.check(w, h, 4, true)?;
    if w < 32 || h < 32 {
        return Err(Error::TooSmall {
            width: w,
            height: h,
        });
    }
    let mut pixmap =
        tiny_skia::Pixmap::new(w, h).ok_or_else(|| bad(format!("cannot make a {w}×{h} canvas")))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    // Opaque paper under everything, so the premultiplied pixels are the
    // colours themselves.
    let raw = pixmap
        .pixels()
        .iter()
        .flat_map(|p| [p.red(), p.green(), p.blue()])
        .collect();
    let rgb =
        RgbImage::from_raw(w, h, raw).ok_or_else(|| bad(format!("cannot make a {w}×{h} image")))?;
    Ok(Art { rgb, notes })
}

/// Runs a call into usvg or resvg, turning a panic there into an error.
/// Those are bugs in them that a hostile document can reach (a mask
/// 1e38 wide in object units overflows usvg's region arithmetic), and this
/// library does not panic on any input. A panic hook still sees it.
fn guarded<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, Error> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|p| {
        let why = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Error::Svg(format!(
            "the SVG renderer failed {what} ({why}); the drawing has values too extreme to draw"
        ))
    })
}

/// How many canvases' worth of pixels a drawing may paint (at least a
/// megapixel's worth). Ink on paper is a few canvases; 2000 translucent
/// rectangles over a 4096² canvas, a 120 KB file, are 4000 (each needs a
/// layer of its own) and took ten minutes.
pub const DRAW_BUDGET: f64 = 64.0;

/// An estimate of the pixels resvg paints for a tree drawn on a `w × h`
/// canvas: each fill the lesser of its box and what its outline encloses
/// plus its length, each stroke the lesser of its box and its length times
/// its width, each group drawn into a layer of its own (for
/// opacity, a clip path or a mask) its box again, plus what its clip path
/// and mask draw; every box clipped to the canvas. Iterative over groups.
/// Cost: O(nodes + path points).
fn draw_cost(root: &usvg::Group, w: f32, h: f32) -> f64 {
    let area = |l: f32, t: f32, r: f32, b: f32| -> f64 {
        let cw = (r.min(w) - l.max(0.0)).max(0.0) as f64;
        let ch = (b.min(h) - t.max(0.0)).max(0.0) as f64;
        cw * ch
    };
    let mut cost = 0.0f64;
    let mut stack = vec![root];
    while let Some(group) = stack.pop() {
        if group.should_isolate() {
            if let Some(r) = group.abs_layer_bounding_box() {
                cost += area(r.left(), r.top(), r.right(), r.bottom());
            }
        }
        if let Some(c) = group.clip_path() {
            stack.push(c.root());
        }
        if let Some(m) = group.mask() {
            stack.push(m.root());
        }
        for node in group.children() {
            match node {
                usvg::Node::Group(g) => stack.push(g),
                usvg::Node::Path(p) if p.is_visible() => {
                    let bbox = p.abs_stroke_bounding_box().or(p.abs_bounding_box());
                    let boxed =
                        bbox.map_or(0.0, |r| area(r.left(), r.top(), r.right(), r.bottom()));
                    let (sx, sy) = p.abs_transform().get_scale();
                    let scale = sx.max(sy) as f64;
                    let (len, inside) = outline_measure(p.data());
                    if p.fill().is_some() {
                        // Scanning a fill costs what it covers plus its
                        // edges, never more than its box.
                        cost += boxed.min(inside * scale * scale + len * scale);
                    }
                    if let Some(st) = p.stroke() {
                        let width = st.width().get() as f64 * scale + 2.0;
                        cost += boxed.min(len * scale * width);
                    }
                }
                _ => {}
            }
        }
    }
    cost
}

/// The length of a path's control polygon (at least the curve's length)
/// and the sum over its sub-paths of the absolute area that polygon
/// encloses, in the path's own units.
fn outline_measure(path: &tiny_skia::Path) -> (f64, f64) {
    use tiny_skia::PathSegment as S;
    let (mut len, mut inside) = (0.0f64, 0.0f64);
    let (mut start, mut cur) = ((0.0f64, 0.0f64), (0.0f64, 0.0f64));
    let mut shoelace = 0.0f64;
    let step = |to: (f64, f64), cur: &mut (f64, f64), len: &mut f64, sh: &mut f64| {
        *len += (to.0 - cur.0).hypot(to.1 - cur.1);
        *sh += cur.0 * to.1 - to.0 * cur.1;
        *cur = to;
    };
    let pt = |p: tiny_skia::Point| (p.x as f64, p.y as f64);
    for seg in path.segments() {
        match seg {
            S::MoveTo(p) => {
                // Close the previous sub-path's area.
                step(start, &mut cur, &mut 0.0, &mut shoelace);
                inside += shoelace.abs() / 2.0;
                shoelace = 0.0;
                start = pt(p);
                cur = start;
            }
            S::LineTo(p) => step(pt(p), &mut cur, &mut len, &mut shoelace),
            S::QuadTo(a, p) => {
                for q in [a, p] {
                    step(pt(q), &mut cur, &mut len, &mut shoelace);
                }
            }
            S::CubicTo(a, b, p) => {
                for q in [a, b, p] {
                    step(pt(q), &mut cur, &mut len, &mut shoelace);
                }
            }
            S::Close => step(start, &mut cur, &mut len, &mut shoelace),
        }
    }
    step(start, &mut cur, &mut 0.0, &mut shoelace);
    inside += shoelace.abs() / 2.0;
    (len, inside)
}

/// An upper estimate of the nodes the renderer handles once every
/// reference is expanded where it is used: usvg converts a clip path, mask
/// or pattern anew for each element that uses it (a 300 KB file of 2000
/// rectangles, each masked by a mask of 2000 circles, becomes 4 million
/// nodes: 26 s and 2 GB before anything is drawn). Counts the document's
/// nodes, plus, for every `url(#id)` and `href="#id"` in an attribute or
/// inline style, the expanded size of its target (nothing for gradients,
/// which are shared, nor for filters and markers, which are off); a
/// reference in a style sheet may apply to every element, so it counts
/// once per element.
/// Iterative over the document; memoised per id, with cycles counted once.
/// Cost: O(nodes + references).
fn expanded_nodes(doc: &usvg::roxmltree::Document) -> u64 {
    use std::collections::HashMap;
    let ids: HashMap<&str, usvg::roxmltree::Node> = doc
        .descendants()
        .filter_map(|n| n.attribute("id").map(|id| (id, n)))
        .collect();
    // The ids a node refers to in its own attributes.
    fn refs<'a>(n: usvg::roxmltree::Node<'a, '_>) -> Vec<&'a str> {
        let mut out = Vec::new();
        for a in n.attributes() {
            let v = a.value();
            if a.name() == "href" {
                if let Some(id) = v.strip_prefix('#') {
                    out.push(id);
                }
            }
            out.extend(url_ids(v));
        }
        out
    }
    // Expanded size of the subtree of `root`, resolving the references
    // inside it first (post-order, with an explicit stack).
    fn size_of<'a, 'i>(
        root: &'a str,
        ids: &HashMap<&'a str, usvg::roxmltree::Node<'a, 'i>>,
        memo: &mut HashMap<&'a str, u64>,
    ) -> u64 {
        let mut stack = vec![(root, false)];
        while let Some((id, ready)) = stack.pop() {
            if memo.contains_key(id) && !ready {
                continue;
            }
            // Gradients are shared, not converted per use; filters and
            // markers are off.
            let shared = |n: &usvg::roxmltree::Node| {
                matches!(
                    n.tag_name().name(),
                    "linearGradient" | "radialGradient" | "filter" | "marker"
                )
            };
            let Some(node) = ids.get(id).filter(|n| !shared(n)) else {
                memo.insert(id, 0);
                continue;
            };
            let inner: Vec<&'a str> = node.descendants().flat_map(refs).collect();
            if !ready {
                // A cycle meets its own id in progress: it counts as 1.
                memo.insert(id, 1);
                stack.push((id, true));
                stack.extend(
                    inner
                        .into_iter()
                        .filter(|r| !memo.contains_key(r))
                        .map(|r| (r, false)),
                );
                continue;
            }
            let own = node.descendants().count() as u64;
            let total = inner
                .iter()
                .map(|r| memo.get(r).copied().unwrap_or(0))
                .fold(own, u64::saturating_add);
            memo.insert(id, total);
        }
        memo.get(root).copied().unwrap_or(0)
    }
    let mut memo: HashMap<&str, u64> = HashMap::new();
    let elements = doc.descendants().filter(|n| n.is_element()).count() as u64;
    let mut total = doc.descendants().count() as u64;
    for n in doc.descendants() {
        for id in refs(n) {
            total = total.saturating_add(size_of(id, &ids, &mut memo));
        }
        if n.is_element() && n.tag_name().name() == "style" {
            let ids_in_sheet: Vec<&str> = n
                .descendants()
                .filter_map(|t| t.text())
                .flat_map(url_ids)
                .collect();
            for id in ids_in_sheet {
                total = total.saturating_add(size_of(id, &ids, &mut memo).saturating_mul(elements));
            }
        }
    }
    total
}

/// The ids of every `url(#id)` in a value (quotes and spaces allowed).
fn url_ids(v: &str) -> impl Iterator<Item = &str> {
    v.match_indices("url(").filter_map(move |(i, _)| {
        let rest = v[i + 4..].trim_start().trim_start_matches(['\'', '"']);
        let id = rest.strip_prefix('#')?;
        let end = id.find(|c: char| c == ')' || c == '\'' || c == '"' || c.is_whitespace())?;
        Some(&id[..end])
    })
}

/// Refuses documents nested deeper than `max_depth` elements. Iterative, so
/// depth costs no stack.
fn check_depth(doc: &usvg::roxmltree::Document, max_depth: u32) -> Result<(), String> {
    let mut stack = vec![(doc.root_element(), 1u32)];
    while let Some((node, depth)) = stack.pop() {
        if depth > max_depth {
            return Err(format!(
                "the SVG nests elements more than {max_depth} deep, the most accepted"
            ));
        }
        stack.extend(
            node.children()
                .filter(|c| c.is_element())
                .map(|c| (c, depth + 1)),
        );
    }
    Ok(())
}

/// The farthest any shape may reach from the origin, in pixels. The
/// rasterizer's fixed-point edge arithmetic fails on shapes many orders of
/// magnitude larger than the canvas (a filled circle of radius 1e10 makes
/// it index out of bounds); no drawing needs a million pixels.
pub const MAX_EXTENT: f32 = 1e6;

/// Refuses a drawing with a shape beyond [`MAX_EXTENT`], in the main tree
/// or in any clip path, mask or pattern, or with a pattern whose tile would
/// be drawn larger than `size` allows (resvg draws each tile into a canvas
/// of its own, at the tile's size times the scale it is painted at: a
/// 100000 px tile would be a 40 GB allocation, which aborts). `scale` is
/// the scale the group is drawn at: 1 for the drawing, the tile's for a
/// pattern's content. Groups are walked with a stack; clip paths, masks and
/// patterns recurse, as deep as they nest.
fn check_extent(root: &usvg::Group, scale: f32, size: &DecodeLimits) -> Result<(), String> {
    let mut stack = vec![root];
    while let Some(group) = stack.pop() {
        for node in group.children() {
            match node {
                usvg::Node::Group(g) => {
                    let mut result = Ok(());
                    node.subroots(|sub| {
                        if result.is_ok() {
                            result = check_extent(sub, scale, size);
                        }
                    });
                    result?;
                    stack.push(g);
                }
                usvg::Node::Path(p) => {
                    check_path_extent(p, scale)?;
                    let paints = [p.fill().map(|f| f.paint()), p.stroke().map(|s| s.paint())];
                    for paint in paints.into_iter().flatten() {
                        if let usvg::Paint::Pattern(pattern) = paint {
                            let tile = tile_scale(p, pattern, scale, size)?;
                            check_extent(pattern.root(), tile, size)?;
                        }
                    }
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// Refuses a path reaching beyond [`MAX_EXTENT`] once drawn at `scale`.
fn check_path_extent(p: &usvg::Path, scale: f32) -> Result<(), String> {
    let local = p.data().bounds();
    let boxes = [
        Some((local.left(), local.top(), local.right(), local.bottom())),
        p.abs_stroke_bounding_box()
            .map(|r| (r.left(), r.top(), r.right(), r.bottom())),
    ];
    for (l, t, r, b) in boxes.into_iter().flatten() {
        let far = [l, t, r, b].into_iter().map(f32::abs).fold(0.0, f32::max) * scale;
        if !far.is_finite() || far > MAX_EXTENT {
            return Err(format!(
                "the SVG has a shape reaching {far:.0} px from the origin; \
                 the most drawn is {MAX_EXTENT:.0} px"
            ));
        }
    }
    Ok(())
}

/// The scale a pattern's tile is drawn at when it paints `path` (as resvg
/// computes it, the larger axis), after checking the tile's canvas against
/// the size limits.
fn tile_scale(
    path: &usvg::Path,
    pattern: &usvg::Pattern,
    scale: f32,
    size: &DecodeLimits,
) -> Result<f32, String> {
    let (sx, sy) = path
        .abs_transform()
        .pre_concat(pattern.transform())
        .get_scale();
    let s = scale * sx.max(sy);
    let rect = pattern.rect();
    let (w, h) = (rect.width() * s, rect.height() * s);
    let fits = w.is_finite()
        && h.is_finite()
        && w.round() <= size.max_side as f32
        && h.round() <= size.max_side as f32
        && (w.round() as u64 * h.round() as u64) <= size.max_pixels
        && (w.round() as u64 * h.round() as u64).saturating_mul(4) <= size.max_alloc;
    if !fits {
        return Err(format!(
            "the SVG has a pattern whose tile would be drawn at {w:.0}×{h:.0} pixels; \
             the most accepted is {} pixels a side, {} pixels and {} MiB",
            size.max_side,
            size.max_pixels,
            size.max_alloc >> 20
        ));
    }
    Ok(s)
}

/// What will not be drawn: images (never loaded), filters and markers
/// (off) and text (no fonts), one sentence per kind present.
fn notes(doc: &usvg::roxmltree::Document) -> Vec<String> {
    // Element, what one is called, and why it is left out.
    const LEFT_OUT: [(&str, &str, &str); 4] = [
        (
            "image",
            "<image> element",
            "not drawn: linked and embedded images are not read",
        ),
        (
            "filter",
            "filter effect",
            "not applied: filters are not drawn",
        ),
        ("marker", "marker", "not drawn: markers are not drawn"),
        (
            "text",
            "<text> element",
            "not drawn: text is not rendered; convert it to paths",
        ),
    ];
    LEFT_OUT
        .iter()
        .filter_map(|&(name, what, why)| {
            let n = doc
                .descendants()
                .filter(|n| n.is_element() && n.tag_name().name() == name)
                .count();
            (n > 0).then(|| format!("{n} {what}{} {why}", if n == 1 { "" } else { "s" }))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn render(svg: &str) -> Result<Art, Error> {
        render_svg(svg.as_bytes(), &SvgLimits::DEFAULT, &DecodeLimits::DEFAULT)
    }

    fn ink(art: &Art) -> usize {
        art.rgb.pixels().filter(|p| p.0[0] < 128).count()
    }

    #[test]
    fn a_black_rectangle_renders_at_its_size() {
        let art = render(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="40">
                 <rect x="10" y="10" width="20" height="10" fill="black"/></svg>"#,
        )
        .unwrap();
        assert_eq!(art.rgb.dimensions(), (64, 40));
        assert_eq!(ink(&art), 200);
        assert_eq!(art.rgb.get_pixel(0, 0).0, [255, 255, 255]);
        assert!(art.notes.is_empty());
    }

    #[test]
    fn the_view_box_gives_the_size_when_there_is_no_width() {
        let art = render(
            r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 50 70">
                 <path d="M5 5 L45 65" stroke="black" stroke-width="3"/></svg>"#,
        )
        .unwrap();
        assert_eq!(art.rgb.dimensions(), (50, 70));
        assert!(ink(&art) > 100);
    }

    #[test]
    fn deep_nesting_is_refused_without_recursion() {
        let n = 10_000;
        let svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">{}{}</svg>"#,
            "<g>".repeat(n),
            "</g>".repeat(n)
        );
        let e = render(&svg).unwrap_err().to_string();
        assert!(e.contains("more than 256 deep"), "{e}");
    }

    #[test]
    fn node_and_byte_limits_are_checked() {
        let svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">{}</svg>"#,
            "<rect/>".repeat(100)
        );
        let tight = SvgLimits {
            max_nodes: 50,
            ..SvgLimits::DEFAULT
        };
        let e = render_svg(svg.as_bytes(), &tight, &DecodeLimits::DEFAULT).unwrap_err();
        assert!(e.to_string().contains("more than 50 XML nodes"), "{e}");
        let small = SvgLimits {
            max_bytes: 100,
            ..SvgLimits::DEFAULT
        };
        let e = render_svg(svg.as_bytes(), &small, &DecodeLimits::DEFAULT).unwrap_err();
        assert!(e.to_string().contains("most accepted is 100 bytes"), "{e}");
    }

    #[test]
    fn images_are_not_loaded_and_are_reported() {
        let dir = std::env::temp_dir().join(format!("linemorph-art-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("black.png");
        image::RgbImage::from_pixel(40, 40, image::Rgb([0, 0, 0]))
            .save(&png)
            .unwrap();
        let svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
                    width="40" height="40"><image width="40" height="40" xlink:href="{}"/>
                 <image width="40" height="40" href="file://{}"/></svg>"#,
            png.display(),
            png.display()
        );
        let art = render(&svg).unwrap();
        assert_eq!(ink(&art), 0, "the linked image must not be drawn");
        assert_eq!(art.notes.len(), 1);
        assert!(art.notes[0].starts_with("2 <image> elements not drawn"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn malformed_and_odd_documents_are_errors() {
        let cases: &[(&str, &str)] = &[
            ("<svg", "not well-formed"),
            ("<html></html>", "root element is <html>"),
            (
                r#"<!DOCTYPE svg [<!ENTITY a "aaaa">]><svg xmlns="http://www.w3.org/2000/svg"/>"#,
                "DTD",
            ),
            // With no size at all, usvg takes the content's: here 5×5.
            (
                r#"<svg xmlns="http://www.w3.org/2000/svg"><rect width="5" height="5"/></svg>"#,
                "the image is 5×5 pixels",
            ),
            (
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="20" height="20"/>"#,
                "at least 32×32",
            ),
            (
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="100000" height="100000"/>"#,
                "longest side accepted",
            ),
        ];
        for (svg, want) in cases {
            let e = render(svg).unwrap_err().to_string();
            assert!(e.contains(want), "{svg}: {e}");
        }
        let e = render_svg(
            b"\xff\xfe<svg/>",
            &SvgLimits::DEFAULT,
            &DecodeLimits::DEFAULT,
        )
        .unwrap_err();
        assert!(e.to_string().contains("not UTF-8"), "{e}");
    }

    #[test]
    fn shapes_far_beyond_the_canvas_are_refused() {
        // Found by the `svg` fuzz target: a filled circle of radius 1e21
        // made the rasterizer index out of bounds.
        for r in ["1e10", "1000000000000000000002"] {
            let svg = format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 120 90"><circle cx="59" cy="45" r="{r}"/></svg>"#
            );
            let e = render(&svg).unwrap_err().to_string();
            assert!(e.contains("the most drawn is 1000000 px"), "{e}");
        }
        // Also inside a pattern, and through a transform.
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><defs>
            <pattern id="p" width="8" height="8" patternUnits="userSpaceOnUse">
            <rect width="1e12" height="2"/></pattern></defs>
            <rect width="64" height="64" fill="url(#p)"/></svg>"#;
        let e = render(svg).unwrap_err().to_string();
        assert!(e.contains("the most drawn is 1000000 px"), "{e}");
        // A tile drawn at 100000² (or scaled up to it) would be a 40 GB
        // canvas: refused before it is drawn.
        for (w, t) in [("100000", ""), ("10", r#" patternTransform="scale(1e7)""#)] {
            let svg = format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><defs>
                <pattern id="p" width="{w}" height="{w}" patternUnits="userSpaceOnUse"{t}>
                <rect width="1" height="1"/></pattern></defs>
                <rect width="64" height="64" fill="url(#p)"/></svg>"#
            );
            let e = render(&svg).unwrap_err().to_string();
            assert!(e.contains("pattern whose tile would be drawn at"), "{e}");
        }
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64">
            <g transform="scale(1e9)"><rect width="1" height="1"/></g></svg>"#;
        assert!(render(svg).is_err());
        // A big but sane background is fine.
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64">
            <rect x="-5000" y="-5000" width="10000" height="10000" fill="white"/></svg>"#;
        assert!(render(svg).is_ok());
    }

    #[test]
    fn filters_are_not_applied_and_use_bombs_are_refused() {
        let blur = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="400" height="400">
               <filter id="f"><feGaussianBlur stdDeviation="100000"/>
               <feMorphology radius="1000"/><feTurbulence numOctaves="1000"/></filter>{}</svg>"#,
            r#"<rect width="10" height="10" filter="url(#f)"/>"#.repeat(50)
        );
        let t = std::time::Instant::now();
        let art = render(&blur).unwrap();
        assert!(t.elapsed().as_secs_f32() < 5.0);
        assert_eq!(ink(&art), 100, "the rect, unblurred");
        assert_eq!(
            art.notes,
            ["1 filter effect not applied: filters are not drawn"]
        );
        // A marker of 1000 dots on each of 2000 vertices: not drawn.
        let dots = r#"<circle r="0.3"/>"#.repeat(1000);
        let path: String = (0..2000)
            .map(|i| format!("L{} {} ", i % 40, i / 40))
            .collect();
        let marked = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="60"><marker id="k">{dots}</marker><path d="M0 0 {path}" stroke="black" marker-mid="url(#k)"/></svg>"#
        );
        let t = std::time::Instant::now();
        let art = render(&marked).unwrap();
        assert!(t.elapsed().as_secs_f32() < 5.0);
        assert_eq!(art.notes, ["1 marker not drawn: markers are not drawn"]);
        // Eleven levels of ten <use> each: 10^11 rectangles.
        let bomb = include_str!("../tests/data/use-bomb.svg");
        let e = render(bomb).unwrap_err().to_string();
        assert!(e.contains("once its references"), "{e}");
        // A mask of 100 circles on each of 100 rectangles: 10 000 nodes to
        // convert from a document of 300.
        let circles = r#"<circle r="5" fill="white"/>"#.repeat(100);
        let rects = r#"<rect width="9" height="9" mask="url(#m)"/>"#.repeat(100);
        let masked = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40"><mask id="m">{circles}</mask>{rects}</svg>"#
        );
        let tight = SvgLimits {
            max_nodes: 5000,
            ..SvgLimits::DEFAULT
        };
        let e = render_svg(masked.as_bytes(), &tight, &DecodeLimits::DEFAULT).unwrap_err();
        assert!(e.to_string().contains("once its references"), "{e}");
        assert!(render(&masked).is_ok());
        // A gradient in a style sheet, used by every element, is shared.
        let stops = r#"<stop offset="0.5"/>"#.repeat(100);
        let graded = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40"><style>rect {{ fill: url(#g) }}</style><linearGradient id="g">{stops}</linearGradient>{}</svg>"#,
            r#"<rect width="9" height="9"/>"#.repeat(100)
        );
        assert!(render_svg(graded.as_bytes(), &tight, &DecodeLimits::DEFAULT).is_ok());
    }

    #[test]
    fn a_panic_inside_usvg_is_an_error() {
        // Found by the never-panics proptest: a mask 1e38 wide, in units of
        // its element's box, overflows inside usvg's mask conversion.
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="24" height="24">
            <g transform="scale(20.1)"><mask id="m" width="1e38" height="1e38">
            <circle r="24.5"/></mask>
            <rect width="90" height="90" mask="url(#m)"/></g></svg>"#;
        let e = render(svg).unwrap_err().to_string();
        assert!(e.contains("the SVG renderer failed converting it"), "{e}");
    }

    #[test]
    fn drawings_that_paint_far_more_than_their_canvas_are_refused() {
        // 2000 translucent full-canvas rectangles: each is a layer.
        let layers = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="1024" height="1024">{}</svg>"#,
            r#"<rect width="1024" height="1024" fill="gray" opacity="0.5"/>"#.repeat(2000)
        );
        let t = std::time::Instant::now();
        let e = render(&layers).unwrap_err().to_string();
        assert!(e.contains("times its canvas"), "{e}");
        assert!(t.elapsed().as_secs_f32() < 2.0);
        // A thousand long diagonal hatch lines cost their length, not their
        // boxes, and a few full fills are fine.
        let hatch: String = (0..1000)
            .map(|i| format!(r#"<path d="M{i} 0L{} 1024" stroke="black"/>"#, i + 1024))
            .collect();
        let fine = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="1024" height="1024"><rect width="1024" height="1024" fill="white"/>{hatch}</svg>"#
        );
        assert!(render(&fine).is_ok());
    }

    #[test]
    fn sniffing_tells_svg_from_photos() {
        assert!(looks_like_svg(b"  \n<?xml version='1.0'?><svg/>"));
        assert!(looks_like_svg(b"\xEF\xBB\xBF<svg/>"));
        assert!(!looks_like_svg(b"\x89PNG\r\n"));
        assert!(!looks_like_svg(b"\xFF\xD8\xFF"));
        assert!(!looks_like_svg(b""));
    }
}
