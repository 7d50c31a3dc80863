//! The regions file: the face box and the five windows as JSON, written by
//! `linemorph regions` and read back by `--regions`, so a user can correct
//! an automatic layout by hand.

use serde::{Deserialize, Serialize};

use super::{Layout, Rect, Window, WindowName};
use crate::Error;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RegionsFile {
    width: u32,
    height: u32,
    face: Rect,
    windows: Vec<NamedRect>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NamedRect {
    name: WindowName,
    x: u32,
    y: u32,
    w: u32,
    h: u32,
}

/// Serialises a layout as the regions JSON:
/// `{"width":W,"height":H,"face":{..},"windows":[{"name":"LE",..},..]}`.
pub fn regions_json(layout: &Layout) -> String {
    let file = RegionsFile {
        width: layout.width,
        height: layout.height,
        face: layout.face,
        windows: layout
            .windows
            .iter()
            .map(|w| NamedRect {
                name: w.name,
                x: w.rect.x,
                y: w.rect.y,
                w: w.rect.w,
                h: w.rect.h,
            })
            .collect(),
    };
    serde_json::to_string_pretty(&file).expect("plain data serialises")
}

/// Parses and validates a regions JSON for a `width × height` photo: the
/// sizes must match, all five windows must be there once each, non-empty
/// and inside the photo.
pub fn parse_regions(text: &str, width: u32, height: u32) -> Result<Layout, Error> {
    let bad = |msg: String| Error::Regions(msg);
    let file: RegionsFile = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    if (file.width, file.height) != (width, height) {
        return Err(bad(format!(
            "the regions are for a {}×{} photo, but this photo is {width}×{height}",
            file.width, file.height
        )));
    }
    if !file.face.fits_in(width, height) {
        return Err(bad(format!(
            "the face box {:?} is empty or outside the {width}×{height} photo",
            file.face
        )));
    }
    let mut windows = Vec::with_capacity(5);
    for name in WindowName::ALL {
        let found: Vec<&NamedRect> = file.windows.iter().filter(|w| w.name == name).collect();
        let [w] = found.as_slice() else {
            return Err(bad(format!(
                "window {} appears {} times; each of LE RE LC RC FH must appear once",
                name.as_str(),
                found.len()
            )));
        };
        let rect = Rect {
            x: w.x,
            y: w.y,
            w: w.w,
            h: w.h,
        };
        if !rect.fits_in(width, height) {
            return Err(bad(format!(
                "window {} (x {}, y {}, w {}, h {}) is empty or outside the {width}×{height} photo",
                name.as_str(),
                w.x,
                w.y,
                w.w,
                w.h
            )));
        }
        windows.push(Window { name, rect });
    }
    Ok(Layout {
        width,
        height,
        face: file.face,
        windows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::layout_from_face;

    #[test]
    fn round_trip() {
        let l = layout_from_face(
            Rect {
                x: 10,
                y: 20,
                w: 50,
                h: 60,
            },
            100,
            100,
        );
        let back = parse_regions(&regions_json(&l), 100, 100).unwrap();
        assert_eq!(back, l);
    }

    #[test]
    fn rejects_bad_files() {
        let l = layout_from_face(
            Rect {
                x: 10,
                y: 20,
                w: 50,
                h: 60,
            },
            100,
            100,
        );
        let json = regions_json(&l);
        assert!(parse_regions(&json, 90, 100).is_err());
        assert!(parse_regions("{", 100, 100).is_err());
        let zero = json.replacen("\"w\": 50", "\"w\": 0", 1);
        assert!(parse_regions(&zero, 100, 100).is_err());
        let dup = json.replacen("\"RE\"", "\"LE\"", 1);
        let e = parse_regions(&dup, 100, 100).unwrap_err().to_string();
        assert!(e.contains("LE appears 2 times"), "{e}");
    }
}
