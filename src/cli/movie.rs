//! `granclust movie` and `granclust snapshot`: a run's snapshots as a movie (MP4 through
//! ffmpeg, GIF without it, or PNG frames), or one frame as PNG/SVG.

use super::EXIT_OK;
use anyhow::Result;
use granclust::io::export::FrameRange;
use granclust::movie::{Look, Pick, Target};
use std::path::{Path, PathBuf};

/// How frames look (shared by `movie` and `snapshot`).
#[derive(clap::Args, Debug)]
pub struct LookArgs {
    /// About how many pixels wide the container is drawn (100 to 2400); disks get a whole-pixel radius.
    #[arg(long, default_value_t = 900)]
    size: u32,
    /// Draw the centre of mass's recent path.
    #[arg(long)]
    trail: bool,
    /// The trail's length in movie frames (implies --trail).
    #[arg(long, value_name = "K")]
    trail_frames: Option<usize>,
}

impl LookArgs {
    fn look(&self) -> Look {
        let trail_frames = self.trail_frames.or(self.trail.then_some(50));
        Look { size_px: self.size, trail_frames }
    }
}

#[derive(clap::Args, Debug)]
pub struct MovieArgs {
    /// A run directory (native or LAMMPS) holding snapshots.bin.
    dir: PathBuf,
    /// The movie: .mp4 (needs ffmpeg) or .gif (default: DIR/movie.mp4, or DIR/movie.gif when ffmpeg is missing).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the frames as PNGs (frame_KKKKK.png) into this directory instead of a movie.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    frames_dir: Option<PathBuf>,
    /// Frames per second of the movie.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Frames: K, or a:b:step as a Python slice (default: all).
    #[arg(long)]
    frames: Option<String>,
    #[command(flatten)]
    look: LookArgs,
}

#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("which").required(true).args(["frame", "time"])))]
pub struct SnapshotArgs {
    /// A run directory (native or LAMMPS) holding snapshots.bin.
    dir: PathBuf,
    /// The frame to draw (0-based).
    #[arg(long)]
    frame: Option<usize>,
    /// Draw the frame nearest this simulated time.
    #[arg(long, allow_hyphen_values = true)]
    time: Option<f64>,
    /// Output .png or .svg (default: DIR/frame_KKKKK.png).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    look: LookArgs,
}

/// The run's snapshots.bin, refused as `analyze` refuses it (in progress, unfinished, damaged
/// or mixed).
fn snapshots_of(dir: &Path) -> Result<PathBuf> {
    Ok(granclust::record::RunDir::verified_snapshots(dir)?)
}

/// The directory a file is written into ("." for a bare name).
fn parent_of(p: &Path) -> &Path {
    p.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

pub fn movie(a: MovieArgs) -> Result<u8> {
    let look = a.look.look().validated()?;
    let range = a.frames.as_deref().map(FrameRange::parse).transpose()?.unwrap_or(FrameRange::ALL);
    granclust::movie::check_fps(a.fps)?;
    let snapshots = snapshots_of(&a.dir)?;
    // Bad frame choices are refused before any directory is made.
    let chosen = range.indices(granclust::io::snapshot::SnapshotReader::open(&snapshots)?.frames())?.len();
    let target = match (&a.frames_dir, &a.out) {
        (Some(d), _) => Target::Pngs(d.clone()),
        (None, Some(out)) => Target::movie(out)?,
        (None, None) if granclust::movie::ffmpeg_available() => Target::Mp4(a.dir.join("movie.mp4")),
        (None, None) => {
            eprintln!("granclust movie: note: ffmpeg not found; writing a GIF (install ffmpeg for MP4)");
            Target::Gif(a.dir.join("movie.gif"))
        }
    };
    let out_dir = match &target {
        Target::Pngs(d) => {
            std::fs::create_dir_all(d).map_err(|e| anyhow::anyhow!("{}: {e}", d.display()))?;
            d.as_path()
        }
        t => parent_of(t.path()),
    };
    let _lock = granclust::io::lock::DirLock::acquire(out_dir, "movie", false)?;
    if !matches!(target, Target::Pngs(_)) && (chosen as f64) < 3.0 * a.fps {
        eprintln!(
            "granclust movie: note: {chosen} frames make {:.1} s at {} fps; for a smoother movie rerun with a smaller --set run.snapshot_interval (its default is 100 time units)",
            chosen as f64 / a.fps,
            a.fps
        );
    }
    let bar = std::cell::OnceCell::new();
    let made = granclust::movie::make(&snapshots, &target, range, a.fps, &look, |done, total| {
        bar.get_or_init(|| granclust::progress::Progress::new("granclust movie", "frames", total as f64))
            .set(done as f64, String::new)
    })?;
    if let Some(b) = bar.get() {
        b.finish();
    }
    if made.source_truncated {
        eprintln!("granclust movie: note: snapshots.bin ends inside a frame (a killed writer); that frame is left out");
    }
    if !made.to_scale {
        eprintln!("granclust movie: note: disks are under a pixel at --size {}; drawn 1 px wide", look.size_px);
    }
    let what = match target {
        Target::Pngs(_) => format!("{} PNG frames", made.frames),
        _ => format!("{} frames, {:.2} s", made.frames, made.duration_s),
    };
    eprintln!(
        "granclust movie: {what} of {}×{} px into {} ({:.1} ms per frame drawn, {:.1} ms per frame in all)",
        made.size.0,
        made.size.1,
        target.path().display(),
        1e3 * made.draw_seconds / made.frames as f64,
        1e3 * made.total_seconds / made.frames as f64
    );
    Ok(EXIT_OK)
}

pub fn snapshot(a: SnapshotArgs) -> Result<u8> {
    let look = a.look.look().validated()?;
    let snapshots = snapshots_of(&a.dir)?;
    let pick = match (a.frame, a.time) {
        (Some(k), _) => Pick::Frame(k),
        (None, Some(t)) => Pick::Time(t),
        (None, None) => unreachable!("clap requires --frame or --time"),
    };
    let k = granclust::movie::pick(&snapshots, pick)?;
    let out = a.out.clone().unwrap_or_else(|| a.dir.join(granclust::movie::encode::png_name(k)));
    granclust::movie::check_picture_name(&out)?;
    let _lock = granclust::io::lock::DirLock::acquire(parent_of(&out), "snapshot", false)?;
    let t = granclust::movie::snapshot(&snapshots, k, &look, &out)?;
    eprintln!("granclust snapshot: frame {k} (t = {t}) into {}", out.display());
    Ok(EXIT_OK)
}
