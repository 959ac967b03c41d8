//! The MP4, made by `ffmpeg` when it is on the PATH (H.264, yuv420p), from the PNG frames.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `ffmpeg` executable on the PATH, if any.
pub fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        p.metadata()
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        p.is_file()
    }
}

/// Runs `ffmpeg` on `frames` (PNG files, in order) at `fps` into `out`. Returns `Err` with
/// the reason when ffmpeg is missing or fails.
pub fn write_mp4(ffmpeg: &Path, frames: &[PathBuf], fps: u32, out: &Path) -> Result<(), String> {
    let dir = out.parent().unwrap_or(Path::new("."));
    let list = dir.join(".ffmpeg_frames.txt");
    let d = 1.0 / fps.max(1) as f64;
    let mut text = String::new();
    for f in frames {
        let abs = std::fs::canonicalize(f).map_err(|e| format!("{}: {e}", f.display()))?;
        let s = abs.to_string_lossy().replace('\'', "'\\''");
        text.push_str(&format!("file '{s}'\nduration {d}\n"));
    }
    if let Some(last) = frames.last() {
        // the concat demuxer ignores the last duration unless the file is repeated
        let abs = std::fs::canonicalize(last).map_err(|e| format!("{}: {e}", last.display()))?;
        text.push_str(&format!(
            "file '{}'\n",
            abs.to_string_lossy().replace('\'', "'\\''")
        ));
    }
    std::fs::write(&list, text).map_err(|e| format!("{}: {e}", list.display()))?;
    let run = |codec: Option<&str>| {
        let mut c = Command::new(ffmpeg);
        c.args([
            "-y",
            "-loglevel",
            "error",
            "-f",
            "concat",
            "-safe",
            "0",
            "-i",
        ])
        .arg(&list)
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
            "-r",
            &fps.max(1).to_string(),
        ]);
        if let Some(codec) = codec {
            c.args(["-c:v", codec]);
        }
        c.arg(out);
        c.output()
    };
    let result = match run(Some("libx264")) {
        Ok(o) if o.status.success() => Ok(()),
        _ => match run(None) {
            Ok(o) if o.status.success() => Ok(()),
            Ok(o) => Err(format!(
                "ffmpeg failed: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            )),
            Err(e) => Err(format!("cannot run {}: {e}", ffmpeg.display())),
        },
    };
    let _ = std::fs::remove_file(&list);
    result
}
