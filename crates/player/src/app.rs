//! The window (`hypoface play`): eframe 0.37 with the GPU deformer on eframe's own wgpu device. Type a sentence and
//! press Speak (or Enter): espeak-ng speaks it, the audio output clock drives the animation, FAPs are interpolated at
//! display rate. Around the 3-D viewport: voice and rate, play/pause/seek, a timeline of phonemes, visemes, words and
//! FAP curves under a playhead, overlays of the feature points and the hypothetical-face net, and a side view of the
//! lips. `--shots DIR` runs a scripted session for tests (screenshots, latency, then close).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc;
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use eframe::egui;
use fap_codec::{FapFrame, FapId};
use hypoface_core::Vec3;
use hypoface_gpu::{HeadlessGpu, RenderCamera};
use hypoface_head_gen::HeadRig;
use hypoface_speech::SynthOptions;

use crate::clock::PlaybackClock;
use crate::gpu_view::{GpuView, HeadDevice, front_camera, side_camera};
use crate::performance::{Performance, SpeakSettings};

/// Arguments of `hypoface play`.
#[derive(Args, Clone, Debug, Default)]
pub struct PlayArgs {
    /// Speak this text as soon as the window opens.
    #[arg(long)]
    pub say: Option<String>,
    /// Open and play a `.fap` file.
    #[arg(long)]
    pub fap: Option<PathBuf>,
    /// The `.wav` to play with `--fap`.
    #[arg(long, requires = "fap")]
    pub wav: Option<PathBuf>,
    /// Voice name, identifier or language.
    #[arg(long)]
    pub voice: Option<String>,
    /// Speaking rate, words per minute (80–450).
    #[arg(long, default_value_t = 175)]
    pub rate: u32,
    /// No sound: play on a wall clock.
    #[arg(long)]
    pub mute: bool,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800")]
    pub size: String,
    /// Multisample anti-aliasing of the 3-D views: 1 (off) or 4. Default: 4 on a GPU, 1 on a software rasterizer
    /// (lavapipe), where 4× costs several times the frame.
    #[arg(long)]
    pub msaa: Option<u32>,
    /// The window's renderer: `wgpu` (the head on eframe's device), `glow` (egui on OpenGL, the head on a wgpu
    /// device of its own, pixels copied) or `auto`: wgpu on a GPU, glow where the only adapter is a software
    /// rasterizer (lavapipe), on which egui's wgpu path costs several times the glow path.
    #[arg(long, default_value = "auto", value_parser = ["auto", "wgpu", "glow"])]
    pub renderer: String,
    /// Start with the feature points and the hypothetical-face net drawn over the face.
    #[arg(long)]
    pub overlay: bool,
    /// Scripted session for tests: screenshot the neutral face, speak `--say` (or a default sentence; or play the
    /// `--fap` file), screenshot the widest-open mouth, write `DIR/report.json`, close.
    #[arg(long)]
    pub shots: Option<PathBuf>,
}

impl PlayArgs {
    /// The window's defaults (what `hypoface` with no arguments opens).
    pub fn default_window() -> PlayArgs {
        PlayArgs {
            rate: 175,
            size: "1280x800".into(),
            renderer: "auto".into(),
            ..Default::default()
        }
    }
}

/// How long Speak waits in the UI thread for the speech before letting a later frame pick it up.
const SPEAK_WAIT: std::time::Duration = std::time::Duration::from_millis(40);

/// FAPs drawn as curves in the timeline.
const CURVES: [(u8, &str, egui::Color32); 6] = [
    (3, "open_jaw", egui::Color32::from_rgb(240, 190, 60)),
    (4, "lower_t_midlip", egui::Color32::from_rgb(120, 200, 250)),
    (5, "raise_b_midlip", egui::Color32::from_rgb(250, 120, 120)),
    (6, "stretch_l_cornerlip", egui::Color32::from_rgb(140, 230, 140)),
    (16, "push_b_lip", egui::Color32::from_rgb(210, 140, 250)),
    (17, "push_t_lip", egui::Color32::from_rgb(250, 160, 210)),
];

struct Job {
    started: Instant,
    rx: mpsc::Receiver<anyhow::Result<Performance>>,
}

#[derive(Default)]
struct Latency {
    /// When Speak was pressed, until the first moving frame is drawn.
    pressed: Option<Instant>,
    /// Speak → performance ready (speech, FAPs), ms.
    ready_ms: Option<f64>,
    /// A frame drawn from the new performance: wait for the next frame to start, so it has been presented.
    drawn: bool,
    /// Speak → first moving frame presented, ms (the last one measured): the first frame whose FAPs differ from the
    /// face shown before, measured when the frame after it starts (so it has been presented).
    last_ms: Option<f64>,
}

