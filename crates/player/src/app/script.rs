//! The scripted session of `--shots DIR` (tests and benchmarks): neutral and mid-speech screenshots, the latency from
//! Speak to the first moving frame, a JSON report, then close.

#[allow(
    unused_imports,
    reason = "each part of the window takes what it needs from the shared list"
)]
use super::*;

pub(super) enum Shot {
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
    /// `--edit-points`: the drag is being fed in (the point, where it was).
    EditDrag(FeaturePointId, Vec3),
    /// Waiting for the binding after the drag, then a few frames to settle.
    EditBind(FeaturePointId, Vec3, u32),
    /// The edited screenshot requested; then the point is dragged again.
    EditPicture(FeaturePointId, Vec3),
    /// The second drag is being fed in (the point before the first, after the first); then Ctrl+Z is pressed.
    EditAgain(FeaturePointId, Vec3, Vec3),
    /// Ctrl+Z pressed (the point before, after the first drag, after the second); then Save is clicked.
    EditUndo(FeaturePointId, Vec3, Vec3, Vec3),
    /// Save clicked; waiting for the write.
    EditSave(FeaturePointId, Vec3),
}

/// The point the scripted editing session drags, and how far up (mm): the nose tip, slid up the bridge.
const EDIT_POINT: (u8, u8) = (9, 3);
const EDIT_RAISE_MM: f32 = 8.0;

/// Screenshots delivered by egui's callbacks, by name.
pub(super) type Screenshots = Arc<std::sync::Mutex<Vec<(String, Arc<egui::ColorImage>)>>>;

pub(super) struct Script {
    pub(super) dir: PathBuf,
    pub(super) state: Shot,
    pub(super) shots: Screenshots,
    pub(super) mouth_rect_pt: Option<egui::Rect>,
    pub(super) face_rect_pt: Option<egui::Rect>,
    pub(super) shot_t_ms: f64,
    pub(super) started: Instant,
    /// The frame times (ms) while it spoke, from the second frame after Speak on.
    pub(super) speaking_frame_ms: Vec<f64>,
}

