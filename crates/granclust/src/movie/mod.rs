//! Movies and single frames of a run's `snapshots.bin`: each chosen frame drawn by
//! [`FramePicture`] (disks to scale, the wall, the centre of mass with an optional trail, the
//! time), then piped to ffmpeg as MP4, encoded as GIF, or written as PNGs ([`encode`]).
//!
//! Frames are read one at a time ([`SnapshotReader`]), so a movie of any length needs the
//! memory of a frame and its image. The centre of mass is the mean position (equal masses);
//! a periodic box has none and shows no cross.

pub mod encode;

use crate::error::Result;
use crate::io::export::FrameRange;
use crate::io::snapshot::{Header, SnapshotReader};
use crate::plot::{Container, FramePicture};
use std::path::Path;
use std::time::Instant;

pub use encode::{Target, ffmpeg_available};

/// How frames look.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// About how many pixels wide the container is (100 to 2400).
    pub size_px: u32,
    /// Draw the centre of mass's path over this many movie frames before each frame
    /// (`None`: no trail). The path goes through every stored frame in that span.
    pub trail_frames: Option<usize>,
}

impl Look {
    /// Checks `--size` and `--trail-frames`.
    pub fn validated(self) -> Result<Look> {
        if !(100..=2400).contains(&self.size_px) {
            crate::fail!("{} = {}: allowed: 100 to 2400 pixels", crate::error::opt("size"), self.size_px);
        }
        if self.trail_frames == Some(0) {
            crate::fail!("{} = 0: allowed: 1 or more", crate::error::opt("trail_frames"));
        }
        Ok(self)
    }
}

/// Which frame `granclust snapshot` draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pick {
    /// Frame K (0-based, in file order).
    Frame(usize),
    /// The frame nearest this simulated time.
    Time(f64),
}

/// A snapshot file's frames, with the centre of mass of each frame read once.
struct Source {
    reader: SnapshotReader,
    coms: Vec<Option<[f64; 2]>>,
}

impl Source {
    fn open(path: &Path) -> Result<Source> {
        let reader = SnapshotReader::open(path)?;
        let coms = vec![None; reader.frames()];
        Ok(Source { reader, coms })
    }

    fn header(&self) -> Header {
        self.reader.header
    }

    fn com(&mut self, k: usize) -> Result<[f64; 2]> {
        if let Some(c) = self.coms[k] {
            return Ok(c);
        }
        let c = mean(&self.reader.frame(k)?.x);
        self.coms[k] = Some(c);
        Ok(c)
    }

    /// Frame `k` drawn, handed to `use_picture`; the trail spans `span` stored frames.
    fn with_picture<T>(
        &mut self,
        k: usize,
        look: &Look,
        span: usize,
        use_picture: impl FnOnce(&FramePicture) -> Result<T>,
    ) -> Result<T> {
        let h = self.header();
        let frame = self.reader.frame(k)?;
        let (container, com) = if h.periodic {
            (Container::Square(h.size), None)
        } else {
            (Container::Circle(h.size), Some(mean(&frame.x)))
        };
        self.coms[k] = com;
        let trail = match (com, look.trail_frames) {
            (Some(_), Some(_)) => (k.saturating_sub(span)..k).map(|j| self.com(j)).collect::<Result<Vec<_>>>()?,
            _ => Vec::new(),
        };
        let pic = FramePicture {
            x: &frame.x,
            container,
            diameter: h.diameter,
            time: frame.time,
            com,
            trail: &trail,
            target_px: look.size_px,
        };
        use_picture(&pic)
    }
}

/// The mean of points (the centre of mass of equal disks).
fn mean(x: &[[f64; 2]]) -> [f64; 2] {
    let n = x.len().max(1) as f64;
    let s = x.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

/// Checks `--fps`.
pub fn check_fps(fps: f64) -> Result<()> {
    if !(fps > 0.0 && fps <= 120.0) {
        crate::fail!("{} = {fps}: allowed: above 0, at most 120", crate::error::opt("fps"));
    }
    Ok(())
}

/// Checks that `out` names a picture: `.png` or `.svg`.
pub fn check_picture_name(out: &Path) -> Result<()> {
    match out.extension().and_then(|e| e.to_str()) {
        Some("png" | "svg") => Ok(()),
        _ => crate::fail!(
            "{} = {}: allowed: a file name ending in .png or .svg",
            crate::error::opt("out"),
            out.display()
        ),
    }
}

/// What [`make`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Made {
    /// Frames written.
    pub frames: usize,
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// Seconds the movie lasts (frames over the frame rate; a GIF's rate is rounded to its
    /// 10 ms delay steps).
    pub duration_s: f64,
    /// Wall seconds spent drawing frames (the rest went to reading, encoding and writing).
    pub draw_seconds: f64,
    /// Wall seconds in all.
    pub total_seconds: f64,
    /// Whether the disks are drawn at their true size.
    pub to_scale: bool,
    /// The snapshot file ended inside a frame (that frame is left out).
    pub source_truncated: bool,
}

