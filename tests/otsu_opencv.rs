//! The two-tone threshold equals OpenCV's on the bundled samples.
//!
//! Expected values: `shared/samples/MANIFEST.md` of the project's sample
//! set, "Reference values from OpenCV 5.1": luma =
//! `cv2.cvtColor(cv2.imread(f), cv2.COLOR_BGR2GRAY)`, threshold =
//! `cv2.threshold(luma, 0, 255, THRESH_BINARY + THRESH_OTSU)` over the
//! whole image, ink = luma <= threshold. They are copied into
//! `samples/README.md`.

use linemorph::photo::{decode, DecodeLimits};
use linemorph::raster::luma::luma;
use linemorph::raster::otsu::{histogram, otsu_threshold, two_tone};

const OPENCV: [(&str, u8, f64); 6] = [
    ("astronaut.png", 100, 0.3918),
    ("freckles.jpg", 163, 0.3417),
    ("grace_hopper.jpg", 85, 0.5644),
    ("woman_crying.png", 90, 0.7745),
    ("woman_sad.png", 90, 0.7648),
    ("woman_smile.png", 95, 0.7446),
];

#[test]
fn whole_image_otsu_matches_opencv() {
    for (name, threshold, ink_fraction) in OPENCV {
        let path = format!("{}/samples/{name}", env!("CARGO_MANIFEST_DIR"));
        let rgb = decode(&std::fs::read(&path).unwrap(), DecodeLimits::default()).unwrap();
        let y = luma(&rgb);
        let t = otsu_threshold(&histogram(&y, None));
        assert_eq!(t, threshold, "{name}: Otsu threshold");
        let tt = two_tone(&y, t);
        let frac = tt.count_ink() as f64 / (tt.width() * tt.height()) as f64;
        assert!(
            (frac - ink_fraction).abs() < 0.0005,
            "{name}: ink fraction {frac:.4} vs {ink_fraction}"
        );
    }
}
