//! Where movie frames go: ffmpeg (H.264 MP4, frames piped as raw RGB), a GIF (the `gif`
//! crate, no ffmpeg needed), or a directory of PNGs. Every file appears under its name only
//! when whole: the movie is written to a hidden partial name and renamed when the encoder has
//! finished; each PNG is written atomically.

use crate::error::Result;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// The ffmpeg program (`GRANCLUST_FFMPEG` overrides `ffmpeg` on PATH).
fn ffmpeg_program() -> String {
    std::env::var("GRANCLUST_FFMPEG").unwrap_or_else(|_| "ffmpeg".into())
}

/// Whether ffmpeg can be started.
pub fn ffmpeg_available() -> bool {
    Command::new(ffmpeg_program())
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Where the frames go.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// An H.264 MP4 written by ffmpeg.
    Mp4(PathBuf),
    /// An animated GIF (216-colour palette, loops forever).
    Gif(PathBuf),
    /// `frame_KKKKK.png` files (K the stored frame's index) in this directory.
    Pngs(PathBuf),
}

impl Target {
    /// The movie file named `path`: `.mp4` or `.gif`.
    pub fn movie(path: &Path) -> Result<Target> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("mp4") => Ok(Target::Mp4(path.to_path_buf())),
            Some("gif") => Ok(Target::Gif(path.to_path_buf())),
            _ => crate::fail!(
                "{} = {}: allowed: a file name ending in .mp4 or .gif",
                crate::error::opt("out"),
                path.display()
            ),
        }
    }

    /// The file or directory written.
    pub fn path(&self) -> &Path {
        match self {
            Target::Mp4(p) | Target::Gif(p) | Target::Pngs(p) => p,
        }
    }
}

/// The name of frame `k`'s PNG in a frames directory.
pub fn png_name(k: usize) -> String {
    format!("frame_{k:05}.png")
}

/// The name a movie is written under until it is whole (the [`AtomicFile`] convention).
///
/// [`AtomicFile`]: crate::io::atomic::AtomicFile
fn partial(path: &Path) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(".partial");
    PathBuf::from(p)
}

/// An open sink.
pub(super) enum Sink {
    Ffmpeg {
        child: Child,
        stdin: Option<ChildStdin>,
        stderr: Option<std::thread::JoinHandle<String>>,
        path: PathBuf,
        fps: f64,
    },
    Gif {
        encoder: Box<gif::Encoder<crate::io::atomic::AtomicFile>>,
        path: PathBuf,
        size: (u32, u32),
        delay_cs: u16,
        index: Vec<u8>,
    },
    Pngs {
        dir: PathBuf,
        size: (u32, u32),
    },
}

/// The 6×6×6 colour cube (0, 51, …, 255 per channel): a fixed palette, so every GIF frame is
/// quantised the same way, fast and deterministic.
fn cube_palette() -> Vec<u8> {
    (0..216u32).flat_map(|i| [i / 36, (i / 6) % 6, i % 6].map(|c| (c * 51) as u8)).collect()
}

/// The cube index nearest an RGB colour (each channel rounded to the nearest of its six levels).
fn cube_index(p: &[u8]) -> u8 {
    let q = |c: u8| (c as u32 * 5 + 127) / 255;
    (36 * q(p[0]) + 6 * q(p[1]) + q(p[2])) as u8
}