enum Shot {
    /// Waiting for the window to settle.
    Warmup(u32),
    /// Neutral screenshot requested.
    Neutral,
    /// Speaking; waiting for the clock to reach the widest-open mouth.
    Speaking { target_ms: f64 },
    /// Paused at the target; a few frames to settle.
    Hold(u32),
    /// Speech screenshot requested.
    Speech,
    /// Done.
    Done,
}

/// Screenshots delivered by egui's callbacks, by name.
type Screenshots = Arc<std::sync::Mutex<Vec<(String, Arc<egui::ColorImage>)>>>;

struct Script {
    dir: PathBuf,
    state: Shot,
    shots: Screenshots,
    mouth_rect_pt: Option<egui::Rect>,
    face_rect_pt: Option<egui::Rect>,
    shot_t_ms: f64,
    started: Instant,
}

/// The player window's state.
pub struct PlayerApp {
    ctx: egui::Context,
    rig: Arc<HeadRig>,
    gpu: GpuView,
    clock: PlaybackClock,
    performance: Option<Arc<Performance>>,
    text: String,
    voices: Vec<(String, String)>,
    voice: String,
    rate_wpm: u32,
    fap_path: String,
    job: Option<Job>,
    error: Option<String>,
    latency: Latency,
    show_points: bool,
    show_net: bool,
    show_side: bool,
    show_debug: bool,
    behaviour: bool,
    frame_ms: Vec<f64>,
    last_frame: Instant,
    script: Option<Script>,
    /// The 3-D viewport's rectangle in the last frame (points).
    viewport: egui::Rect,
    /// The FAPs of the face drawn last.
    last_drawn: FapFrame,
}

fn parse_size(s: &str) -> anyhow::Result<[f32; 2]> {
    let (w, h) = s.split_once('x').context("--size is WIDTHxHEIGHT, e.g. 1280x800")?;
    let (w, h): (f32, f32) = (w.parse()?, h.parse()?);
    anyhow::ensure!(
        (320.0..=7680.0).contains(&w) && (240.0..=4320.0).contains(&h),
        "--size {s} is out of range"
    );
    Ok([w, h])
}

/// The default sentence of the window and the scripted session.
pub const WINDOW_SENTENCE: &str = "Bob met Pam by the map.";

/// Opens the window and runs until it is closed.
pub fn play(args: &PlayArgs) -> anyhow::Result<std::process::ExitCode> {
    let size = parse_size(&args.size)?;
    anyhow::ensure!(
        ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"]
            .iter()
            .any(|v| std::env::var_os(v).is_some()),
        "no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); `hypoface say TEXT --out DIR` \
         renders to files, `xvfb-run hypoface` opens the window on a virtual display"
    );
    let rig = Arc::new(HeadRig::default_head()?);
    // The head's own device, for the glow window (and to see what adapter there is, for `auto`).
    let own = match args.renderer.as_str() {
        "wgpu" => None,
        "glow" => Some(HeadlessGpu::new()?),
        _ => HeadlessGpu::new()
            .ok()
            .filter(|g| g.info.device_type == eframe::wgpu::DeviceType::Cpu),
    };
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size(size)
            .with_title("hypoface"),
        renderer: if own.is_some() {
            eframe::Renderer::Glow
        } else {
            eframe::Renderer::Wgpu
        },
        ..Default::default()
    };
    let args = args.clone();
    let mut failure: Option<anyhow::Error> = None;
    let result = eframe::run_native(
        "hypoface",
        options,
        Box::new(|cc| {
            let device = match own {
                Some(g) => HeadDevice::Own(Box::new(g)),
                None => HeadDevice::Shared(
                    cc.wgpu_render_state
                        .clone()
                        .ok_or("eframe started without a wgpu device")?,
                ),
            };
            match PlayerApp::new(&cc.egui_ctx, device, rig, &args) {
                Ok(app) => Ok(Box::new(app) as Box<dyn eframe::App>),
                Err(e) => {
                    let msg = format!("{e:#}");
                    failure = Some(e);
                    Err(msg.into())
                }
            }
        }),
    );
    if let Some(e) = failure {
        return Err(e);
    }
    result.map_err(|e| anyhow::anyhow!("the window: {e}"))?;
    Ok(std::process::ExitCode::SUCCESS)
}

