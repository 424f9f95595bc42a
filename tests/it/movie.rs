//! `granclust movie` and `granclust snapshot`: the MP4 holds every chosen frame at the asked
//! rate (ffprobe), a decoded frame is the snapshot of the same frame, the GIF fallback works
//! without ffmpeg, PNG frames are the `snapshot` pictures byte for byte, bad input is one line.

use crate::common::{bin, tmp_dir};
use granclust::io::snapshot::SnapshotReader;
use std::path::Path;
use std::process::Command;

/// A short run with 13 frames: N = 150 in R = 25 d, so the gas moves visibly between frames.
fn short_run(dir: &Path) {
    let o = bin()
        .args(["run", "--no-analyze", "--set", "particles.n=150", "--set", "container.radius=25"])
        .args(["--set", "run.warmup=5", "--set", "run.production=60", "--set", "run.snapshot_interval=5", "--out"])
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Whether ffmpeg and ffprobe are on PATH; without them the MP4 test skips (and fails under
/// scripts/test.sh, which installs them and sets GRANCLUST_REQUIRE_FFMPEG).
fn have_ffmpeg() -> bool {
    let ok = |p: &str| Command::new(p).arg("-version").output().is_ok_and(|o| o.status.success());
    if ok("ffmpeg") && ok("ffprobe") {
        return true;
    }
    assert!(std::env::var_os("GRANCLUST_REQUIRE_FFMPEG").is_none(), "ffmpeg or ffprobe not found");
    eprintln!("skipped: ffmpeg not found");
    false
}

fn run_ok(c: &mut Command) -> String {
    let o = c.output().unwrap();
    assert!(o.status.success(), "{:?}: {}", c, String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// An RGB8 PNG's pixels and size.
fn png_rgb(path: &Path) -> (Vec<u8>, (u32, u32)) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    let size = img.dimensions();
    (img.into_raw(), size)
}

/// Mean absolute difference per channel of two equal-sized RGB8 images.
fn mad(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (*x as f64 - *y as f64).abs()).sum::<f64>() / a.len() as f64
}

#[test]
fn an_mp4_holds_every_frame_and_a_decoded_frame_is_the_snapshot() {
    if !have_ffmpeg() {
        return;
    }
    let root = tmp_dir("movie-mp4");
    let run = root.join("run");
    short_run(&run);
    let frames = SnapshotReader::open(&run.join("snapshots.bin")).unwrap().frames();
    assert_eq!(frames, 13);
    let m = root.join("m.mp4");
    let note = run_ok(bin().arg("movie").arg(&run).args(["--fps", "10", "--size", "400", "--out"]).arg(&m));
    assert!(note.contains("13 frames, 1.30 s"), "{note}");
    // ffprobe counts the decoded frames and reads the rate and duration.
    let o = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0", "-of", "default=nw=1"])
        .args(["-show_entries", "stream=nb_read_frames,r_frame_rate,duration,width,height"])
        .arg(&m)
        .output()
        .unwrap();
    let probe = String::from_utf8_lossy(&o.stdout).into_owned();
    let field =
        |k: &str| probe.lines().find_map(|l| l.strip_prefix(&format!("{k}="))).unwrap_or_else(|| panic!("{probe}"));
    assert_eq!(field("nb_read_frames"), "13", "{probe}");
    assert_eq!(field("r_frame_rate"), "10/1", "{probe}");
    assert!((field("duration").parse::<f64>().unwrap() - 1.3).abs() < 1e-6, "{probe}");

    // Frame 7 decoded from the movie against `snapshot --frame 7` (the same drawing, before
    // H.264) and against frame 0 (another time). At CRF 18 the encoding error on these flat
    // colours is about 1 level per channel (measured 1.07 with ffmpeg 5.1); other frames differ by the gas
    // disks that moved, several times more.
    let (w, h) = (field("width").parse::<u32>().unwrap(), field("height").parse::<u32>().unwrap());
    let o = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(&m)
        .args(["-vf", "select=eq(n\\,7)", "-fps_mode", "passthrough", "-frames:v", "1"])
        .args(["-f", "rawvideo", "-pix_fmt", "rgb24", "pipe:1"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let decoded = o.stdout;
    let snap = |k: usize| {
        let p = root.join(format!("s{k}.png"));
        run_ok(bin().arg("snapshot").arg(&run).args(["--frame", &k.to_string(), "--size", "400", "--out"]).arg(&p));
        png_rgb(&p)
    };
    let (s7, size7) = snap(7);
    let (s0, _) = snap(0);
    assert_eq!(size7, (w, h), "the movie's frames are the snapshot's pixels, not resized");
    let (same, other) = (mad(&decoded, &s7), mad(&decoded, &s0));
    eprintln!("decoded frame 7: {same:.3} levels from its snapshot, {other:.3} from frame 0's");
    assert!(same < 1.5, "decoded frame 7 differs from its snapshot by {same} levels");
    assert!(other > 3.0 * same, "frame 7 is as close to frame 0 ({other}) as to itself ({same})");

    // Same frames, same binary ⇒ the same bytes (bit-exact muxing, deterministic x264).
    let m2 = root.join("m2.mp4");
    run_ok(bin().arg("movie").arg(&run).args(["--fps", "10", "--size", "400", "--out"]).arg(&m2));
    assert!(std::fs::read(&m).unwrap() == std::fs::read(&m2).unwrap(), "two movies of the same frames differ");
}

#[test]
fn without_ffmpeg_a_gif_and_png_frames_are_the_snapshots() {
    let root = tmp_dir("movie-gif");
    let run = root.join("run");
    short_run(&run);
    // No ffmpeg: the default movie is a GIF, and the note says why.
    let note = run_ok(
        bin()
            .env("GRANCLUST_FFMPEG", "/nonexistent/ffmpeg")
            .arg("movie")
            .arg(&run)
            .args(["--fps", "10", "--size", "300", "--frames", "2:9:3"]),
    );
    assert!(note.contains("ffmpeg not found; writing a GIF"), "{note}");
    let gif_path = run.join("movie.gif");
    assert!(!run.join("movie.mp4").exists());
    // PNG frames of the same selection.
    let pngs = root.join("frames");
    run_ok(bin().arg("movie").arg(&run).args(["--size", "300", "--frames", "2:9:3", "--frames-dir"]).arg(&pngs));
    let mut names: Vec<String> = std::fs::read_dir(&pngs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    names.sort();
    assert_eq!(names, ["frame_00002.png", "frame_00005.png", "frame_00008.png"]);
    // Each PNG frame is `snapshot --frame K` byte for byte, and --time picks the nearest frame.
    let times: Vec<f64> = {
        let mut r = SnapshotReader::open(&run.join("snapshots.bin")).unwrap();
        (0..r.frames()).map(|k| r.time(k).unwrap()).collect()
    };
    for (k, pick) in [(2, vec!["--frame", "2"]), (5, vec!["--time", &format!("{}", times[5] + 1.9)])] {
        let p = root.join(format!("snap{k}.png"));
        run_ok(bin().arg("snapshot").arg(&run).args(&pick).args(["--size", "300", "--out"]).arg(&p));
        let a = std::fs::read(&p).unwrap();
        let b = std::fs::read(pngs.join(format!("frame_{k:05}.png"))).unwrap();
        assert!(a == b, "frame {k}: the PNG frame is not its snapshot");
    }
    // The GIF: three frames of the PNGs' size, 10 cs apart, each pixel the PNG's colour
    // rounded to the 6-level cube (within half a level step, 25.5, per channel).
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&gif_path).unwrap()).unwrap();
    let mut count = 0;
    while let Some(f) = dec.read_next_frame().unwrap() {
        let (png, (w, h)) = png_rgb(&pngs.join(&names[count]));
        assert_eq!((f.width as u32, f.height as u32), (w, h));
        assert_eq!(f.delay, 10);
        let worst = f
            .buffer
            .chunks_exact(4)
            .zip(png.chunks_exact(3))
            .map(|(g, p)| (0..3).map(|c| (g[c] as i32 - p[c] as i32).abs()).max().unwrap());
        assert!(worst.max().unwrap() <= 26, "GIF frame {count}");
        count += 1;
    }
    assert_eq!(count, 3);
    // The SVG of a frame draws every disk.
    let svg = root.join("f.svg");
    run_ok(bin().arg("snapshot").arg(&run).args(["--frame", "4", "--out"]).arg(&svg));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(text.matches("<circle").count(), 150 + 2, "150 disks and the wall's two circles");
}

#[test]
fn bad_movie_input_is_one_line_and_writes_nothing() {
    let root = tmp_dir("movie-bad");
    let run = root.join("run");
    short_run(&run);
    let before: Vec<_> = std::fs::read_dir(&run).unwrap().map(|e| e.unwrap().file_name()).collect();
    for (args, want) in [
        (vec!["movie", "--fps", "0"], "--fps = 0: allowed: above 0, at most 120"),
        (vec!["movie", "--size", "50"], "--size = 50: allowed: 100 to 2400 pixels"),
        (vec!["movie", "--out", "m.avi"], "--out = m.avi: allowed: a file name ending in .mp4 or .gif"),
        (vec!["movie", "--frames", "40:"], "--frames 40::1 selects no frame: the file holds 13 (0 to 12)"),
        (vec!["snapshot", "--frame", "13"], "--frame = 13: allowed: 0 to 12 (the file holds 13)"),
        (vec!["snapshot", "--time", "-100"], "--time = -100: allowed: 5 to 65 (the times of the stored frames)"),
        (
            vec!["snapshot", "--frame", "1", "--out", "x.jpg"],
            "--out = x.jpg: allowed: a file name ending in .png or .svg",
        ),
    ] {
        let o = bin().arg(args[0]).arg(&run).args(&args[1..]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    let after: Vec<_> = std::fs::read_dir(&run).unwrap().map(|e| e.unwrap().file_name()).collect();
    let new: Vec<_> =
        after.iter().filter(|n| !before.contains(n) && !n.to_string_lossy().starts_with(".granclust")).collect();
    assert!(new.is_empty(), "refused commands wrote {new:?}");
    let o = bin().arg("movie").arg(&root).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("no snapshots.bin"));
}
