//! `play --head DIR --edit-points`: the feature points and the net over the imported head at rest; drag a point and
//! it slides on the surface (a ray from the pointer), the net follows at once and the binding is redone on a worker
//! thread when the point is let go; Undo and Redo (Ctrl+Z, Ctrl+Shift+Z) step back and forth through the edits; Save
//! writes `DIR/head.json` (and `head.glb`). Xface's editor, with the automatic pass done first.

#[allow(
    unused_imports,
    reason = "each part of the window takes what it needs from the shared list"
)]
use super::*;

use hypoface::core::SurfaceFrame;
use hypoface::import::{ImportedHead, PointSet};

/// How near the pointer (points) must press to a point's dot to take it.
const PICK_RADIUS_PT: f32 = 10.0;

/// The point editor's state.
pub(super) struct PointEditor {
    /// The head's folder (Save writes there).
    pub(super) dir: PathBuf,
    /// The head as edited.
    pub(super) head: ImportedHead,
    /// Whether the editor is on (the face at rest, points draggable); off, the face speaks with the new binding.
    pub(super) active: bool,
    /// The point under the pointer or being dragged.
    pub(super) selected: Option<FeaturePointId>,
    /// A point is being dragged.
    pub(super) dragging: bool,
    /// The net over the points as edited, while the binding has not caught up with them.
    pub(super) net_frame: Option<SurfaceFrame<Vec3>>,
    /// A binding being made on the worker.
    rebind: Option<mpsc::Receiver<Result<(Face, f64), String>>>,
    /// Points moved since the running (or last) binding started.
    pub(super) stale: bool,
    /// Bindings finished, and the last one's time (ms).
    pub(super) rebinds: u32,
    pub(super) last_bind_ms: f64,
    /// Edits not saved yet.
    pub(super) unsaved: bool,
    /// What the editor last did, for the panel.
    pub(super) status: String,
    /// The Save button's rectangle (points), for the scripted session.
    pub(super) save_rect: egui::Rect,
    /// The points before each edit (a drag), newest last: Undo (Ctrl+Z) puts them back.
    undo: Vec<PointSet>,
    /// The points each Undo replaced, newest last: Redo (Ctrl+Shift+Z, Ctrl+Y) puts them back.
    redo: Vec<PointSet>,
    /// The points when the drag under way began.
    drag_start: Option<PointSet>,
}

/// How many edits Undo can go back.
const UNDO_DEPTH: usize = 100;

impl PointEditor {
    /// Opens the head saved in `dir`.
    pub(super) fn open(dir: &std::path::Path) -> anyhow::Result<PointEditor> {
        anyhow::ensure!(
            dir.is_dir(),
            "--edit-points edits a head folder that `hypoface head import FILE --out DIR` wrote; {} is not a folder",
            dir.display()
        );
        let head = ImportedHead::read_dir(dir).with_context(|| dir.display().to_string())?;
        Ok(PointEditor {
            dir: dir.to_path_buf(),
            head,
            active: true,
            selected: None,
            dragging: false,
            net_frame: None,
            rebind: None,
            stale: false,
            rebinds: 0,
            last_bind_ms: 0.0,
            unsaved: false,
            status: "Drag a point: it slides on the surface. Save writes head.json.".into(),
            save_rect: egui::Rect::NOTHING,
            undo: Vec::new(),
            redo: Vec::new(),
            drag_start: None,
        })
    }

