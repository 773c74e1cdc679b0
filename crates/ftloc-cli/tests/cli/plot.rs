//! `ftloc locate FILE --plot DIR`: the pictures and the page exist, decode
//! as PNGs of the documented sizes, the page links every picture and there
//! is one contact picture per contact of `--format json`, for CSV and bag
//! input and with the flags that change what is drawn; a bad DIR is exit 2
//! with a clear message; the page renders in headless Chromium (skipped
//! with a message where `/usr/bin/chromium` is missing).

use crate::scenario_support;

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Command as StdCommand;

use ftloc_io::csv_log::{CsvLogReader, CsvOptions};
use scenario_support::{ftloc, simulate};
use serde_json::Value;

const TIMELINE_SIZE: (u32, u32) = (1600, 900);
const CONTACT_SIZE: (u32, u32) = (1200, 980);

/// Width, height and the RGB(A) bytes of a PNG (a palette one expanded).
fn decode_png(path: &Path) -> (u32, u32, Vec<u8>, usize) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{} is not a PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{}: {:?}", path.display(), info.color_type);
    (info.width, info.height, buf, channels)
}

/// Distinct colours (quantised to 4 bits a channel) and the variance of the
/// grey level of an image's pixels.
fn colour_stats(rgb: &[u8], channels: usize) -> (usize, f64) {
    let mut colours = HashSet::new();
    let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
    for px in rgb.chunks_exact(channels) {
        colours.insert((px[0] >> 4, px[1] >> 4, px[2] >> 4));
        let grey = (f64::from(px[0]) + f64::from(px[1]) + f64::from(px[2])) / 3.0;
        sum += grey;
        sum2 += grey * grey;
        n += 1.0;
    }
    let mean = sum / n;
    (colours.len(), sum2 / n - mean * mean)
}

/// `ftloc locate FILE ARGS --plot DIR --format json`: the JSON.
fn locate_plot(file: &Path, dir: &Path, args: &[&str]) -> Value {
    let output = ftloc()
        .arg("locate")
        .arg(file)
        .args(args)
        .arg("--plot")
        .arg(dir)
        .args(["--format", "json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("index.html"), "says where the page is: {stderr}");
    serde_json::from_slice(&output.stdout).unwrap()
}

/// The checks of one `--plot` folder against the JSON of the same run.
fn check_folder(dir: &Path, json: &Value, what: &str) {
    let contacts = json["contacts"].as_array().unwrap().len();
    let (w, h, rgb, channels) = decode_png(&dir.join("timeline.png"));
    assert_eq!((w, h), TIMELINE_SIZE, "{what}");
    let (colours, variance) = colour_stats(&rgb, channels);
    assert!(
        colours >= 8 && variance > 50.0,
        "{what}: timeline is nearly blank ({colours} colours, variance {variance})"
    );
    let mut pictures: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("contact-") && n.ends_with(".png"))
        .collect();
    pictures.sort();
    assert_eq!(pictures.len(), contacts, "{what}: {pictures:?}");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("src=\"timeline.png\""), "{what}");
    assert!(
        !html.contains("<script") && !html.contains("http://") && !html.contains("https://"),
        "{what}: self-contained"
    );
    for k in 1..=contacts {
        let name = format!("contact-{k:02}.png");
        assert!(pictures.contains(&name), "{what}: {name} missing: {pictures:?}");
        assert!(
            html.contains(&format!("src=\"{name}\"")),
            "{what}: the page does not show {name}"
        );
        let (w, h, rgb, channels) = decode_png(&dir.join(&name));
        assert_eq!((w, h), CONTACT_SIZE, "{what}: {name}");
        let (colours, variance) = colour_stats(&rgb, channels);
        assert!(colours >= 8 && variance > 50.0, "{what}: {name} is nearly blank");
    }
    // The table's rows: one per contact, numbered as the table output.
    assert_eq!(
        html.matches("<tr").count(),
        contacts + usize::from(contacts > 0),
        "{what}"
    );
}

#[test]
fn csv_with_every_method_and_filters() {
    let tmp = tempfile::tempdir().unwrap();
    let (sim, _) = simulate(tmp.path(), "press", 2);
    let csv = sim.join("wrench.csv");
    for (k, args) in [
        &[][..],
        &["--method", "paper"][..],
        &["--method", "lsq", "--lowpass", "100", "--no-differences"][..],
    ]
    .iter()
    .enumerate()
    {
        let dir = tmp.path().join(format!("plot-{k}"));
        let json = locate_plot(&csv, &dir, args);
        assert_eq!(json["contacts"].as_array().unwrap().len(), 3, "{args:?}");
        check_folder(&dir, &json, &format!("{args:?}"));
        // Same contacts as without --plot.
        let plain = scenario_support::run_json(&[&["locate"][..], *args].concat(), &csv);
        assert_eq!(
            plain["contacts"], json["contacts"],
            "{args:?}: --plot changed the result"
        );
    }
}

