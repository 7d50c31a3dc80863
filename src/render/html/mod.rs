//! Self-contained HTML pages around our SVG: a portrait viewer with pan,
//! zoom and zoom-dependent level of detail, and an animation player. The
//! SVG is inline and the scripts are embedded: a page opened from a
//! `file://` URL needs no network and no other file.

use super::smil::RepeatMode;
use crate::face::WindowName;

const STYLE: &str = "body{margin:0;font:14px system-ui,sans-serif;background:#ddd}\
#bar{display:flex;flex-wrap:wrap;gap:.6em;align-items:center;padding:.5em;background:#f4f4f4;border-bottom:1px solid #bbb}\
#view{display:flex;justify-content:center;padding:1em}\
#view svg{max-width:100%;height:auto;max-height:85vh;background:#fff;box-shadow:0 0 6px #888;touch-action:none;cursor:grab}\
#status,#time{color:#444}\
#view svg path[stroke]{vector-effect:non-scaling-stroke}";

/// Escapes text for an HTML text node or a double-quoted attribute.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Adds attributes to the root `<svg ...>` start tag.
fn with_root_attrs(svg: &str, attrs: &str) -> String {
    match svg.find("<svg") {
        Some(i) => format!("{}<svg {}{}", &svg[..i], attrs, &svg[i + 4..]),
        None => svg.to_string(),
    }
}

fn page(title: &str, bar: &str, svg: &str, script: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
<meta name=\"viewport\" content=\"width=device-width,initial-scale=1\">\
<title>{}</title><style>{STYLE}</style></head><body>\n<div id=\"bar\">{bar}</div>\n\
<div id=\"view\">{svg}</div>\n<script>{script}</script>\n</body></html>\n",
        escape(title)
    )
}

/// The portrait viewer page. `svg` must hold every stroke (no level of
/// detail applied) with `data-window` and `data-length`; `thresholds` are
/// the minimum lengths at zoom 1, per window in [`WindowName::ALL`] order.
/// Cost: linear in the SVG.
pub fn viewer_html(title: &str, svg: &str, thresholds: [f32; 5]) -> String {
    let attrs: String = WindowName::ALL
        .iter()
        .zip(thresholds)
        .map(|(w, t)| format!("data-lod-{}=\"{:.2}\" ", w.as_str().to_ascii_lowercase(), t))
        .collect();
    let toggles: String = WindowName::ALL
        .iter()
        .map(|w| {
            format!(
                "<label><input type=\"checkbox\" id=\"win-{0}\" checked>{0}</label>",
                w.as_str()
            )
        })
        .collect();
    let bar = format!(
        "<button id=\"zout\" title=\"zoom out\">−</button><button id=\"zin\" title=\"zoom in\">+</button>\
<button id=\"reset\">reset</button>\
<label>detail threshold <input type=\"range\" id=\"threshold\" min=\"0\" max=\"3\" step=\"0.05\" value=\"1\"></label><span id=\"tval\">×1.00</span>\
{toggles}<button id=\"download\">download view as SVG</button><span id=\"status\"></span>"
    );
    page(
        title,
        &bar,
        &with_root_attrs(svg, attrs.trim_end()),
        include_str!("viewer.js"),
    )
}

/// The animation player page around an animated SVG whose animations run
/// A → B → A over two legs of `leg_seconds` each (ping-pong).
/// `marks` are the keyframes' positions on the timeline, `0..=1`.
pub fn player_html(
    title: &str,
    animated_svg: &str,
    leg_seconds: f32,
    repeat: RepeatMode,
    marks: &[f32],
) -> String {
    let repeat = repeat.name();
    let options: String = ["once", "loop", "pingpong"]
        .iter()
        .map(|m| {
            let sel = if *m == repeat { " selected" } else { "" };
            format!("<option{sel}>{m}</option>")
        })
        .collect();
    // The keyframes as tick marks on the timeline.
    let datalist: String = format!(
        "<datalist id=\"keys\">{}</datalist>",
        marks
            .iter()
            .map(|m| format!("<option value=\"{:.4}\"></option>", m.clamp(0.0, 1.0)))
            .collect::<String>()
    );
    let bar = format!(
        "<button id=\"play\">pause</button>\
<input type=\"range\" id=\"scrub\" min=\"0\" max=\"1\" step=\"0.001\" value=\"0\" aria-label=\"position\" list=\"keys\">{datalist}\
<label>speed <input type=\"range\" id=\"speed\" min=\"0.1\" max=\"4\" step=\"0.05\" value=\"1\"></label><span id=\"sval\">×1.00</span>\
<label>repeat <select id=\"repeat\">{options}</select></label><span id=\"time\"></span>"
    );
    let svg = with_root_attrs(animated_svg, &format!("data-leg=\"{leg_seconds:.3}\""));
    page(title, &bar, &svg, include_str!("player.js"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pages_are_self_contained() {
        let svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 10 10\"><path data-window=\"LE\" data-length=\"3\" d=\"M0 0L1 1\"/></svg>";
        let html = viewer_html("a <portrait>", svg, [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!(html.contains("data-lod-le=\"1.00\"") && html.contains("data-lod-fh=\"5.00\""));
        assert!(html.contains("a &lt;portrait&gt;"));
        assert!(
            !html.contains("http://") || html.matches("http://").count() == 1,
            "only the SVG namespace"
        );
        assert!(!html.contains("src=") && !html.contains("href=\"http"));
        let player = player_html("m", svg, 2.0, RepeatMode::Loop, &[0.0, 0.5, 1.0]);
        assert!(
            player.contains("data-leg=\"2.000\"")
                && player.contains("<option selected>loop</option>")
                && player.contains("<option value=\"0.5000\"></option>")
        );
    }
}
