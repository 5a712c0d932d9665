//! What is drawn over the 3-D view: the feature points and the hypothetical-face net of the current pose, the
//! neutral mouth and face rectangles, and the debug overlay.

#[allow(
    unused_imports,
    reason = "each part of the window takes what it needs from the shared list"
)]
use super::*;

impl PlayerApp {
    /// Draws the feature points and the net of the current pose over the viewport.
    pub(super) fn overlays(&self, painter: &egui::Painter, rect: egui::Rect, pose: &Pose) {
        let view = &self.gpu.main;
        let eye = view.eye();
        let facing = |p: Vec3| editor::facing(p, eye);
        let editing = self.editor.as_ref().filter(|e| e.active);
        if self.show_net || editing.is_some() {
            // While a point is dragged the net follows the points as edited; the binding catches up on release.
            let frame = editing.and_then(|e| e.net_frame.as_ref()).unwrap_or(pose.surfaces());
            let net = &self.face.net;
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
        if editing.is_some() {
            self.editor_overlay(painter, rect);
        } else if self.show_points {
            for p in self
                .face
                .posed_feature_points(pose)
                .into_iter()
                .flat_map(|m| m.into_values())
            {
                if facing(p)
                    && let Some(q) = view.project(p, rect)
                {
                    painter.circle_filled(q, 2.5, egui::Color32::from_rgb(230, 40, 40));
                }
            }
        }
    }

    /// The mouth's and the face's rectangles in the viewport (points), from the neutral feature points.
    pub(super) fn neutral_rects(&self, rect: egui::Rect) -> (Option<egui::Rect>, Option<egui::Rect>) {
        let fps = &self.face.feature_points;
        let bbox = |names: &[&str]| -> Option<egui::Rect> {
            let pts: Vec<egui::Pos2> = names
                .iter()
                .filter_map(|n| n.parse().ok())
                .filter_map(|id| fps.get(&id))
                .filter_map(|p| self.gpu.main.project(*p, rect))
                .collect();
            (!pts.is_empty()).then(|| egui::Rect::from_points(&pts))
        };
        (
            bbox(&["8.1", "8.2", "8.3", "8.4", "2.2", "2.3"]).map(|r| r.expand2(egui::vec2(4.0, 10.0))),
            bbox(&["11.1", "2.1", "10.9", "10.10", "3.5", "3.6"]),
        )
    }

    pub(super) fn debug_overlay(&self, painter: &egui::Painter, rect: egui::Rect, t_ms: f64) {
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
            timeline::OVERLAY_FONT,
            egui::Color32::from_rgb(180, 255, 180),
        );
    }
}
