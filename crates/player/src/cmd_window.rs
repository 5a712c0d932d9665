//! `hypoface bench window`: the window as a user sees it, measured. It runs the window's scripted session (`play
//! --shots`) several times for a short and a long text and prints frame-time and Speak-latency percentiles. It
//! needs a display: on a machine without one, run it under `xvfb-run -a -s "-screen 0 1400x900x24"`.

use std::path::PathBuf;
use std::process::{Command, ExitCode};

use anyhow::Context as _;
use clap::Args;
use serde::Serialize;

/// Arguments of `hypoface bench window`.
#[derive(Args)]
pub struct BenchWindowArgs {
    /// Sessions per text.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// The head's level of detail, as `play --detail`.
    #[arg(long, default_value = "auto", value_parser = ["auto", "full", "light"])]
    detail: String,
    /// The 3-D view's resolution, as `play --render-scale`.
    #[arg(long, value_name = "FRACTION")]
    render_scale: Option<f32>,
    /// Window size.
    #[arg(long, default_value = "1280x800")]
    size: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct TextReport {
    text: &'static str,
    characters: usize,
    runs: usize,
    /// Frame times while it speaks, every run's frames together (ms).
    frame_median_ms: f64,
    frame_p95_ms: f64,
    frames: usize,
    /// Speak → first moving frame (ms), one per run.
    latency_median_ms: f64,
    latency_p95_ms: f64,
    latency_max_ms: f64,
    /// Speak → performance ready (ms), median.
    ready_median_ms: f64,
    /// The head's draw (deform, raster, read back), median of the runs' medians (ms).
    head_draw_ms: f64,
}

#[derive(Serialize)]
struct Report {
    adapter: String,
    detail: String,
    render_scale: f64,
    triangles: u64,
    size: String,
    texts: Vec<TextReport>,
}

/// Runs the benchmark.
pub fn bench_window(a: &BenchWindowArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!((1..=100).contains(&a.runs), "--runs must be in 1..=100");
    anyhow::ensure!(
        ["DISPLAY", "WAYLAND_DISPLAY"]
            .iter()
            .any(|v| std::env::var_os(v).is_some()),
        "bench window needs a display: run it under xvfb-run -a -s \"-screen 0 1400x900x24\""
    );
    let exe = std::env::current_exe().context("the hypoface binary")?;
    let dir = std::env::temp_dir().join(format!("hypoface-bench-window-{}", std::process::id()));
    let texts: [(&'static str, &str); 2] = [
        ("short", crate::app::WINDOW_SENTENCE),
        ("long", crate::cmd_stream::LONG_TEXT),
    ];
    let mut out = Report {
        adapter: String::new(),
        detail: a.detail.clone(),
        render_scale: 0.0,
        triangles: 0,
        size: a.size.clone(),
        texts: Vec::new(),
    };
    for (name, text) in texts {
        let (mut frames, mut latency, mut ready, mut draw) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for run in 0..a.runs {
            let shots: PathBuf = dir.join(format!("{name}-{run}"));
            let mut cmd = Command::new(&exe);
            cmd.args([
                "play", "--mute", "--size", &a.size, "--detail", &a.detail, "--say", text, "--shots",
            ])
            .arg(&shots);
            if let Some(s) = a.render_scale {
                cmd.args(["--render-scale", &s.to_string()]);
            }
            let status = cmd.status().context("runs hypoface play")?;
            anyhow::ensure!(status.success(), "the window's session failed ({status})");
            let path = shots.join("report.json");
            let r: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&path).with_context(|| path.display().to_string())?)?;
            let num = |k: &str| r[k].as_f64();
            frames.extend(
                r["speaking_frame_ms"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(serde_json::Value::as_f64),
            );
            latency.extend(num("latency_ms"));
            ready.extend(num("ready_ms"));
            draw.extend(num("head_draw_ms"));
            out.adapter = r["adapter"].as_str().unwrap_or_default().to_string();
            out.render_scale = num("render_scale").unwrap_or(f64::NAN);
            out.triangles = r["triangles"].as_u64().unwrap_or(0);
        }
        out.texts.push(TextReport {
            text: name,
            characters: text.chars().count(),
            runs: a.runs,
            frames: frames.len(),
            frame_median_ms: crate::median(frames.clone()),
            frame_p95_ms: crate::percentile(frames, 95.0),
            latency_median_ms: crate::median(latency.clone()),
            latency_p95_ms: crate::percentile(latency.clone(), 95.0),
            latency_max_ms: latency.iter().copied().fold(f64::NAN, f64::max),
            ready_median_ms: crate::median(ready),
            head_draw_ms: crate::median(draw),
        });
    }
    std::fs::remove_dir_all(&dir).ok();
    if a.json {
        println!("{}", serde_json::to_string(&out)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{} ({} triangles, 3-D view at {:.2} of the viewport, window {})",
        out.adapter, out.triangles, out.render_scale, out.size
    );
    for t in &out.texts {
        println!(
            "  {:5} text ({} chars), {} runs: frame median {:.1} ms, p95 {:.1} ms ({} frames while speaking; head draw {:.1} ms); Speak -> first moving frame median {:.0} ms, p95 {:.0} ms, max {:.0} ms (speech ready after {:.0} ms)",
            t.text,
            t.characters,
            t.runs,
            t.frame_median_ms,
            t.frame_p95_ms,
            t.frames,
            t.head_draw_ms,
            t.latency_median_ms,
            t.latency_p95_ms,
            t.latency_max_ms,
            t.ready_median_ms
        );
    }
    Ok(ExitCode::SUCCESS)
}
