//! `hypoface say TEXT --out DIR`: the whole pipeline headless — speech, coarticulated lip shapes, the lip encoder's
//! FAPs, the deformed default head rendered frame by frame — written as files other tools read.

use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use hypoface::core::{Execution, MeshVertex, Vec3, VertexRings, vertex_normals};
use hypoface::espeak::SynthOptions;
use hypoface::fap::write_fap;
use hypoface::{Face, Performance, SpeakSettings};
use hypoface_render::{View, render};
use serde::Serialize;

use crate::cmd_speech::timeline_json;

/// Arguments of `hypoface say`.
#[derive(Args)]
pub struct SayArgs {
    /// The text to speak (with `--audio`: the recording's transcript).
    text: Option<String>,
    /// The text to speak, or the recording's transcript (instead of the positional text).
    #[arg(long = "text", value_name = "TEXT")]
    text_flag: Option<String>,
    /// Speak with this head instead of the default one: a folder `hypoface head import` wrote, or a glTF/OBJ file
    /// (imported on the fly).
    #[arg(long, value_name = "DIR|FILE")]
    head: Option<PathBuf>,
    /// Animate a recording (WAV, FLAC or Ogg Vorbis) instead of synthesized speech: aligned to its transcript
    /// (the text, or a `.txt` beside it with the same name); without one, the rough mode (the mouth from the sound
    /// alone). The video, `.fap` and every other output follow the recording; speech.wav is the recording.
    #[arg(long, value_name = "REC")]
    audio: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Video size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Voice name, identifier or language.
    #[arg(long)]
    voice: Option<String>,
    /// Write numbered PNG frames even when ffmpeg is installed.
    #[arg(long)]
    png: bool,
    /// Deform and render on the CPU even when a GPU (or lavapipe) is available.
    #[arg(long)]
    cpu: bool,
    /// Speech only: no blinks, nods, brow raises, breathing or gaze.
    #[arg(long)]
    no_behaviour: bool,
    /// An expression over the whole text (FAP 2): NAME[:INTENSITY 0-1], e.g. joy:0.7; several joined by `+`.
    /// Names: joy, sadness, anger, fear, disgust, surprise. Markup's `<express>` adds to it.
    #[arg(long, value_name = "NAME:INTENSITY")]
    express: Option<String>,
    /// Also write ARKit-52 blend-shape weights per frame (fitted to the feature points), `.json` or `.csv`.
    #[arg(long, value_name = "FILE")]
    arkit: Option<PathBuf>,
    /// Also write the 15 Oculus/Meta viseme weights per frame, `.json` or `.csv`.
    #[arg(long, value_name = "FILE")]
    oculus: Option<PathBuf>,
    /// Also write VRM 1.0 preset weights per frame (mouth, blinks, look-at, emotions), `.json` or `.csv`.
    #[arg(long, value_name = "FILE")]
    vrm: Option<PathBuf>,
    /// Also write Rhubarb-style mouth cues (A-H, X) as TSV.
    #[arg(long, value_name = "FILE")]
    rhubarb: Option<PathBuf>,
    /// Also write the performance as a glTF file (`.glb`): the head with ARKit's 52 and the 15 visemes as morph
    /// targets (an imported head's own morph targets beside them) and a clip of the whole performance (weights for
    /// the face, rotations for the head, jaw and eyes), in metres; the speech as a `.wav` of the same name beside it.
    #[arg(long, value_name = "FILE.glb")]
    gltf: Option<PathBuf>,
}

#[derive(Serialize)]
struct FrameJson {
    t_ms: f64,
    points: BTreeMap<String, [f32; 3]>,
}

#[derive(Serialize)]
struct PointsJson {
    fps: f64,
    frames: Vec<FrameJson>,
}

/// Reads `WIDTHxHEIGHT` (16–7680 by 16–4320), rounded down to even sizes (video encoders want them).
pub(crate) fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let (w, h) = s.split_once('x').context("--size is WIDTHxHEIGHT, e.g. 1280x720")?;
    let (w, h): (u32, u32) = (w.parse()?, h.parse()?);
    anyhow::ensure!(
        (16..=7680).contains(&w) && (16..=4320).contains(&h),
        "--size {s} is out of range"
    );
    Ok((w & !1, h & !1))
}

fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Runs the pipeline and writes speech.wav, speech.fap, timeline.json, feature_points.json and speech.mp4 (or PNGs).
pub fn say(a: &SayArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(a.fps > 0.0 && a.fps <= 240.0, "--fps must be in (0, 240]");
    let size = parse_size(&a.size)?;
    if let Some(path) = &a.gltf {
        crate::cmd_gltf::check_glb_path(path)?;
    }
    let t_start = Instant::now();
    // The device starts (instance, adapter, device) on another thread while the head is generated and bound.
    let gpu_thread = (!a.cpu)
        .then(|| {
            std::thread::Builder::new()
                .name("hypoface-gpu-start".into())
                .spawn(hypoface::gpu::HeadlessGpu::new)
                .ok()
        })
        .flatten();
    // An imported head's own morph targets go into `--gltf` beside the generated shapes.
    let (face, own_shapes) = match &a.head {
        Some(path) => {
            let head =
                hypoface::import::ImportedHead::open(path).with_context(|| format!("--head {}", path.display()))?;
            let face = Face::from_imported(&head).with_context(|| format!("--head {}", path.display()))?;
            (face, head.morph_targets)
        }
        None => (Face::default_head()?, Vec::new()),
    };
    let head_s = t_start.elapsed().as_secs_f64();
    let settings = SpeakSettings {
        synth: SynthOptions {
            voice: a.voice.clone(),
            ..Default::default()
        },
        fps: a.fps,
        behaviour: !a.no_behaviour,
        expression: match &a.express {
            Some(e) => hypoface::ExpressionMix::parse(e).context("--express")?,
            None => hypoface::ExpressionMix::NEUTRAL,
        },
    };
    let text = a.text_flag.clone().or_else(|| a.text.clone());
    let performance = match &a.audio {
        Some(rec_path) => {
            let transcript = crate::cmd_align::transcript(rec_path, &text, &None)?;
            let (rec, tl) =
                crate::cmd_align::recording_timeline(rec_path, transcript.as_deref(), &settings, a.voice.is_none())?;
            for w in &tl.warnings {
                eprintln!("warning: {w}");
            }
            match &tl.voice {
                Some(v) => println!(
                    "{}: aligned to its transcript (voice {v}, {} wpm), confidence {:.2}",
                    rec_path.display(),
                    tl.rate_wpm.unwrap_or(175),
                    tl.confidence
                ),
                None => println!("{}: rough mode, no transcript", rec_path.display()),
            }
            Performance::from_recording(
                &rec,
                &tl,
                transcript.as_deref().unwrap_or(""),
                &settings,
                &face.geometry,
            )?
        }
        None => {
            let Some(text) = &text else {
                anyhow::bail!("say needs a text (or --audio REC)");
            };
            Performance::speak(text, &settings, &face.geometry)?
        }
    };
    // Nothing is written until the performance exists: bad input leaves no half-done folder.
    std::fs::create_dir_all(&a.out).with_context(|| a.out.display().to_string())?;
    let (timeline, stream) = (&performance.timeline, &performance.stream);
    let n_frames = stream.frames.len();
    let wav = a.out.join("speech.wav");
    performance.write_wav(&wav)?;
    std::fs::write(a.out.join("timeline.json"), timeline_json(timeline, None)?)?;
    std::fs::write(a.out.join("speech.fap"), write_fap(stream))?;
    // One ARKit fit serves the ARKit file and the VRM presets.
    let arkit = if a.arkit.is_some() || a.vrm.is_some() || a.gltf.is_some() {
        Some(performance.arkit_weights(&face.geometry)?)
    } else {
        None
    };
    if let (Some(path), Some(track)) = (&a.arkit, &arkit) {
        track.write(path)?;
        if let Some(r) = &track.residual {
            let worst = r.iter().copied().fold(0.0f32, f32::max);
            let mean = r.iter().sum::<f32>() / r.len().max(1) as f32;
            println!(
                "{}: ARKit-52 weights, {} frames; fit residual mean {mean:.2} mm, worst {worst:.2} mm",
                path.display(),
                track.frames.len()
            );
        }
    }
    if let Some(path) = &a.oculus {
        performance.oculus_weights().write(path)?;
        println!("{}: Oculus-15 viseme weights", path.display());
    }
    if let (Some(path), Some(track)) = (&a.vrm, &arkit) {
        performance.vrm_weights_from(track).write(path)?;
        println!("{}: VRM 1.0 preset weights", path.display());
    }
    if let Some(path) = &a.rhubarb {
        std::fs::write(path, performance.rhubarb_cues()).with_context(|| path.display().to_string())?;
        println!("{}: Rhubarb mouth cues", path.display());
    }
    if let (Some(path), Some(track)) = (&a.gltf, &arkit) {
        let g = crate::cmd_gltf::write_performance_glb(path, &face, own_shapes, &performance, track)?;
        let kept = if g.kept_from_file.is_empty() {
            String::new()
        } else {
            format!(", the file's own kept: {}", g.kept_from_file.join(" "))
        };
        println!(
            "{}: glTF clip of {:.3} s ({} keys, {} morph targets{kept}), exported in {:.0} ms; its audio: {}",
            path.display(),
            g.clip_s,
            g.keys,
            g.shapes,
            g.export_ms,
            g.wav.display()
        );
    }

    // Frames: deform, record the feature points, render.
    let n_vertices = face.mesh.positions.len();
    let rings = VertexRings::from_triangles(n_vertices, &face.mesh.triangles)?;
    let colors = face.mesh.vertex_colors();
    let view = View {
        target: Vec3::new(0.0, -25.0, 30.0),
        distance: 620.0,
        ..View::head(15.0, size)
    };
    let mut points_json = PointsJson {
        fps: a.fps,
        frames: Vec::with_capacity(n_frames),
    };
    let mut mv = vec![MeshVertex::default(); n_vertices];
    let mut positions = vec![Vec3::ZERO; n_vertices];
    // The GPU path: deform (compute) and draw on the device, read back only the pixels.
    let gpu = gpu_thread.and_then(|t| t.join().ok()).and_then(Result::ok);
    let mut gpu_parts = match &gpu {
        Some(g) => {
            let d = face.gpu_deformer(&g.device)?;
            let mut r = face.gpu_renderer(&g.device, hypoface::gpu::RenderTarget::offscreen(size))?;
            r.set_camera(
                &g.queue,
                &hypoface::gpu::RenderCamera {
                    yaw_deg: view.yaw_deg,
                    target: view.target,
                    distance: view.distance,
                    fov_deg: view.fov_deg,
                },
            );
            Some((d, r))
        }
        None => None,
    };
    let renderer_name = match &gpu {
        Some(g) => format!("GPU ({})", g.info.name),
        None => "CPU rasterizer".to_string(),
    };
    // The GPU hands back RGBA (no conversion pass); the CPU rasterizer RGB.
    let pix_fmt = if gpu_parts.is_some() { "rgba" } else { "rgb24" };
    let use_ffmpeg = !a.png && ffmpeg_available();
    let mut ffmpeg = if use_ffmpeg {
        let child = Command::new("ffmpeg")
            .args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", pix_fmt, "-s"])
            .arg(format!("{}x{}", size.0, size.1))
            .args(["-r", &format!("{}", a.fps), "-i", "-", "-i"])
            .arg(&wav)
            .args([
                "-c:v",
                "libx264",
                "-preset",
                "ultrafast",
                "-pix_fmt",
                "yuv420p",
                "-c:a",
                "aac",
                "-shortest",
            ])
            .arg(a.out.join("speech.mp4"))
            .stdin(Stdio::piped())
            .spawn()
            .context("starting ffmpeg")?;
        Some(child)
    } else {
        None
    };
    let setup_s = t_start.elapsed().as_secs_f64();
    // A progress bar for renders longer than a second, on a terminal.
    let progress = n_frames as f64 / a.fps > 1.0 && std::io::IsTerminal::is_terminal(&std::io::stderr());
    let (mut render_ms, mut output_ms) = (Vec::with_capacity(n_frames), Vec::with_capacity(n_frames));
    let loop_start = Instant::now();
    // Writes frame k's pixels (RGBA from the GPU, RGB from the CPU) to ffmpeg or a PNG file.
    let mut output = |pixels: &[u8], k: usize| -> anyhow::Result<f64> {
        let t_out = Instant::now();
        match ffmpeg.as_mut().and_then(|c| c.stdin.as_mut()) {
            Some(stdin) => stdin.write_all(pixels).context("writing to ffmpeg")?,
            None => {
                let path = a.out.join(format!("frame_{k:05}.png"));
                let saved = if pix_fmt == "rgba" {
                    image::RgbaImage::from_raw(size.0, size.1, pixels.to_vec()).map(|i| i.save(&path))
                } else {
                    image::RgbImage::from_raw(size.0, size.1, pixels.to_vec()).map(|i| i.save(&path))
                };
                saved.context("frame size")?.context("writing a frame")?;
            }
        }
        if progress {
            let done = (k + 1) * 40 / n_frames;
            eprint!(
                "\r[{}{}] {}/{} frames",
                "#".repeat(done),
                " ".repeat(40 - done),
                k + 1,
                n_frames
            );
        }
        Ok(t_out.elapsed().as_secs_f64() * 1e3)
    };
    let mut rgba = Vec::new();
    let mut next_out = 0;
    for (k, frame) in stream.frames.iter().enumerate() {
        let t_frame = Instant::now();
        let pose = face.pose(frame)?;
        match (&gpu, &mut gpu_parts) {
            (Some(g), Some((d, r))) => {
                // Two frames in flight: the device draws frame k while this thread writes frame k - 1.
                r.submit_frame(&g.device, &g.queue, d, &pose.points, &pose.rigid)?;
                if r.frames_in_flight() == hypoface::gpu::FRAMES_IN_FLIGHT {
                    r.read_frame_rgba(&g.device, &mut rgba)?;
                    output_ms.push(output(&rgba, next_out)?);
                    next_out += 1;
                }
            }
            _ => {
                face.deform_with(&pose, Execution::Parallel, &mut positions)?;
                vertex_normals(&positions, &rings, &mut mv)?;
                let normals: Vec<Vec3> = mv.iter().map(|v| Vec3::from_array(v.normal)).collect();
                let rgb = render(&view, &positions, &normals, &colors, &face.mesh.triangles)
                    .0
                    .into_raw();
                output_ms.push(output(&rgb, next_out)?);
                next_out += 1;
            }
        }
        let points = face
            .posed_feature_points(&pose)?
            .into_iter()
            .map(|(id, p)| (id.to_string(), p.to_array()))
            .collect();
        points_json.frames.push(FrameJson {
            t_ms: k as f64 * 1000.0 / a.fps,
            points,
        });
        render_ms.push(t_frame.elapsed().as_secs_f64() * 1e3);
    }
    if let (Some(g), Some((_, r))) = (&gpu, &mut gpu_parts) {
        while r.read_frame_rgba(&g.device, &mut rgba)? {
            output_ms.push(output(&rgba, next_out)?);
            next_out += 1;
        }
    }
    if progress {
        eprintln!();
    }
    if let Some(mut c) = ffmpeg {
        drop(c.stdin.take());
        let status = c.wait()?;
        anyhow::ensure!(status.success(), "ffmpeg failed: {status}");
    }
    std::fs::write(a.out.join("feature_points.json"), serde_json::to_string(&points_json)?)?;
    let video = if use_ffmpeg {
        "speech.mp4".to_string()
    } else {
        format!("frame_00000.png … frame_{:05}.png", n_frames - 1)
    };
    let elapsed = t_start.elapsed().as_secs_f64();
    let frames_s = loop_start.elapsed().as_secs_f64();
    let (rm, om) = (crate::median(render_ms), crate::median(output_ms));
    println!(
        "{}: speech.wav ({:.2} s), speech.fap, timeline.json, feature_points.json, {video} ({n_frames} frames at {} fps, {}x{}, {renderer_name}) in {:.1} s ({:.2}x real time)",
        a.out.display(),
        timeline.duration_ms / 1000.0,
        a.fps,
        size.0,
        size.1,
        elapsed,
        timeline.duration_ms / 1000.0 / elapsed
    );
    println!(
        "setup {setup_s:.2} s (head generated and bound in {head_s:.2} s); frames: {frames_s:.2} s for {n_frames} frames ({:.2}x real time); median per frame {rm:.1} ms (pose, deform, draw, feature points, output), of which writing the output {om:.1} ms",
        timeline.duration_ms / 1000.0 / frames_s
    );
    Ok(ExitCode::SUCCESS)
}

/// `say` with the defaults, for the demo.
pub fn say_text(text: &str, out: &Path) -> anyhow::Result<ExitCode> {
    say(&SayArgs {
        text: Some(text.into()),
        text_flag: None,
        audio: None,
        head: None,
        out: out.to_path_buf(),
        fps: 30.0,
        size: "1280x720".into(),
        voice: None,
        png: false,
        cpu: false,
        no_behaviour: false,
        express: None,
        arkit: None,
        gltf: None,
        oculus: None,
        vrm: None,
        rhubarb: None,
    })
}

/// The demo's output folder.
pub fn demo_out() -> &'static Path {
    Path::new("out/demo")
}