    /// Whether there is an edit to undo, and one to redo.
    pub(super) fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }
    pub(super) fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// A drag begins: the points as they are now are kept for its undo.
    fn begin_edit(&mut self) {
        self.drag_start = Some(self.head.points());
    }

    /// A drag ends: if it moved anything, it can be undone (and what was undone before can no longer be redone).
    fn end_edit(&mut self) {
        if let Some(before) = self.drag_start.take()
            && before != self.head.points()
        {
            self.undo.push(before);
            if self.undo.len() > UNDO_DEPTH {
                self.undo.remove(0);
            }
            self.redo.clear();
        }
    }

    /// Undoes the last edit (`redo: false`) or redoes the last undone one; returns whether there was one. The net
    /// follows at once and the head is bound again, as after a drag.
    pub(super) fn step(&mut self, redo: bool, net: &hypoface::core::FaceNet) -> bool {
        let (from, to) = if redo {
            (&mut self.redo, &mut self.undo)
        } else {
            (&mut self.undo, &mut self.redo)
        };
        let Some(points) = from.pop() else {
            return false;
        };
        to.push(self.head.restore_points(points));
        self.stale = true;
        self.unsaved = true;
        self.net_frame = net_frame(net, &self.head);
        self.status = format!(
            "{} ({} edited; {} to undo, {} to redo)",
            if redo { "redone" } else { "undone" },
            self.head.edited.len(),
            self.undo.len(),
            self.redo.len()
        );
        true
    }

    /// Whether a binding is being made.
    pub(super) fn binding(&self) -> bool {
        self.rebind.is_some()
    }

    /// Starts binding the head as edited on a worker thread.
    fn start_rebind(&mut self, ctx: &egui::Context) {
        let head = self.head.clone();
        let (tx, rx) = mpsc::channel();
        let ctx = ctx.clone();
        let spawned = std::thread::Builder::new()
            .name("hypoface-rebind".into())
            .spawn(move || {
                let t = Instant::now();
                let face = Face::from_imported(&head)
                    .map(|f| (f, t.elapsed().as_secs_f64() * 1e3))
                    .map_err(|e| format!("{e}"));
                let _ = tx.send(face);
                ctx.request_repaint();
            });
        match spawned {
            Ok(_) => {
                self.rebind = Some(rx);
                self.stale = false;
                self.status = "binding…".into();
            }
            Err(e) => self.status = format!("cannot start the binding thread: {e}"),
        }
    }

    /// Writes the head's folder.
    pub(super) fn save(&mut self) {
        match self.head.write_dir(&self.dir) {
            Ok(()) => {
                self.unsaved = false;
                self.status = format!(
                    "saved {} ({} points edited)",
                    self.dir.join(hypoface::import::HEAD_JSON).display(),
                    self.head.edited.len()
                );
            }
            Err(e) => self.status = format!("saving: {e}"),
        }
    }
}

impl PlayerApp {
    /// The editor's part of a frame, before the head is drawn: takes a finished binding, starts the next.
    pub(super) fn poll_editor(&mut self, ctx: &egui::Context) {
        let Some(editor) = self.editor.as_mut() else { return };
        let done = match &editor.rebind {
            Some(rx) => match rx.try_recv() {
                Ok(r) => Some(r),
                Err(mpsc::TryRecvError::Empty) => None,
                Err(mpsc::TryRecvError::Disconnected) => Some(Err("the binding thread stopped".into())),
            },
            None => None,
        };
        if let Some(result) = done {
            editor.rebind = None;
            match result {
                Ok((face, ms)) => {
                    editor.rebinds += 1;
                    editor.last_bind_ms = ms;
                    editor.status = format!(
                        "bound {} of {} vertices in {ms:.0} ms",
                        face.binding.report.bound,
                        face.mesh.positions.len()
                    );
                    let face = Arc::new(face);
                    match self.gpu.rebind(&face) {
                        Ok(()) => {
                            if let Ok(encoder) =
                                LipEncoder::new(face.geometry.clone(), LipMapping::default(), MuscleModel::default())
                            {
                                self.encoder = encoder;
                            }
                            self.face = face;
                        }
                        Err(e) => editor.status = format!("{e:#}"),
                    }
                    if !editor.stale {
                        editor.net_frame = None;
                    }
                }
                Err(e) => editor.status = format!("binding: {e}"),
            }
        }
        if editor.stale && !editor.dragging && editor.rebind.is_none() {
            editor.start_rebind(ctx);
        }
    }

