//! The window (`hypoface play`): eframe 0.37 with the GPU deformer on eframe's own wgpu device. Type a sentence and
//! press Speak (or Enter): espeak-ng speaks it, the audio output clock drives the animation, FAPs are interpolated at
//! display rate. Around the 3-D viewport: voice and rate, play/pause/seek, a timeline of phonemes, visemes, words and
//! FAP curves under a playhead, overlays of the feature points and the hypothetical-face net, and a side view of the
//! lips. `--shots DIR` runs a scripted session for tests (screenshots, latency, then close).

mod editor;
mod overlays;
mod panels;
mod script;
mod timeline;
mod window;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc;
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use eframe::egui;
use hypoface::core::{FeaturePointId, Vec3};
use hypoface::espeak::SynthOptions;
use hypoface::fap::{LipEncoder, LipMapping, MuscleModel};
use hypoface::gpu::{HeadlessGpu, RenderCamera};
use hypoface::{ExpressionKind, ExpressionMix, Face, FapFrame, FapId, Performance, Pose, SpeakSettings};

use crate::clock::PlaybackClock;
use crate::gpu_view::{GpuView, HeadDevice, front_camera, side_camera};

use script::{Script, Shot};
pub use window::{PlayArgs, WINDOW_SENTENCE, play};

/// How long Speak waits in the UI thread for the speech before letting a later frame pick it up.
/// How much of a performance's title the side panel shows.
const TITLE_PREVIEW_CHARS: usize = 160;
/// Texts longer than this show a one-line preview in the controls until clicked: egui lays out and tessellates a text
/// field's whole text every frame, which for a 3,000-character text costs several milliseconds on a software rasterizer.
const TEXT_PREVIEW_CHARS: usize = 240;
const SPEAK_WAIT: std::time::Duration = std::time::Duration::from_millis(40);

/// A text being spoken: its sentences arrive one by one (the library's stream), the first starts playing, the
/// others are appended while it plays.
struct Job {
    started: Instant,
    rx: mpsc::Receiver<anyhow::Result<hypoface::Segment>>,
    /// Sentences to expect, and how many came.
    sentences: usize,
    received: usize,
    /// Keeps the synthesis a few seconds ahead of playback, so it does not take the CPU from the frames.
    pacer: hypoface::StreamPacer,
}

impl Drop for Job {
    fn drop(&mut self) {
        // Another text, or the window closed: the worker stops before its next sentence.
        self.pacer.close();
    }
}

/// How far ahead of playback the synthesis of a streamed text runs (ms).
const SYNTHESIS_LEAD_MS: f64 = 6000.0;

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

/// The player window's state.
pub struct PlayerApp {
    ctx: egui::Context,
    face: Arc<Face>,
    gpu: GpuView,
    clock: PlaybackClock,
    performance: Option<Arc<Performance>>,
    text: String,
    /// Whether the text field is open for editing; a long text shows a one-line preview otherwise.
    editing_text: bool,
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
    /// The expression chosen with the buttons (none: neutral), and its intensity (0–1).
    expression: Option<ExpressionKind>,
    expression_intensity: f32,
    /// The expression on the face now: it eases towards the chosen one.
    expression_shown: ExpressionMix,
    /// Re-encodes the mouth of a frame with the live expression on it.
    encoder: LipEncoder,
    /// The 3-D view's pixels per viewport pixel (1: full resolution).
    render_scale: f32,
    /// The timeline's visible span.
    timeline_view: timeline::TimelineView,
    /// The timeline curves' peaks, for the performance they were measured on.
    curve_peaks: Option<(Arc<Performance>, [f32; timeline::CURVES.len()])>,
    /// Whether the font atlas holds the glyphs the timeline needs (`timeline::warm_fonts`).
    fonts_warm: bool,
    /// `--edit-points`: the point editor.
    editor: Option<editor::PointEditor>,
    /// The scripted editing session's point and where it was, for the report.
    edit_report: Option<(FeaturePointId, Vec3)>,
    /// The scripted session's second drag and its undo: the point after the first drag, after the second, after Ctrl+Z.
    undo_report: Option<[Vec3; 3]>,
    /// Pointer events the scripted session feeds to egui (as a person's hand would), one batch per frame.
    injected: std::collections::VecDeque<Vec<egui::Event>>,
    /// Per frame (the last 120): the UI's own time before the head is drawn, and the head's draw (deform, raster,
    /// read back, upload), ms.
    stage_ms: Vec<[f64; 2]>,
}