impl PlayerApp {
    fn new(ctx: &egui::Context, device: HeadDevice, rig: Arc<HeadRig>, args: &PlayArgs) -> anyhow::Result<PlayerApp> {
        let gpu = GpuView::new(device, ctx, &rig, args.msaa)?;
        let voices = match hypoface_speech::voices() {
            Ok(v) => v
                .into_iter()
                .map(|v| (v.identifier.clone(), format!("{} ({})", v.name, v.languages.join(", "))))
                .collect(),
            Err(e) => {
                eprintln!("hypoface: listing voices: {e}");
                Vec::new()
            }
        };
        let script = args.shots.as_ref().map(|dir| Script {
            dir: dir.clone(),
            state: Shot::Warmup(0),
            shots: Default::default(),
            mouth_rect_pt: None,
            face_rect_pt: None,
            shot_t_ms: 0.0,
            started: Instant::now(),
        });
        let mut app = PlayerApp {
            ctx: ctx.clone(),
            clock: PlaybackClock::open(args.mute),
            performance: None,
            text: args.say.clone().unwrap_or_else(|| WINDOW_SENTENCE.to_string()),
            voice: args.voice.clone().unwrap_or_else(|| "en".to_string()),
            voices,
            rate_wpm: args.rate.clamp(80, 450),
            fap_path: args.fap.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
            job: None,
            error: None,
            latency: Latency::default(),
            show_points: args.overlay,
            show_net: args.overlay,
            show_side: true,
            show_debug: true,
            behaviour: true,
            frame_ms: Vec::new(),
            last_frame: Instant::now(),
            script,
            viewport: egui::Rect::NOTHING,
            last_drawn: FapFrame::new(),
            rig,
            gpu,
        };
        if let Some(f) = &args.fap {
            app.open_fap(f.clone(), args.wav.clone());
            if let Some(e) = &app.error {
                anyhow::bail!("{e}");
            }
            if app.script.is_some() {
                // The scripted session shoots the first frame, then plays.
                app.clock.pause();
                app.clock.seek(0.0);
            }
        } else if args.say.is_some() && app.script.is_none() {
            app.speak();
        }
        Ok(app)
    }

    /// Starts speaking the text box (synthesis on a worker thread; the UI keeps drawing).
    fn speak(&mut self) {
        let text = self.text.trim().to_string();
        if text.is_empty() {
            self.error = Some("type something to say".into());
            return;
        }
        let settings = SpeakSettings {
            synth: SynthOptions {
                voice: Some(self.voice.clone()),
                rate_wpm: Some(self.rate_wpm),
                ..Default::default()
            },
            fps: 60.0,
            behaviour: self.behaviour,
        };
        let face = self.rig.face.clone();
        let (tx, rx) = mpsc::channel();
        let started = Instant::now();
        let ctx = self.ctx.clone();
        // Synthesis runs on a worker while the UI sleeps (no repaints), so it has the CPU to itself; the worker
        // wakes the UI when the performance is ready.
        std::thread::spawn(move || {
            // The receiver may be gone (the window closed): nothing to do then.
            let _ = tx.send(Performance::speak(&text, &settings, &face));
            ctx.request_repaint();
        });
        self.latency = Latency {
            pressed: Some(started),
            ..Default::default()
        };
        self.job = Some(Job { started, rx });
        self.error = None;
        // A sentence takes a few ms: wait for it here, so this very frame starts playing. Longer texts keep the
        // UI responsive and arrive in a later frame.
        self.poll_job(SPEAK_WAIT);
    }

    fn open_fap(&mut self, fap: PathBuf, wav: Option<PathBuf>) {
        let wav = wav.or_else(|| {
            let w = fap.with_extension("wav");
            w.exists().then_some(w)
        });
        match Performance::open(&fap, wav.as_deref()) {
            Ok(p) => self.start(p),
            Err(e) => self.error = Some(format!("{e:#}")),
        }
    }

    fn start(&mut self, p: Performance) {
        self.clock.load(&p.samples, p.sample_rate, p.duration_ms());
        self.performance = Some(Arc::new(p));
    }

    fn seek(&mut self, t_ms: f64) {
        if self.clock.needs_reload()
            && let Some(p) = &self.performance
        {
            // The audio played to its end and its source is gone: load it again, paused, then seek.
            let p = p.clone();
            self.clock.load(&p.samples, p.sample_rate, p.duration_ms());
            self.clock.pause();
        }
        self.clock.seek(t_ms);
    }

