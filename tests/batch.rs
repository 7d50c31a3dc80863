//! `linemorph batch`: every photo rendered, failures reported without
//! stopping, resumed after a kill with nothing rendered twice, and shards
//! that split the list.

mod common;

use std::path::Path;
use std::process::Command;

use common::{linemorph, sample, scratch};

/// `n` copies of two bundled photos in a fresh folder, and a folder for the
/// outputs.
fn photos(name: &str, n: usize) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = scratch(name);
    let input = dir.join("in");
    std::fs::create_dir_all(&input).unwrap();
    for i in 0..n {
        let src = sample(if i % 2 == 0 {
            "woman_smile.png"
        } else {
            "grace_hopper.jpg"
        });
        let ext = src.extension().unwrap().to_str().unwrap().to_string();
        std::fs::copy(&src, input.join(format!("p{i:02}.{ext}"))).unwrap();
    }
    (input, dir.join("out"))
}

fn report(out: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join(name)).unwrap()).unwrap()
}

#[test]
fn a_folder_is_rendered_and_a_bad_photo_does_not_stop_it() {
    let (input, out) = photos("batch", 4);
    std::fs::write(input.join("notes.png"), "not a photo").unwrap();
    let o = linemorph(&[
        "batch".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--format".as_ref(),
        "svg,png,pdf".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(1), "one photo failed");
    let r = report(&out, "batch.json");
    assert_eq!(
        (r["rendered"].as_u64(), r["failed"].as_u64()),
        (Some(4), Some(1))
    );
    let failed: Vec<_> = r["results"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["status"] == "failed")
        .collect();
    assert!(failed[0]["error"].as_str().unwrap().contains("notes.png"));
    for i in 0..4 {
        for ext in ["svg", "png", "pdf"] {
            let p = out.join(format!("p{i:02}.{ext}"));
            assert!(
                std::fs::metadata(&p).unwrap().len() > 1000,
                "{}",
                p.display()
            );
        }
        image::open(out.join(format!("p{i:02}.png"))).unwrap();
    }
    // Shards split the sorted list: together they are every photo, once.
    let mut seen = Vec::new();
    for shard in ["0/2", "1/2"] {
        let shard_out = out.with_file_name(format!("shard{}", &shard[..1]));
        linemorph(&[
            "batch".as_ref(),
            input.as_os_str(),
            "-o".as_ref(),
            shard_out.as_os_str(),
            "--shard".as_ref(),
            shard.as_ref(),
        ]);
        let r = report(&shard_out, &format!("batch-{}-of-2.json", &shard[..1]));
        for e in r["results"].as_array().unwrap() {
            seen.push(e["input"].as_str().unwrap().to_string());
        }
    }
    seen.sort();
    assert_eq!(seen.len(), 5);
    seen.dedup();
    assert_eq!(seen.len(), 5, "no photo in two shards");
    let o = linemorph(&[
        "batch".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--shard".as_ref(),
        "2/2".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

/// Killed part-way, then run again: every output is complete, and the
/// photos done before the kill are not rendered again.
#[test]
fn a_killed_batch_resumes() {
    let (input, out) = photos("resume", 12);
    let mut child = Command::new(env!("CARGO_BIN_EXE_linemorph"))
        .args([
            "batch".as_ref(),
            input.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--jobs".as_ref(),
            "1".as_ref(),
        ])
        .spawn()
        .unwrap();
    let svgs = || -> Vec<std::path::PathBuf> {
        std::fs::read_dir(&out)
            .map(|d| {
                d.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|e| e == "svg"))
                    .collect()
            })
            .unwrap_or_default()
    };
    let t = std::time::Instant::now();
    while svgs().len() < 3 && t.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = svgs();
    assert!(
        before.len() >= 3 && before.len() < 12,
        "killed part-way: {}",
        before.len()
    );
    let stamps: Vec<_> = before
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().modified().unwrap())
        .collect();
    let o = linemorph(&[
        "batch".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    assert!(o.status.success());
    let r = report(&out, "batch.json");
    assert_eq!(r["skipped"].as_u64().unwrap() as usize, before.len());
    assert_eq!(r["rendered"].as_u64().unwrap() as usize, 12 - before.len());
    for (p, s) in before.iter().zip(&stamps) {
        assert_eq!(
            &std::fs::metadata(p).unwrap().modified().unwrap(),
            s,
            "{} rendered twice",
            p.display()
        );
    }
    for p in svgs() {
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{} is whole",
            p.display()
        );
    }
    assert_eq!(svgs().len(), 12);
}