impl PlayerApp {
    fn new(ctx: &egui::Context, device: HeadDevice, face: Arc<Face>, args: &PlayArgs) -> anyhow::Result<PlayerApp> {
        let gpu = GpuView::new(device, ctx, &face, args.msaa)?;
        let voices = match hypoface::espeak::voices() {
            // By language name (espeak-ng names its voices after their languages, with `_` for spaces).
            Ok(v) => {
                let mut v: Vec<(String, String)> = v
                    .into_iter()
                    .map(|v| {
                        (
                            v.identifier.clone(),
                            format!("{} ({})", v.name.replace('_', " "), v.languages.join(", ")),
                        )
                    })
                    .collect();
                v.sort_by_key(|a| a.1.to_lowercase());
                v
            }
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
            speaking_frame_ms: Vec::new(),
        });
        let start_expression = match &args.express {
            Some(e) => ExpressionMix::parse(e).context("--express")?,
            None => ExpressionMix::NEUTRAL,
        };
        let strongest = start_expression
            .weights
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .filter(|(_, w)| *w > 0.0);
        let encoder = LipEncoder::new(face.geometry.clone(), LipMapping::default(), MuscleModel::default())?;
        let editor = match (&args.head, args.edit_points) {
            (Some(dir), true) => Some(editor::PointEditor::open(dir)?),
            (None, true) => anyhow::bail!("--edit-points needs --head DIR (a folder `hypoface head import` wrote)"),
            _ => None,
        };
        let mut app = PlayerApp {
            ctx: ctx.clone(),
            editor,
            edit_report: None,
            undo_report: None,
            injected: Default::default(),
            expression: strongest.map(|(i, _)| ExpressionKind::ALL[i]),
            expression_intensity: strongest.map_or(0.7, |(_, w)| w),
            expression_shown: start_expression,
            encoder,
            render_scale: args.render_scale(),
            stage_ms: Vec::new(),
            timeline_view: Default::default(),
            curve_peaks: None,
            fonts_warm: false,
            clock: PlaybackClock::open(args.mute),
            performance: None,
            text: args.say.clone().unwrap_or_else(|| WINDOW_SENTENCE.to_string()),
            editing_text: false,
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
            face,
            gpu,
        };
        if let Some(f) = &args.fap {
            if is_recording(f) {
                app.open_recording(f.clone());
            } else {
                app.open_fap(f.clone(), args.wav.clone());
            }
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
            expression: ExpressionMix::NEUTRAL,
        };
        let face = self.face.geometry.clone();
        let started = Instant::now();
        // The library speaks sentence by sentence on its worker; a second thread forwards each sentence to the UI
        // and wakes it, so the first sentence plays while the rest is synthesized.
        let pacer = hypoface::StreamPacer::default();
        pacer.set_lead_ms(Some(SYNTHESIS_LEAD_MS));
        let stream = match Performance::stream_paced(&text, &settings, &face, pacer.clone()) {
            Ok(s) => s,
            Err(e) => {
                self.error = Some(format!("{e:#}"));
                return;
            }
        };
        let sentences = stream.sentence_count();
        let (tx, rx) = mpsc::channel();
        let ctx = self.ctx.clone();
        let spawned = std::thread::Builder::new()
            .name("hypoface-speak".into())
            .spawn(move || {
                for segment in stream {
                    // The receiver may be gone (the window closed, or another text spoken): stop then.
                    if tx.send(segment.map_err(anyhow::Error::from)).is_err() {
                        return;
                    }
                    ctx.request_repaint();
                }
                ctx.request_repaint();
            });
        if let Err(e) = spawned {
            self.error = Some(format!("cannot start the speech thread: {e}"));
            return;
        }
        self.latency = Latency {
            pressed: Some(started),
            ..Default::default()
        };
        self.job = Some(Job {
            started,
            rx,
            sentences,
            received: 0,
            pacer,
        });
        self.error = None;
        // A sentence takes a few ms: wait for it here, so this very frame starts playing. Longer texts keep the
        // UI responsive and arrive in a later frame.
        self.poll_job(SPEAK_WAIT);
    }

    /// Opens a `.fap` (with its `.wav`), or a recording (`.wav`, `.flac`, `.ogg`) with its transcript from a `.txt`
    /// of the same name beside it (the rough mode without one).
    fn open_file(&mut self, path: PathBuf) {
        if is_recording(&path) {
            self.open_recording(path);
        } else {
            self.open_fap(path, None);
        }
    }

    fn open_recording(&mut self, path: PathBuf) {
        let settings = SpeakSettings {
            synth: SynthOptions {
                voice: Some(self.voice.clone()),
                ..Default::default()
            },
            fps: 60.0,
            behaviour: self.behaviour,
            expression: ExpressionMix::NEUTRAL,
        };
        let result = crate::cmd_align::transcript(&path, &None, &None).and_then(|text| {
            let (rec, tl) = crate::cmd_align::recording_timeline(&path, text.as_deref(), &settings, true)?;
            let p =
                Performance::from_recording(&rec, &tl, text.as_deref().unwrap_or(""), &settings, &self.face.geometry)?;
            Ok(p)
        });
        match result {
            Ok(p) => {
                for n in &p.notes {
                    eprintln!("hypoface: {n}");
                }
                self.start(p)
            }
            Err(e) => self.error = Some(format!("{e:#}")),
        }
    }

    fn open_fap(&mut self, fap: PathBuf, wav: Option<PathBuf>) {
        let wav = wav.or_else(|| {
            let w = fap.with_extension("wav");
            w.exists().then_some(w)
        });
        match Performance::open(&fap, wav.as_deref()) {
            Ok(p) => {
                for n in &p.notes {
                    eprintln!("hypoface: {n}");
                }
                self.start(p)
            }
            Err(e) => self.error = Some(format!("{e:#}")),
        }
    }

    fn start(&mut self, p: Performance) {
        self.clock.load(&p.samples, p.sample_rate, p.duration_ms());
        self.performance = Some(Arc::new(p));
        self.timeline_view = Default::default();
    }

    fn seek(&mut self, t_ms: f64) {
        if self.clock.needs_reload()
            && let Some(p) = &self.performance
        {
            // The audio played to its end and its source is gone, or it is queued sentence by sentence (a seek
            // cannot cross sources): load all of it again as one, keep playing or paused, then seek.
            let playing = self.clock.is_playing();
            let p = p.clone();
            self.clock.load(&p.samples, p.sample_rate, p.duration_ms());
            if !playing {
                self.clock.pause();
            }
        }
        self.clock.seek(t_ms);
    }

    /// Takes the sentences that came: the first starts the performance (waiting up to `wait` for it), the others
    /// are appended to it and to the audio.
    fn poll_job(&mut self, wait: std::time::Duration) {
        loop {
            let Some(job) = &mut self.job else { return };
            let next = if job.received == 0 {
                job.rx.recv_timeout(wait)
            } else {
                job.rx.try_recv().map_err(|e| match e {
                    mpsc::TryRecvError::Empty => mpsc::RecvTimeoutError::Timeout,
                    mpsc::TryRecvError::Disconnected => mpsc::RecvTimeoutError::Disconnected,
                })
            };
            match next {
                Ok(Ok(segment)) => {
                    job.received += 1;
                    let first = job.received == 1;
                    let done = job.received >= job.sentences;
                    if first {
                        self.latency.ready_ms = Some(job.started.elapsed().as_secs_f64() * 1e3);
                        let mut p = segment.performance;
                        p.title = self.text.trim().to_string();
                        self.start(p);
                    } else if let Some(p) = &mut self.performance {
                        let (rate, samples) = (segment.performance.sample_rate, segment.performance.samples.clone());
                        let perf = Arc::make_mut(p);
                        perf.append(segment);
                        self.clock.extend(&samples, rate, perf.duration_ms());
                    }
                    if done {
                        self.job = None;
                        return;
                    }
                }
                Ok(Err(e)) => {
                    self.error = Some(format!("{e:#}"));
                    if job.received == 0 {
                        self.latency.pressed = None;
                    }
                    self.job = None;
                    return;
                }
                Err(mpsc::RecvTimeoutError::Timeout) => return,
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    if job.received < job.sentences {
                        self.error = Some("the speech worker stopped".into());
                    }
                    self.job = None;
                    return;
                }
            }
        }
    }

    /// Sentences still being synthesized: (received, expected), while a text streams in.
    fn streaming(&self) -> Option<(usize, usize)> {
        self.job.as_ref().map(|j| (j.received, j.sentences))
    }

    /// The frame at `t_ms`, with the live expression (the buttons') on it, blended with the speech as the
    /// performance's own expressions are: closures stay closed.
    fn current_frame(&self, t_ms: f64) -> FapFrame {
        let extra = &self.expression_shown;
        match &self.performance {
            Some(p) if extra.is_neutral() => p.stream.sample(t_ms),
            Some(p) => {
                let last = p.stream.frames.len().saturating_sub(1);
                let k = ((t_ms.max(0.0) * f64::from(p.stream.fps) / 1000.0).round() as usize).min(last);
                match p.frame_with_expression(k, extra, &self.encoder) {
                    Ok(Some(f)) => f,
                    _ => p.stream.sample(t_ms),
                }
            }
            None => {
                let mut f = FapFrame::new();
                f.expression = extra.to_fap();
                f
            }
        }
    }

    /// Eases the expression shown towards the one chosen (about 0.15 s), and says whether it is still moving.
    fn ease_expression(&mut self, dt_s: f64) -> bool {
        let target = match self.expression {
            Some(k) => ExpressionMix::single(k, self.expression_intensity),
            None => ExpressionMix::NEUTRAL,
        };
        let a = (dt_s / 0.15).clamp(0.0, 1.0) as f32;
        let mut moving = false;
        for (w, t) in self.expression_shown.weights.iter_mut().zip(target.weights) {
            let next = *w + (t - *w) * a;
            *w = if (next - t).abs() < 0.01 { t } else { next };
            moving |= *w != t;
        }
        moving
    }
}