    fn poll_job(&mut self, wait: std::time::Duration) {
        let Some(job) = &self.job else { return };
        match job.rx.recv_timeout(wait) {
            Ok(Ok(p)) => {
                self.latency.ready_ms = Some(job.started.elapsed().as_secs_f64() * 1e3);
                self.job = None;
                self.start(p);
            }
            Ok(Err(e)) => {
                self.error = Some(format!("{e:#}"));
                self.job = None;
                self.latency.pressed = None;
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                self.error = Some("the speech worker stopped".into());
                self.job = None;
            }
        }
    }

    fn current_frame(&self, t_ms: f64) -> FapFrame {
        match &self.performance {
            Some(p) => p.stream.sample(t_ms),
            None => FapFrame::new(),
        }
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let edit = ui.add(
                egui::TextEdit::singleline(&mut self.text)
                    .hint_text("Type a sentence")
                    .desired_width(ui.available_width() - 420.0),
            );
            let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            let busy = self.job.is_some();
            if ui.add_enabled(!busy, egui::Button::new("Speak")).clicked() || (enter && !busy) {
                self.speak();
            }
            let current = self
                .voices
                .iter()
                .find(|(id, _)| *id == self.voice)
                .map(|(_, n)| n.clone())
                .unwrap_or_else(|| self.voice.clone());
            egui::ComboBox::from_label("voice")
                .selected_text(current)
                .width(160.0)
                .show_ui(ui, |ui| {
                    for (id, name) in &self.voices {
                        ui.selectable_value(&mut self.voice, id.clone(), name);
                    }
                });
            ui.add(egui::Slider::new(&mut self.rate_wpm, 80..=450).text("wpm"));
        });
        ui.horizontal(|ui| {
            ui.label(".fap file:");
            ui.add(egui::TextEdit::singleline(&mut self.fap_path).desired_width(360.0));
            if ui.button("Open").clicked() && !self.fap_path.trim().is_empty() {
                self.open_fap(PathBuf::from(self.fap_path.trim()), None);
            }
            ui.separator();
            ui.checkbox(&mut self.behaviour, "behaviour");
            ui.checkbox(&mut self.show_points, "feature points");
            ui.checkbox(&mut self.show_net, "net");
            ui.checkbox(&mut self.show_side, "side view");
            ui.checkbox(&mut self.show_debug, "debug");
            if let Some(e) = &self.error {
                ui.colored_label(egui::Color32::LIGHT_RED, e);
            }
        });
    }

    fn transport(&mut self, ui: &mut egui::Ui) {
        let duration = self.performance.as_ref().map_or(0.0, |p| p.duration_ms());
        let mut t = self.clock.position_ms();
        ui.horizontal(|ui| {
            let playing = self.clock.is_playing();
            if ui.button(if playing { "Pause" } else { "Play" }).clicked() {
                if playing {
                    self.clock.pause();
                } else if self.clock.needs_reload() {
                    self.seek(0.0);
                    self.clock.play();
                } else {
                    self.clock.play();
                }
            }
            let slider = ui.add(
                egui::Slider::new(&mut t, 0.0..=duration.max(1.0))
                    .show_value(false)
                    .trailing_fill(true),
            );
            if slider.changed() {
                self.seek(t);
            }
            ui.monospace(format!("{:6.2} / {:5.2} s", t / 1000.0, duration / 1000.0));
            match self.clock.silent_reason() {
                Some(r) => ui.colored_label(egui::Color32::YELLOW, format!("silent: {r}; wall clock")),
                None => ui.label("audio clock"),
            };
        });
    }

    /// The timeline: phoneme/viseme strip, words, FAP curves, playhead. Click or drag to seek.
    fn timeline(&mut self, ui: &mut egui::Ui) {
        let Some(p) = self.performance.clone() else {
            ui.label("Nothing spoken yet.");
            return;
        };
        let duration = p.duration_ms().max(1.0);
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(ui.available_width(), 150.0), egui::Sense::click_and_drag());
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 2.0, egui::Color32::from_gray(24));
        let x_of = |t: f64| rect.left() + (t / duration) as f32 * rect.width();
        let strip = egui::Rect::from_min_max(rect.min, egui::pos2(rect.right(), rect.top() + 34.0));
        let font = egui::FontId::monospace(10.0);
        for (k, s) in p.timeline.phonemes.iter().enumerate() {
            let (x0, x1) = (x_of(s.start_ms), x_of(s.end_ms));
            let r = egui::Rect::from_min_max(egui::pos2(x0, strip.top()), egui::pos2(x1, strip.top() + 18.0));
            let shade = if k % 2 == 0 { 52 } else { 40 };
            let fill = if s.viseme == 1 {
                egui::Color32::from_rgb(110, 50, 50)
            } else {
                egui::Color32::from_gray(shade)
            };
            painter.rect_filled(r.shrink(0.5), 1.0, fill);
            if x1 - x0 > 10.0 {
                painter.text(
                    r.center(),
                    egui::Align2::CENTER_CENTER,
                    &s.symbol,
                    font.clone(),
                    egui::Color32::WHITE,
                );
                painter.text(
                    egui::pos2(r.center().x, r.bottom() + 1.0),
                    egui::Align2::CENTER_TOP,
                    format!("{}", s.viseme),
                    egui::FontId::monospace(9.0),
                    egui::Color32::GRAY,
                );
            }
        }
        for w in &p.timeline.words {
            let x = x_of(w.start_ms);
            painter.line_segment(
                [egui::pos2(x, strip.bottom()), egui::pos2(x, rect.bottom())],
                egui::Stroke::new(1.0, egui::Color32::from_gray(70)),
            );
            painter.text(
                egui::pos2(x + 2.0, strip.bottom() + 2.0),
                egui::Align2::LEFT_TOP,
                &w.text,
                egui::FontId::proportional(12.0),
                egui::Color32::from_rgb(200, 220, 255),
            );
        }
        // FAP curves, each scaled to its own peak.
        let plot = egui::Rect::from_min_max(egui::pos2(rect.left(), strip.bottom() + 18.0), rect.max);
        let n = p.stream.frames.len();
        for (i, (fap, name, color)) in CURVES.iter().enumerate() {
            let Some(id) = FapId::new(*fap) else { continue };
            let values: Vec<f32> = p.stream.frames.iter().map(|f| f.get(id).unwrap_or(0.0)).collect();
            let peak = values.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1.0);
            let step = (n / rect.width().max(1.0) as usize).max(1);
            let pts: Vec<egui::Pos2> = (0..n)
                .step_by(step)
                .map(|k| {
                    let t = k as f64 * 1000.0 / p.stream.fps as f64;
                    egui::pos2(x_of(t), plot.center().y - values[k] / peak * plot.height() * 0.45)
                })
                .collect();
            painter.add(egui::Shape::line(pts, egui::Stroke::new(1.2, *color)));
            painter.text(
                egui::pos2(plot.right() - 4.0, plot.top() + 2.0 + 11.0 * i as f32),
                egui::Align2::RIGHT_TOP,
                format!("{fap} {name}"),
                egui::FontId::monospace(9.0),
                *color,
            );
        }
        let x = x_of(self.clock.position_ms());
        painter.line_segment(
            [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
            egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 80, 60)),
        );
        if (response.clicked() || response.dragged())
            && let Some(pos) = response.interact_pointer_pos()
        {
            let t = ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0) as f64 * duration;
            self.seek(t);
        }
    }

    fn camera_input(&mut self, response: &egui::Response, ui: &egui::Ui) {
        let mut cam = self.gpu.main.camera;
        if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            cam.yaw_deg = (cam.yaw_deg - d.x * 0.4).clamp(-180.0, 180.0);
            cam.target.y += d.y * 0.5;
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            let zoom = ui.input(|i| i.zoom_delta());
            cam.distance = (cam.distance * (1.0 - scroll * 0.001) / zoom).clamp(150.0, 2000.0);
        }
        self.gpu.main.camera = cam;
    }

    /// Draws the feature points and the net of the current pose over the viewport.
    fn overlays(
        &self,
        painter: &egui::Painter,
        rect: egui::Rect,
        points: &[Vec3],
        rigid: &[hypoface_core::RigidTransform],
    ) {
        let view = &self.gpu.main;
        let eye = view.eye();
        let facing = |p: Vec3| {
            let outward = (p - Vec3::new(0.0, p.y, -10.0)).normalize_or_zero();
            outward.dot((eye - p).normalize_or_zero()) > 0.05
        };
        if self.show_net
            && let Ok(frame) = self.rig.head.net.frame(points)
        {
            let net = &self.rig.head.net;
            for patch in 0..net.patches.len() {
                for side in 0..4 {
                    let mut run: Vec<egui::Pos2> = Vec::new();
                    for k in 0..=16 {
                        let p = frame.side_point(net, patch, side, k as f32 / 16.0);
                        match (facing(p), view.project(p, rect)) {
                            (true, Some(q)) => run.push(q),
                            _ => {
                                if run.len() > 1 {
                                    painter.add(egui::Shape::line(
                                        std::mem::take(&mut run),
                                        egui::Stroke::new(1.0, egui::Color32::from_rgb(255, 220, 60)),
                                    ));
                                }
                                run.clear();
                            }
                        }
                    }
                    if run.len() > 1 {
                        painter.add(egui::Shape::line(
                            run,
                            egui::Stroke::new(1.0, egui::Color32::from_rgb(255, 220, 60)),
                        ));
                    }
                }
            }
        }
        if self.show_points {
            for p in self.rig.feature_points(points, rigid).values() {
                if facing(*p)
                    && let Some(q) = view.project(*p, rect)
                {
                    painter.circle_filled(q, 2.5, egui::Color32::from_rgb(230, 40, 40));
                }
            }
        }
    }

    /// The mouth's and the face's rectangles in the viewport (points), from the neutral feature points.
    fn neutral_rects(&self, rect: egui::Rect) -> (Option<egui::Rect>, Option<egui::Rect>) {
        let fps = &self.rig.head.feature_points;
        let bbox = |names: &[&str]| -> Option<egui::Rect> {
            let pts: Vec<egui::Pos2> = names
                .iter()
                .filter_map(|n| n.parse().ok())
                .filter_map(|id| fps.get(&id))
                .filter_map(|fp| self.gpu.main.project(fp.position, rect))
                .collect();
            (!pts.is_empty()).then(|| egui::Rect::from_points(&pts))
        };
        (
            bbox(&["8.1", "8.2", "8.3", "8.4", "2.2", "2.3"]).map(|r| r.expand2(egui::vec2(4.0, 10.0))),
            bbox(&["11.1", "2.1", "10.9", "10.10", "3.5", "3.6"]),
        )
    }

    fn debug_overlay(&self, painter: &egui::Painter, rect: egui::Rect, t_ms: f64) {
        let median = crate::median(self.frame_ms.clone());
        let mut lines = vec![
            format!(
                "frame {median:.1} ms ({:.0} fps), {}",
                1000.0 / median.max(0.1),
                self.gpu.adapter
            ),
            format!(
                "t = {t_ms:.0} ms, {}",
                if self.clock.audio_driven() {
                    "audio clock"
                } else {
                    "wall clock"
                }
            ),
        ];
        if let Some(ms) = self.latency.last_ms {
            lines.push(format!(
                "Speak → first moving frame: {ms:.1} ms (speech + FAPs ready in {:.1} ms)",
                self.latency.ready_ms.unwrap_or(0.0)
            ));
        }
        if let Some(r) = self.clock.silent_reason() {
            lines.push(format!("silent: {r}"));
        }
        painter.text(
            rect.left_top() + egui::vec2(8.0, 8.0),
            egui::Align2::LEFT_TOP,
            lines.join("\n"),
            egui::FontId::monospace(12.0),
            egui::Color32::from_rgb(180, 255, 180),
        );
    }

    fn run_script(&mut self, ctx: &egui::Context, viewport: egui::Rect) {
        let Some(script) = self.script.as_mut() else { return };
        if script.started.elapsed().as_secs() > 120 {
            eprintln!("hypoface: the scripted session took over 120 s; closing");
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        let shots = script.shots.clone();
        let request = |name: &'static str| {
            let shots = shots.clone();
            ctx.request_screenshot(move |img| {
                if let Ok(mut v) = shots.lock() {
                    v.push((name.to_string(), img));
                }
            });
        };
        let have = |n: usize| shots.lock().map(|v| v.len() >= n).unwrap_or(false);
        match script.state {
            Shot::Warmup(n) if n < 10 => script.state = Shot::Warmup(n + 1),
            Shot::Warmup(_) => {
                request("neutral");
                script.state = Shot::Neutral;
            }
            Shot::Neutral => {
                if have(1) {
                    script.state = Shot::Speaking { target_ms: f64::NAN };
                    if self.performance.is_some() {
                        // A file opened with --fap: play it from the start.
                        self.seek(0.0);
                        self.clock.play();
                    } else {
                        self.speak();
                    }
                }
            }
            Shot::Speaking { target_ms } => {
                if let Some(p) = &self.performance {
                    let target = if target_ms.is_nan() {
                        widest_mouth_ms(p)
                    } else {
                        target_ms
                    };
                    script.state = Shot::Speaking { target_ms: target };
                    if self.clock.position_ms() >= target {
                        script.shot_t_ms = target;
                        script.state = Shot::Hold(0);
                        self.clock.pause();
                        self.seek(target);
                    }
                }
            }
            Shot::Hold(n) if n < 4 => script.state = Shot::Hold(n + 1),
            Shot::Hold(_) => {
                request("speech");
                script.state = Shot::Speech;
            }
            Shot::Speech => {
                if have(2) {
                    let (mouth, face) = self.neutral_rects(viewport);
                    let script = self.script.as_mut();
                    if let Some(s) = script {
                        s.mouth_rect_pt = mouth;
                        s.face_rect_pt = face;
                        s.state = Shot::Done;
                    }
                    if let Err(e) = self.write_report(ctx, viewport) {
                        eprintln!("hypoface: writing the report: {e:#}");
                    }
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            Shot::Done => {}
        }
    }

    fn write_report(&self, ctx: &egui::Context, viewport: egui::Rect) -> anyhow::Result<()> {
        let Some(s) = &self.script else { return Ok(()) };
        std::fs::create_dir_all(&s.dir).with_context(|| s.dir.display().to_string())?;
        let shots = s.shots.lock().map_err(|_| anyhow::anyhow!("screenshot lock"))?;
        for (name, img) in shots.iter() {
            let [w, h] = img.size;
            let rgba: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
            let path = s.dir.join(format!("{name}.png"));
            image::RgbaImage::from_raw(w as u32, h as u32, rgba)
                .context("screenshot size")?
                .save(&path)
                .with_context(|| path.display().to_string())?;
        }
        let ppp = ctx.pixels_per_point();
        let px = |r: Option<egui::Rect>| r.map(|r| [r.left() * ppp, r.top() * ppp, r.right() * ppp, r.bottom() * ppp]);
        let report = serde_json::json!({
            "viewport_px": px(Some(viewport)),
            "mouth_px": px(s.mouth_rect_pt),
            "face_px": px(s.face_rect_pt),
            "speech_shot_t_ms": s.shot_t_ms,
            "latency_ms": self.latency.last_ms,
            "ready_ms": self.latency.ready_ms,
            "median_frame_ms": crate::median(self.frame_ms.clone()),
            "audio_clock": self.clock.audio_driven(),
            "silent_reason": self.clock.silent_reason(),
            "adapter": self.gpu.adapter,
            "duration_ms": self.performance.as_ref().map(|p| p.duration_ms()),
            "audio_ms": self.performance.as_ref().filter(|p| p.sample_rate > 0).map(|p| {
                p.samples.len() as f64 * 1000.0 / p.sample_rate as f64
            }),
        });
        let path = s.dir.join("report.json");
        std::fs::write(&path, serde_json::to_string_pretty(&report)?).with_context(|| path.display().to_string())?;
        Ok(())
    }
}

/// The time of the widest-open mouth (largest FAP 3, open_jaw, plus lip parting) in the first 80 % of `p`.
fn widest_mouth_ms(p: &Performance) -> f64 {
    let (Some(jaw), Some(top), Some(bottom)) = (FapId::new(3), FapId::new(4), FapId::new(5)) else {
        return p.duration_ms() / 2.0;
    };
    let n = p.stream.frames.len();
    let best = p.stream.frames[..(n * 4 / 5).max(1).min(n)]
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let open = f.get(jaw).unwrap_or(0.0) + f.get(top).unwrap_or(0.0) - f.get(bottom).unwrap_or(0.0);
            (k, open)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0, |(k, _)| k);
    best as f64 * 1000.0 / p.stream.fps as f64
}