impl Sink {
    pub(super) fn open(target: &Target, size: (u32, u32), fps: f64) -> Result<Sink> {
        match target {
            Target::Mp4(path) => {
                let tmp = partial(path);
                let mut child = Command::new(ffmpeg_program())
                    .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24"])
                    .args(["-video_size", &format!("{}x{}", size.0, size.1), "-framerate", &format!("{fps}")])
                    .args(["-i", "pipe:0", "-c:v", "libx264", "-preset", "veryfast", "-crf", "18"])
                    // 4:2:0 for players; bit-exact muxing (no version strings), so the same
                    // frames give the same bytes.
                    .args(["-pix_fmt", "yuv420p", "-movflags", "+faststart", "-fflags", "+bitexact"])
                    .args(["-flags:v", "+bitexact", "-map_metadata", "-1", "-f", "mp4"])
                    .arg(&tmp)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| {
                        crate::failed!("cannot start {} ({e}): install ffmpeg (Debian: apt-get install ffmpeg), or write a GIF with {} movie.gif", ffmpeg_program(), crate::error::opt("out"))
                    })?;
                let stdin = child.stdin.take();
                let mut err = child.stderr.take().expect("stderr piped");
                let stderr = std::thread::spawn(move || {
                    let mut s = String::new();
                    let _ = err.read_to_string(&mut s);
                    s
                });
                Ok(Sink::Ffmpeg { child, stdin, stderr: Some(stderr), path: path.clone(), fps })
            }
            Target::Gif(path) => {
                let (w, h) = (u16::try_from(size.0), u16::try_from(size.1));
                let (Ok(w), Ok(h)) = (w, h) else {
                    crate::fail!("a GIF is at most 65535 pixels wide; this frame is {}×{}", size.0, size.1);
                };
                let file = crate::io::atomic::AtomicFile::create(path)?;
                let gif_err = |e: gif::EncodingError| crate::err!("{}: {e}", path.display());
                let mut encoder = gif::Encoder::new(file, w, h, &cube_palette()).map_err(gif_err)?;
                encoder.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
                // GIF delays are whole hundredths of a second (at least 2: players slow smaller ones).
                let delay_cs = (100.0 / fps).round().clamp(2.0, 65535.0) as u16;
                Ok(Sink::Gif { encoder: Box::new(encoder), path: path.clone(), size, delay_cs, index: Vec::new() })
            }
            Target::Pngs(dir) => {
                std::fs::create_dir_all(dir).map_err(|e| crate::err!("{}: {e}", dir.display()))?;
                Ok(Sink::Pngs { dir: dir.clone(), size })
            }
        }
    }

    /// Adds stored frame `k`'s image (RGB8).
    pub(super) fn push(&mut self, k: usize, rgb: &[u8]) -> Result<()> {
        match self {
            Sink::Ffmpeg { stdin, .. } => {
                let pipe = stdin.as_mut().expect("open until finish");
                if pipe.write_all(rgb).is_err() {
                    // ffmpeg stopped reading: its own message says why.
                    let why = self.stop_ffmpeg();
                    return Err(crate::failed!("ffmpeg stopped at frame {k}: {why}"));
                }
                Ok(())
            }
            Sink::Gif { encoder, size, delay_cs, index, .. } => {
                index.clear();
                index.extend(rgb.chunks_exact(3).map(cube_index));
                let frame = gif::Frame {
                    width: size.0 as u16,
                    height: size.1 as u16,
                    buffer: std::borrow::Cow::Borrowed(index),
                    delay: *delay_cs,
                    ..gif::Frame::default()
                };
                encoder.write_frame(&frame).map_err(|e| crate::failed!("GIF frame {k}: {e}"))
            }
            Sink::Pngs { dir, size } => {
                let bytes = crate::plot::png_bytes(rgb, *size).map_err(|e| crate::failed!("frame {k}: {e}"))?;
                let path = dir.join(png_name(k));
                Ok(crate::io::atomic::write(&path, &bytes)?)
            }
        }
    }

    /// Closes ffmpeg's input and waits for it; its error text if it failed.
    fn stop_ffmpeg(&mut self) -> String {
        let Sink::Ffmpeg { child, stdin, stderr, .. } = self else { return String::new() };
        drop(stdin.take());
        let status = child.wait();
        let text = stderr.take().map(|h| h.join().unwrap_or_default()).unwrap_or_default();
        match status {
            Ok(s) if s.success() => String::new(),
            Ok(s) => {
                let last = text.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("no message");
                format!("ffmpeg exited with {s}: {last}")
            }
            Err(e) => format!("ffmpeg: {e}"),
        }
    }

    /// Finishes the file; the movie's duration in seconds.
    pub(super) fn finish(mut self, frames: usize) -> Result<f64> {
        let why = self.stop_ffmpeg();
        match self {
            Sink::Ffmpeg { path, fps, .. } => {
                let tmp = partial(&path);
                if !why.is_empty() {
                    let _ = std::fs::remove_file(&tmp);
                    crate::fail!("{}: {why}", path.display());
                }
                std::fs::rename(&tmp, &path).map_err(|e| crate::err!("{}: {e}", path.display()))?;
                Ok(frames as f64 / fps)
            }
            Sink::Gif { encoder, delay_cs, .. } => {
                let file = encoder.into_inner().map_err(|e| crate::failed!("GIF: {e}"))?;
                file.commit()?;
                Ok(frames as f64 * delay_cs as f64 / 100.0)
            }
            Sink::Pngs { .. } => Ok(0.0),
        }
    }

    /// Gives up: stops ffmpeg and removes the partial movie (PNGs already written stay, each
    /// whole).
    pub(super) fn abandon(&mut self) {
        let _ = self.stop_ffmpeg();
        if let Sink::Ffmpeg { path, .. } | Sink::Gif { path, .. } = self {
            let _ = std::fs::remove_file(partial(path));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_palette_holds_the_cube_and_indexes_the_nearest_level() {
        let pal = cube_palette();
        assert_eq!(pal.len(), 3 * 216);
        for p in [[255u8, 255, 255], [0, 0, 0], [30, 80, 160], [210, 30, 30], [128, 128, 128]] {
            let i = cube_index(&p) as usize;
            for c in 0..3 {
                // The nearest of 0, 51, …, 255 is within half a step (25.5).
                assert!((pal[3 * i + c] as i32 - p[c] as i32).abs() <= 26, "{p:?} → {:?}", &pal[3 * i..3 * i + 3]);
            }
        }
        assert_eq!(&pal[3 * cube_index(&[255, 255, 255]) as usize..][..3], &[255, 255, 255]);
    }

    #[test]
    fn movie_names_are_checked() {
        assert_eq!(Target::movie(Path::new("a/m.gif")).unwrap(), Target::Gif("a/m.gif".into()));
        let e = Target::movie(Path::new("m.avi")).unwrap_err().to_string();
        assert_eq!(e, "--out = m.avi: allowed: a file name ending in .mp4 or .gif");
        assert_eq!(partial(Path::new("d/movie.mp4")), PathBuf::from("d/movie.mp4.partial"));
    }
}