    /// Pointer input on the 3-D view while editing: press on a point takes it, dragging slides it on the surface
    /// (a ray from the pointer), release lets it go and re-binds. Returns whether the editor took the pointer (the
    /// camera then stays put).
    pub(super) fn edit_input(&mut self, ui: &egui::Ui, rect: egui::Rect) -> bool {
        let Some(editor) = self.editor.as_mut().filter(|e| e.active) else {
            return false;
        };
        let (pos, pressed, down, released) = ui.input(|i| {
            (
                i.pointer.latest_pos(),
                i.pointer.primary_pressed(),
                i.pointer.primary_down(),
                i.pointer.primary_released(),
            )
        });
        let view = &self.gpu.main;
        if !editor.dragging {
            // The point under the pointer (the nearest dot within reach, of those facing the camera).
            editor.selected = pos.filter(|p| rect.contains(*p)).and_then(|p| {
                let eye = view.eye();
                editor
                    .head
                    .feature_points
                    .iter()
                    .filter(|(_, q)| facing(**q, eye))
                    .filter_map(|(id, q)| Some((*id, view.project(*q, rect)?.distance(p))))
                    .filter(|(_, d)| *d <= PICK_RADIUS_PT)
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(id, _)| id)
            });
            if pressed && editor.selected.is_some() {
                editor.dragging = true;
                editor.begin_edit();
            }
        }
        if !editor.dragging {
            return false;
        }
        if let (Some(id), Some(p)) = (editor.selected, pos)
            && let Some((origin, direction)) = view.ray(p, rect)
            && let Some(hit) = editor.head.ray_hit(origin, direction)
            && editor.head.feature_points.get(&id) != Some(&hit)
        {
            match editor.head.set_point(id, hit) {
                Ok(()) => {
                    editor.stale = true;
                    editor.unsaved = true;
                    editor.net_frame = net_frame(&self.face.net, &editor.head);
                    editor.status = format!("{id} at ({:.1}, {:.1}, {:.1}) mm", hit.x, hit.y, hit.z);
                }
                Err(e) => editor.status = format!("{e}"),
            }
        }
        if released || !down {
            editor.dragging = false;
            editor.end_edit();
        }
        true
    }

    /// Ctrl+Z undoes the last edit, Ctrl+Shift+Z or Ctrl+Y redoes it (not while a point is being dragged).
    pub(super) fn edit_shortcuts(&mut self, ctx: &egui::Context) {
        let Some(editor) = self.editor.as_mut().filter(|e| e.active && !e.dragging) else {
            return;
        };
        let redo_keys = [
            egui::KeyboardShortcut::new(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z),
            egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::Y),
        ];
        // The more specific shortcut (with Shift) first: consuming Ctrl+Z would take Ctrl+Shift+Z too.
        let redo = ctx.input_mut(|i| redo_keys.iter().any(|k| i.consume_shortcut(k)));
        let undo = !redo
            && ctx.input_mut(|i| {
                i.consume_shortcut(&egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::Z))
            });
        if redo || undo {
            editor.step(redo, &self.face.net);
        }
    }

    /// The editor's points over the viewport: every point at rest, the one under the pointer larger, with its id.
    pub(super) fn editor_overlay(&self, painter: &egui::Painter, rect: egui::Rect) {
        let Some(editor) = self.editor.as_ref().filter(|e| e.active) else {
            return;
        };
        let view = &self.gpu.main;
        let eye = view.eye();
        for (id, p) in &editor.head.feature_points {
            if !facing(*p, eye) {
                continue;
            }
            let Some(q) = view.project(*p, rect) else { continue };
            let edited = editor.head.edited.contains(id);
            let missing = editor.head.missing.contains(id);
            let colour = if edited {
                egui::Color32::from_rgb(60, 200, 255)
            } else if missing {
                egui::Color32::from_rgb(200, 200, 200)
            } else {
                let [r, g, b] = hypoface_render::confidence_rgb(editor.head.confidence.get(id).copied().unwrap_or(0.0));
                egui::Color32::from_rgb(r, g, b)
            };
            if editor.selected == Some(*id) {
                painter.circle_stroke(q, 6.0, egui::Stroke::new(2.0, egui::Color32::WHITE));
                painter.text(
                    q + egui::vec2(8.0, -8.0),
                    egui::Align2::LEFT_BOTTOM,
                    id.to_string(),
                    timeline::OVERLAY_FONT,
                    egui::Color32::WHITE,
                );
            }
            painter.circle_filled(q, 3.0, colour);
        }
    }

    /// The editor's panel: what is selected, Save, the binding's state.
    pub(super) fn editor_panel(&mut self, ui: &mut egui::Ui) {
        let Some(editor) = self.editor.as_mut() else { return };
        ui.separator();
        ui.checkbox(&mut editor.active, "Edit points (the face at rest)");
        // One line whether or not a point is under the pointer, so that the buttons below stay put.
        let line = match editor.selected {
            Some(id) => {
                let c = editor.head.confidence.get(&id).copied().unwrap_or(0.0);
                let how = if editor.head.edited.contains(&id) {
                    "placed by hand"
                } else if editor.head.missing.contains(&id) {
                    "missing: estimated"
                } else {
                    "found"
                };
                format!("{id}: {how}, confidence {c:.2}")
            }
            None => "no point under the pointer".into(),
        };
        ui.label(line);
        let net = &self.face.net;
        ui.horizontal(|ui| {
            let save = ui.add_enabled(editor.unsaved, egui::Button::new("Save"));
            editor.save_rect = save.rect;
            if save.clicked() {
                editor.save();
            }
            let (undo, redo) = (editor.can_undo(), editor.can_redo());
            if ui
                .add_enabled(undo, egui::Button::new("Undo"))
                .on_hover_text("Ctrl+Z")
                .clicked()
            {
                editor.step(false, net);
            }
            if ui
                .add_enabled(redo, egui::Button::new("Redo"))
                .on_hover_text("Ctrl+Shift+Z")
                .clicked()
            {
                editor.step(true, net);
            }
            ui.label(format!("{} edited", editor.head.edited.len()));
        });
        ui.label(egui::RichText::new(&editor.status).small());
        ui.label(
            egui::RichText::new(
                "found: green (confidence ≥ 0.8), amber (over 0.5), white (0.5: not measured), red (under 0.5: check \
                 it); grey: estimated, blue: placed by hand",
            )
            .small()
            .weak(),
        );
        ui.label(
            egui::RichText::new(format!(
                "{} found points under {} to check",
                editor.head.points_to_check().len(),
                hypoface::import::CHECK_BELOW_CONFIDENCE
            ))
            .small(),
        );
        if !editor.head.confidence_calibrated() {
            ui.label(
                egui::RichText::new(format!(
                    "fitted {:.2} mm off (the confidences were measured within {} mm): likely too high",
                    editor.head.fit_median_mm,
                    hypoface::import::CALIBRATED_FIT_MM
                ))
                .small(),
            );
        }
    }
}

/// The net over the head's points as they are (drawn while the binding catches up with them).
fn net_frame(net: &hypoface::core::FaceNet, head: &ImportedHead) -> Option<SurfaceFrame<Vec3>> {
    let map: std::collections::HashMap<FeaturePointId, Vec3> =
        head.feature_points.iter().map(|(k, v)| (*k, *v)).collect();
    net.positions_from_map(&map)
        .ok()
        .and_then(|points| net.frame(&points).ok())
}

/// Whether a point on the head faces the camera at `eye` (its outward direction from the head's axis).
pub(super) fn facing(p: Vec3, eye: Vec3) -> bool {
    let outward = (p - Vec3::new(0.0, p.y, -10.0)).normalize_or_zero();
    outward.dot((eye - p).normalize_or_zero()) > 0.05
}