#[test]
fn spikes_motion_payload_and_an_unobservable_contact() {
    let tmp = tempfile::tempdir().unwrap();
    for (scenario, payload) in [("spikes", false), ("parallel", false), ("moving-contacts", true)] {
        let (sim, _) = simulate(tmp.path(), scenario, 1);
        let csv = sim.join("wrench.csv");
        let payload_path = sim.join("payload.json");
        let args: Vec<&str> = if payload {
            vec!["--payload", payload_path.to_str().unwrap()]
        } else {
            Vec::new()
        };
        let dir = tmp.path().join(format!("plot-{scenario}"));
        let json = locate_plot(&csv, &dir, &args);
        assert!(!json["contacts"].as_array().unwrap().is_empty(), "{scenario}");
        check_folder(&dir, &json, scenario);
    }
}

#[test]
fn no_contact_gives_the_timeline_and_the_page() {
    let tmp = tempfile::tempdir().unwrap();
    let (sim, _) = simulate(tmp.path(), "spikes-only", 1);
    let dir = tmp.path().join("plot");
    let json = locate_plot(&sim.join("wrench.csv"), &dir, &[]);
    assert!(json["contacts"].as_array().unwrap().is_empty());
    assert!(json["log"]["spikes"].as_u64().unwrap() > 0);
    check_folder(&dir, &json, "spikes-only");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(!html.contains("<table"), "no table without contacts");
}

#[test]
fn bag_input_and_stale_pictures_removed() {
    let tmp = tempfile::tempdir().unwrap();
    let (sim, _) = simulate(tmp.path(), "press", 3);
    let samples: Vec<_> = CsvLogReader::open(sim.join("wrench.csv"), &CsvOptions::default())
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let bag = tmp.path().join("press.mcap");
    ftloc_io::bag::write_contacts_mcap(&bag, &samples, &[], "ft_sensor").unwrap();
    let dir = tmp.path().join("plot");
    std::fs::create_dir(&dir).unwrap();
    // Left by an earlier run with more contacts.
    std::fs::write(dir.join("contact-09.png"), b"old").unwrap();
    std::fs::write(dir.join("notes.txt"), b"mine").unwrap();
    let json = locate_plot(&bag, &dir, &[]);
    assert_eq!(json["frame"], "ft_sensor");
    check_folder(&dir, &json, "bag");
    assert!(dir.join("notes.txt").exists(), "other files stay");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("ft_sensor"), "the frame is named");
}

#[test]
fn a_bad_folder_is_exit_2_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let (sim, _) = simulate(tmp.path(), "press", 1);
    let csv = sim.join("wrench.csv");
    let file = tmp.path().join("in-the-way");
    std::fs::write(&file, b"x").unwrap();
    let mut cases: Vec<(PathBuf, &str)> = vec![(file.clone(), "not a folder"), (file.join("sub"), "cannot create")];
    // An unwritable folder (not for root, who writes anyway).
    let locked = tmp.path().join("locked");
    std::fs::create_dir(&locked).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
        if std::fs::write(locked.join("probe"), b"").is_err() {
            cases.push((locked.clone(), "cannot write"));
        } else {
            eprintln!("running as a user who can write anywhere (root): the unwritable-folder case is skipped");
        }
    }
    for (dir, needle) in cases {
        let out = ftloc()
            .arg("locate")
            .arg(&csv)
            .arg("--plot")
            .arg(&dir)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{}: {stderr}", dir.display());
        assert!(stderr.contains("--plot") && stderr.contains(needle), "{stderr}");
        assert!(
            stderr.contains(&dir.display().to_string()),
            "names the folder: {stderr}"
        );
        assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
        assert!(out.stdout.is_empty(), "nothing located before the check");
    }
}