impl eframe::App for PlayerApp {
    /// The panels' colour: they are drawn without a fill of their own.
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    /// The scripted session's pointer events go in as the window system's would.
    fn raw_input_hook(&mut self, _ctx: &egui::Context, raw_input: &mut egui::RawInput) {
        if let Some(events) = self.injected.pop_front() {
            raw_input.events.extend(events);
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        if !self.fonts_warm {
            timeline::warm_fonts(ui.ctx());
            self.fonts_warm = true;
        }
        let now = Instant::now();
        self.frame_ms
            .push(now.duration_since(self.last_frame).as_secs_f64() * 1e3);
        if self.frame_ms.len() > 120 {
            self.frame_ms.remove(0);
        }
        let dt_s = now.duration_since(self.last_frame).as_secs_f64();
        self.last_frame = now;
        let expression_moving = self.ease_expression(dt_s);
        // The frame drawn last time is on screen now: that closes the latency measurement.
        if self.latency.drawn
            && let Some(pressed) = self.latency.pressed.take()
        {
            self.latency.last_ms = Some(pressed.elapsed().as_secs_f64() * 1e3);
            self.latency.drawn = false;
        }
        self.poll_job(std::time::Duration::ZERO);
        self.poll_editor(&ui.ctx().clone());
        self.edit_shortcuts(&ui.ctx().clone());
        // The scripted session acts where a click would: before this frame is drawn.
        self.run_script(&ui.ctx().clone(), self.viewport);
        for f in ui.input(|i| i.raw.dropped_files.clone()) {
            let path = f.path().to_path_buf();
            if path.extension().is_some_and(|e| e == "fap") || is_recording(&path) {
                self.fap_path = path.display().to_string();
                self.open_file(path);
            }
        }
        if !ui.ctx().egui_wants_keyboard_input() && ui.input(|i| i.key_pressed(egui::Key::Space)) {
            if self.clock.is_playing() {
                self.clock.pause();
            } else {
                self.clock.play();
            }
        }

        // The panels have no fill of their own: the window is cleared to the panels' colour (`clear_color`), so a
        // software rasterizer does not shade their pixels a second time (half of egui's fragments at 1280×800).
        let panel = egui::Frame::side_top_panel(ui.style()).fill(egui::Color32::TRANSPARENT);
        egui::Panel::top("controls").frame(panel).show(ui, |ui| {
            ui.add_space(4.0);
            self.controls(ui);
            ui.add_space(2.0);
        });
        egui::Panel::bottom("timeline").frame(panel).show(ui, |ui| {
            ui.add_space(4.0);
            self.transport(ui);
            self.timeline(ui);
            ui.add_space(4.0);
        });
        let mut side_px = self.gpu.side.renderer.size();
        if self.show_side {
            egui::Panel::right("side")
                .frame(panel)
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
                    self.editor_panel(ui);
                    if let Some(p) = &self.performance {
                        ui.separator();
                        ui.label(format!("{} FAP frames at {} fps", p.stream.frames.len(), p.stream.fps));
                        // A long title's first words only: a wrapped 3,000-character label costs every frame.
                        ui.label(egui::RichText::new(panels::preview(&p.title, TITLE_PREVIEW_CHARS)).italics())
                            .on_hover_text(format!("{} characters", p.title.chars().count()));
                    }
                });
        }