impl PlayerApp {
    pub(super) fn run_script(&mut self, ctx: &egui::Context, viewport: egui::Rect) {
        let last_frame_ms = self.frame_ms.last().copied();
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
            Shot::Neutral if self.editor.is_some() => {
                if have(1) {
                    let next = self.start_edit_drag(viewport);
                    if let Some(s) = self.script.as_mut() {
                        s.state = next;
                    }
                }
            }
            Shot::EditDrag(id, before) => {
                if self.injected.is_empty() {
                    script.state = Shot::EditBind(id, before, 0);
                }
            }
            Shot::EditBind(id, before, n) => {
                let settled = self
                    .editor
                    .as_ref()
                    .is_some_and(|e| e.rebinds > 0 && !e.binding() && !e.stale);
                script.state = match (settled, n) {
                    (false, _) => Shot::EditBind(id, before, 0),
                    (true, n) if n < 4 => Shot::EditBind(id, before, n + 1),
                    (true, _) => {
                        request("edited");
                        Shot::EditPicture(id, before)
                    }
                };
            }
            Shot::EditPicture(id, before) => {
                if have(2) {
                    // Dragged once more, to be undone.
                    let first = self.edited_point(id);
                    let next = match self.start_edit_drag(viewport) {
                        Shot::EditDrag(..) => Shot::EditAgain(id, before, first),
                        other => other,
                    };
                    if let Some(s) = self.script.as_mut() {
                        s.state = next;
                    }
                }
            }
            Shot::EditAgain(id, before, first) => {
                if self.injected.is_empty() {
                    let second = self.edited_point(id);
                    let key = |pressed| egui::Event::Key {
                        key: egui::Key::Z,
                        physical_key: Some(egui::Key::Z),
                        pressed,
                        repeat: false,
                        modifiers: egui::Modifiers::COMMAND,
                    };
                    self.injected.push_back(vec![key(true)]);
                    self.injected.push_back(vec![key(false)]);
                    if let Some(s) = self.script.as_mut() {
                        s.state = Shot::EditUndo(id, before, first, second);
                    }
                }
            }
            Shot::EditUndo(id, before, first, second) => {
                if self.injected.is_empty() {
                    self.undo_report = Some([first, second, self.edited_point(id)]);
                    // Click Save where it is drawn, as a hand would.
                    let at = self.editor.as_ref().map_or(egui::Pos2::ZERO, |e| e.save_rect.center());
                    self.injected.extend(click_at(at));
                    if let Some(s) = self.script.as_mut() {
                        s.state = Shot::EditSave(id, before);
                    }
                }
            }
            Shot::EditSave(id, before) => {
                if self.injected.is_empty() && self.editor.as_ref().is_some_and(|e| !e.unsaved) {
                    if let Some(s) = self.script.as_mut() {
                        s.state = Shot::Done;
                    }
                    self.edit_report = Some((id, before));
                    if let Err(e) = self.write_report(ctx, viewport) {
                        eprintln!("hypoface: writing the report: {e:#}");
                    }
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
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
                if !target_ms.is_nan()
                    && let Some(ms) = last_frame_ms
                {
                    script.speaking_frame_ms.push(ms);
                }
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

    /// Where the editor has point `id` now (NaN without an editor).
    fn edited_point(&self, id: FeaturePointId) -> Vec3 {
        self.editor
            .as_ref()
            .and_then(|e| e.head.feature_points.get(&id).copied())
            .unwrap_or(Vec3::NAN)
    }

    /// Feeds a drag of the edited point from its dot to a spot `EDIT_RAISE_MM` above it on the screen, in pointer
    /// events over the next frames.
    fn start_edit_drag(&mut self, viewport: egui::Rect) -> Shot {
        let Ok(id) = FeaturePointId::new(EDIT_POINT.0, EDIT_POINT.1) else {
            return Shot::Done;
        };
        let before = self.edited_point(id);
        if !before.is_finite() {
            return Shot::Done;
        }
        let view = &self.gpu.main;
        let (Some(from), Some(to)) = (
            view.project(before, viewport),
            view.project(before + Vec3::new(0.0, EDIT_RAISE_MM, 0.0), viewport),
        ) else {
            return Shot::Done;
        };
        let button = |pos, pressed| egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        };
        self.injected.push_back(vec![egui::Event::PointerMoved(from)]);
        self.injected.push_back(vec![button(from, true)]);
        for k in 1..=8 {
            self.injected
                .push_back(vec![egui::Event::PointerMoved(from.lerp(to, k as f32 / 8.0))]);
        }
        self.injected.push_back(vec![button(to, false)]);
        Shot::EditDrag(id, before)
    }

    pub(super) fn write_report(&self, ctx: &egui::Context, viewport: egui::Rect) -> anyhow::Result<()> {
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
            "speaking_frames": s.speaking_frame_ms.len(),
            "speaking_frame_ms": s.speaking_frame_ms,
            "speaking_median_frame_ms": crate::median(s.speaking_frame_ms.clone()),
            "speaking_p95_frame_ms": crate::percentile(s.speaking_frame_ms.clone(), 95.0),
            "ui_ms": crate::median(self.stage_ms.iter().map(|x| x[0]).collect()),
            "head_draw_ms": crate::median(self.stage_ms.iter().map(|x| x[1]).collect()),
            "render_scale": self.render_scale,
            "triangles": self.face.mesh.triangles.len(),
            "vertices": self.face.mesh.positions.len(),
            "audio_clock": self.clock.audio_driven(),
            "silent_reason": self.clock.silent_reason(),
            "adapter": self.gpu.adapter,
            "duration_ms": self.performance.as_ref().map(|p| p.duration_ms()),
            "audio_ms": self.performance.as_ref().filter(|p| p.sample_rate > 0).map(|p| {
                p.samples.len() as f64 * 1000.0 / p.sample_rate as f64
            }),
        });
        let mut report = report;
        if let (Some((id, before)), Some(e)) = (self.edit_report, &self.editor) {
            report["edit"] = serde_json::json!({
                "point": id.to_string(),
                "before": before.to_array(),
                "after": e.head.feature_points.get(&id).map(|p| p.to_array()),
                "edited": e.head.edited.iter().map(|k| k.to_string()).collect::<Vec<_>>(),
                "rebinds": e.rebinds,
                "bind_ms": e.last_bind_ms,
                "bound": self.face.binding.report.bound,
                "unsaved": e.unsaved,
                "status": e.status,
                "undo": self.undo_report.map(|[first, second, undone]| serde_json::json!({
                    "after_first": first.to_array(),
                    "after_second": second.to_array(),
                    "after_undo": undone.to_array(),
                    "can_redo": e.can_redo(),
                })),
            });
        }
        let path = s.dir.join("report.json");
        std::fs::write(&path, serde_json::to_string_pretty(&report)?).with_context(|| path.display().to_string())?;
        Ok(())
    }
}

/// A click (move, press, release over three frames) at `at` (points).
fn click_at(at: egui::Pos2) -> [Vec<egui::Event>; 3] {
    let button = |pressed| egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    [
        vec![egui::Event::PointerMoved(at)],
        vec![button(true)],
        vec![button(false)],
    ]
}

/// The time of the widest-open mouth (largest FAP 3, open_jaw, plus lip parting) in the first 80 % of `p`, and
/// within its first 4 s (a long text's session measures its start, not minutes of it).
pub(super) fn widest_mouth_ms(p: &Performance) -> f64 {
    let (Some(jaw), Some(top), Some(bottom)) = (FapId::new(3), FapId::new(4), FapId::new(5)) else {
        return p.duration_ms() / 2.0;
    };
    let n = p.stream.frames.len();
    let four_s = (4.0 * p.stream.fps) as usize;
    let best = p.stream.frames[..(n * 4 / 5).min(four_s).max(1).min(n)]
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