impl eframe::App for PlayerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = Instant::now();
        self.frame_ms
            .push(now.duration_since(self.last_frame).as_secs_f64() * 1e3);
        if self.frame_ms.len() > 120 {
            self.frame_ms.remove(0);
        }
        self.last_frame = now;
        // The frame drawn last time is on screen now: that closes the latency measurement.
        if self.latency.drawn
            && let Some(pressed) = self.latency.pressed.take()
        {
            self.latency.last_ms = Some(pressed.elapsed().as_secs_f64() * 1e3);
            self.latency.drawn = false;
        }
        self.poll_job(std::time::Duration::ZERO);
        // The scripted session acts where a click would: before this frame is drawn.
        self.run_script(&ui.ctx().clone(), self.viewport);
        for f in ui.input(|i| i.raw.dropped_files.clone()) {
            let path = f.path().to_path_buf();
            if path.extension().is_some_and(|e| e == "fap") {
                self.fap_path = path.display().to_string();
                self.open_fap(path, None);
            }
        }
        if !ui.ctx().egui_wants_keyboard_input() && ui.input(|i| i.key_pressed(egui::Key::Space)) {
            if self.clock.is_playing() {
                self.clock.pause();
            } else {
                self.clock.play();
            }
        }

        egui::Panel::top("controls").show(ui, |ui| {
            ui.add_space(4.0);
            self.controls(ui);
            ui.add_space(2.0);
        });
        egui::Panel::bottom("timeline").show(ui, |ui| {
            ui.add_space(4.0);
            self.transport(ui);
            self.timeline(ui);
            ui.add_space(4.0);
        });
        let mut side_px = self.gpu.side.renderer.size();
        if self.show_side {
            egui::Panel::right("side")
                .resizable(false)
                .exact_size(336.0)
                .show(ui, |ui| {
                    ui.label("Side view: lip extrusion (Fig. 11)");
                    let size = egui::vec2(320.0, 320.0);
                    let ppp = ui.ctx().pixels_per_point();
                    side_px = ((size.x * ppp) as u32, (size.y * ppp) as u32);
                    ui.image(egui::load::SizedTexture::new(self.gpu.side.texture, size));
                    ui.horizontal(|ui| {
                        if ui.button("Front").clicked() {
                            self.gpu.main.camera = front_camera();
                        }
                        if ui.button("Three-quarter").clicked() {
                            self.gpu.main.camera = RenderCamera {
                                yaw_deg: 35.0,
                                ..front_camera()
                            };
                        }
                        if ui.button("Side").clicked() {
                            self.gpu.main.camera = RenderCamera {
                                yaw_deg: 90.0,
                                ..front_camera()
                            };
                        }
                    });
                    ui.label("Drag: orbit and raise; scroll: zoom; Space: play/pause.");
                    if let Some(p) = &self.performance {
                        ui.separator();
                        ui.label(format!("{} FAP frames at {} fps", p.stream.frames.len(), p.stream.fps));
                        ui.label(egui::RichText::new(&p.title).italics());
                    }
                });
        }
        self.clock.check();
        let t_ms = self.clock.position_ms();
        let fap_frame = self.current_frame(t_ms);
        let pose = self.rig.pose(&fap_frame);
        let mut viewport = egui::Rect::NOTHING;
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE.fill(egui::Color32::from_rgb(5, 6, 10)))
            .show(ui, |ui| {
                let rect = ui.available_rect_before_wrap();
                viewport = rect;
                let ppp = ui.ctx().pixels_per_point();
                let px = ((rect.width() * ppp) as u32, (rect.height() * ppp) as u32);
                if let Err(e) = self.gpu.resize(px, side_px) {
                    self.error = Some(format!("{e:#}"));
                }
                let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
                self.camera_input(&response, ui);
                let cam = self.gpu.main.camera;
                self.gpu.set_cameras(cam, side_camera());
                ui.painter().image(
                    self.gpu.main.texture,
                    rect,
                    egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                    egui::Color32::WHITE,
                );
                match &pose {
                    Ok((points, rigid)) => {
                        let painter = ui.painter_at(rect);
                        self.overlays(&painter, rect, points, rigid);
                        if self.show_debug {
                            self.debug_overlay(&painter, rect, t_ms);
                        }
                    }
                    Err(e) => self.error = Some(format!("{e}")),
                }
            });
        if let Ok((points, rigid)) = &pose {
            if let Err(e) = self.gpu.draw(points, rigid, self.show_side) {
                self.error = Some(format!("{e:#}"));
            }
            // Moving: the face drawn now differs from the one drawn before (FAPs of the new performance).
            if self.latency.pressed.is_some()
                && self.performance.is_some()
                && self.job.is_none()
                && fap_frame != self.last_drawn
            {
                self.latency.drawn = true;
            }
        }
        self.viewport = viewport;
        self.last_drawn = fap_frame;
        // Animate while something plays or is being made; otherwise repaint on input only.
        let waiting_for_speech = self.job.is_some();
        if !waiting_for_speech && (self.clock.is_playing() || self.script.is_some() || self.latency.pressed.is_some()) {
            ui.ctx().request_repaint();
        }
    }
}