#[test]
fn the_page_renders_in_headless_chromium() {
    let chromium = Path::new("/usr/bin/chromium");
    if !chromium.exists() {
        eprintln!(
            "skipped: /usr/bin/chromium is missing (install Debian's package: apt-get install -y --no-install-recommends chromium)"
        );
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let (sim, _) = simulate(tmp.path(), "press", 1);
    let dir = tmp.path().join("plot");
    let json = locate_plot(&sim.join("wrench.csv"), &dir, &[]);
    check_folder(&dir, &json, "chromium");
    let index = dir.join("index.html").canonicalize().unwrap();
    let shot = tmp.path().join("screenshot.png");
    let profile = tmp.path().join("chromium-profile");
    let out = StdCommand::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1400,2000")
        .arg(format!("file://{}", index.display()))
        .output()
        .unwrap();
    assert!(
        shot.exists(),
        "chromium wrote no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (w, h, rgb, channels) = decode_png(&shot);
    assert_eq!((w, h), (1400, 2000));
    let (colours, variance) = colour_stats(&rgb, channels);
    // A blank page is one colour; the table and the timeline give many.
    assert!(colours >= 20, "{colours} colours");
    assert!(variance > 100.0, "grey variance {variance}");
}

/// Rows (pixels) of a contact picture: the header, the wrench panels, the
/// three planes, the residuals (report/plot_contact.rs, `ROWS_PX`).
const HEADER_ROWS: std::ops::Range<u32> = 0..84;
const WRENCH_ROWS: std::ops::Range<u32> = 84..334;
const PLANE_ROWS: std::ops::Range<u32> = 334..734;
/// The grey of the tool mesh's outline.
const MESH_GREY: [u8; 3] = [110, 110, 110];

/// Pixels of `rows` where two RGB pictures differ, and those of colour
/// `colour` in each.
fn compare_rows(a: &[u8], b: &[u8], rows: std::ops::Range<u32>, colour: [u8; 3]) -> (usize, usize, usize) {
    let row_bytes = 3 * CONTACT_SIZE.0 as usize;
    let span = rows.start as usize * row_bytes..rows.end as usize * row_bytes;
    let (a, b) = (&a[span.clone()], &b[span]);
    let differ = a.chunks_exact(3).zip(b.chunks_exact(3)).filter(|(p, q)| p != q).count();
    let count = |x: &[u8]| x.chunks_exact(3).filter(|p| **p == colour).count();
    (differ, count(a), count(b))
}

#[test]
fn the_tool_mesh_outline_is_drawn_in_the_planes_only() {
    let tmp = tempfile::tempdir().unwrap();
    let (sim, _) = simulate(tmp.path(), "mesh-straight", 1);
    let csv = sim.join("wrench.csv");
    let mesh = sim.join("tool.stl");
    let (plain_dir, mesh_dir) = (tmp.path().join("plain"), tmp.path().join("mesh"));
    let plain = locate_plot(&csv, &plain_dir, &[]);
    let with_mesh = locate_plot(&csv, &mesh_dir, &["--tool-mesh", mesh.to_str().unwrap()]);
    check_folder(&mesh_dir, &with_mesh, "mesh");
    let n = with_mesh["contacts"].as_array().unwrap().len();
    assert_eq!(n, plain["contacts"].as_array().unwrap().len());
    assert!(n > 0);
    for k in 1..=n {
        let name = format!("contact-{k:02}.png");
        let (_, _, a, ca) = decode_png(&plain_dir.join(&name));
        let (_, _, b, cb) = decode_png(&mesh_dir.join(&name));
        assert_eq!((ca, cb), (3, 3), "{name}: RGB after expansion");
        // The wrench over time and the residuals do not depend on the mesh
        // (but for a few single pixels: the rarest colours of a picture
        // take the nearest of its 256 most frequent, which depend on the
        // whole picture).
        let residual_rows = PLANE_ROWS.end..CONTACT_SIZE.1;
        for (rows, what) in [(WRENCH_ROWS, "wrench panels"), (residual_rows, "residual panel")] {
            let (differ, grey_plain, grey_mesh) = compare_rows(&a, &b, rows, MESH_GREY);
            assert!(differ < 100, "{name}: {what}: {differ} pixels differ");
            assert!(grey_plain + grey_mesh < 10, "{name}: {what}: no outline");
        }
        // The caption has the point on the mesh.
        assert!(compare_rows(&a, &b, HEADER_ROWS, MESH_GREY).0 > 0, "{name}: caption");
        // The planes: the outline (the box's faces next to the point: the
        // simulated presses are on its faces) in its grey, absent without
        // a mesh.
        let (differ, grey_plain, grey_mesh) = compare_rows(&a, &b, PLANE_ROWS, MESH_GREY);
        assert!(grey_plain < 10, "{name}: {grey_plain} grey pixels without a mesh");
        assert!(grey_mesh > 200, "{name}: {grey_mesh} outline pixels");
        assert!(differ >= grey_mesh, "{name}");
    }
}