/// Renders the `range` of `snapshots` into `target` at `fps` frames per second;
/// `progress` gets (frames done, frames chosen).
pub fn make(
    snapshots: &Path,
    target: &Target,
    range: FrameRange,
    fps: f64,
    look: &Look,
    mut progress: impl FnMut(usize, usize),
) -> Result<Made> {
    let start = Instant::now();
    check_fps(fps)?;
    let look = look.validated()?;
    let mut src = Source::open(snapshots)?;
    let ix = range.indices(src.reader.frames())?;
    let span = look.trail_frames.map_or(0, |t| t * range.step);
    let (size, to_scale) = src.with_picture(ix[0], &look, 0, |p| Ok((p.size(), p.to_scale())))?;
    let mut sink = encode::Sink::open(target, size, fps)?;
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    let mut draw_seconds = 0.0;
    for (done, &k) in ix.iter().enumerate() {
        if crate::interrupt::requested() {
            sink.abandon();
            crate::fail!("interrupted after {done} of {} frames; nothing was written", ix.len());
        }
        let t = Instant::now();
        src.with_picture(k, &look, span, |p| {
            crate::plot::render_rgb(&mut rgb, size, p).map_err(|e| crate::err!("frame {k}: {e}"))
        })?;
        draw_seconds += t.elapsed().as_secs_f64();
        if let Err(e) = sink.push(k, &rgb) {
            sink.abandon();
            return Err(e);
        }
        progress(done + 1, ix.len());
    }
    let duration_s = sink.finish(ix.len())?;
    Ok(Made {
        frames: ix.len(),
        size,
        duration_s,
        draw_seconds,
        total_seconds: start.elapsed().as_secs_f64(),
        to_scale,
        source_truncated: src.reader.truncated,
    })
}

/// The frame `pick` names: K itself (checked), or the frame nearest time T, which must lie
/// within half a frame interval of the stored times.
pub fn pick(snapshots: &Path, pick: Pick) -> Result<usize> {
    let mut r = SnapshotReader::open(snapshots)?;
    let frames = r.frames();
    if frames == 0 {
        return Err(crate::damaged!("{}: holds no complete frame", snapshots.display()));
    }
    match pick {
        Pick::Frame(k) if k < frames => Ok(k),
        Pick::Frame(k) => {
            crate::fail!("{} = {k}: allowed: 0 to {} (the file holds {frames})", crate::error::opt("frame"), frames - 1)
        }
        Pick::Time(t) => {
            let times = (0..frames).map(|k| r.time(k)).collect::<Result<Vec<f64>, _>>()?;
            let (first, last) = (times[0], times[frames - 1]);
            let half_step = if frames > 1 { 0.5 * (last - first) / (frames - 1) as f64 } else { 0.0 };
            if !t.is_finite() || t < first - half_step || t > last + half_step {
                crate::fail!(
                    "{} = {t}: allowed: {first} to {last} (the times of the stored frames)",
                    crate::error::opt("time")
                );
            }
            let k = (0..frames).min_by(|&a, &b| (times[a] - t).abs().total_cmp(&(times[b] - t).abs()));
            Ok(k.expect("at least one frame"))
        }
    }
}

/// Draws frame `k` of `snapshots` as the PNG or SVG `out` (by its extension), exactly as the
/// movie draws it; returns the frame's time.
pub fn snapshot(snapshots: &Path, k: usize, look: &Look, out: &Path) -> Result<f64> {
    let look = look.validated()?;
    check_picture_name(out)?;
    let mut src = Source::open(snapshots)?;
    if k >= src.reader.frames() {
        crate::fail!("{} = {k}: allowed: 0 to {}", crate::error::opt("frame"), src.reader.frames().saturating_sub(1));
    }
    src.with_picture(k, &look, look.trail_frames.unwrap_or(0), |p| {
        crate::plot::one(out, p.size(), p).map_err(|e| crate::err!("{e}"))?;
        Ok(p.time)
    })
}