        self.clock.check();
        let t_ms = self.clock.position_ms();
        if let Some(job) = &self.job {
            job.pacer.set_position_ms(t_ms);
        }
        // The editor shows the face at rest: the points are placed on the neutral face.
        let fap_frame = if self.editor.as_ref().is_some_and(|e| e.active) {
            FapFrame::new()
        } else {
            self.current_frame(t_ms)
        };
        let pose = self.face.pose(&fap_frame);
        let mut viewport = egui::Rect::NOTHING;
        // No fill: the head's image covers the whole panel (on a software rasterizer every pixel drawn twice costs).
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| {
            let rect = ui.available_rect_before_wrap();
            viewport = rect;
            let ppp = ui.ctx().pixels_per_point();
            // The 3-D view may render at a fraction of the viewport's pixels; egui scales its image up.
            let scale = ppp * self.render_scale;
            let px = ((rect.width() * scale) as u32, (rect.height() * scale) as u32);
            if let Err(e) = self.gpu.resize(px, side_px) {
                self.error = Some(format!("{e:#}"));
            }
            let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
            if !self.edit_input(ui, rect) {
                self.camera_input(&response, ui);
            }
            let cam = self.gpu.main.camera;
            self.gpu.set_cameras(cam, side_camera());
            ui.painter().image(
                self.gpu.main.texture,
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                egui::Color32::WHITE,
            );
            match &pose {
                Ok(pose) => {
                    let painter = ui.painter_at(rect);
                    self.overlays(&painter, rect, pose);
                    if self.show_debug {
                        self.debug_overlay(&painter, rect, t_ms);
                    }
                }
                Err(e) => self.error = Some(format!("{e}")),
            }
        });
        if let Ok(pose) = &pose {
            let t_draw = Instant::now();
            if let Err(e) = self.gpu.draw(pose, self.show_side) {
                self.error = Some(format!("{e:#}"));
            }
            self.stage_ms.push([
                t_draw.duration_since(now).as_secs_f64() * 1e3,
                t_draw.elapsed().as_secs_f64() * 1e3,
            ]);
            if self.stage_ms.len() > 120 {
                self.stage_ms.remove(0);
            }
            // Moving: the face drawn now differs from the one drawn before (FAPs of the new performance).
            if self.latency.pressed.is_some()
                && self.performance.is_some()
                && self.job.as_ref().is_none_or(|j| j.received > 0)
                && fap_frame != self.last_drawn
            {
                self.latency.drawn = true;
            }
        }
        self.viewport = viewport;
        self.last_drawn = fap_frame;
        // Animate while something plays or is being made; otherwise repaint on input only.
        let waiting_for_speech = self.job.as_ref().is_some_and(|j| j.received == 0);
        let animating = self.clock.is_playing()
            || self.script.is_some()
            || self.latency.pressed.is_some()
            || self.editor.as_ref().is_some_and(|e| e.binding());
        if !waiting_for_speech && (animating || expression_moving) {
            ui.ctx().request_repaint();
        }
    }
}

/// Whether a path names a recording (by its extension).
fn is_recording(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["wav", "flac", "ogg"].contains(&e.to_ascii_lowercase().as_str()))
}
