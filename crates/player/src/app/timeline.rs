//! The timeline panel: phonemes and visemes (bilabials in red), words, and FAP curves under the playhead.

#[allow(
    unused_imports,
    reason = "each part of the window takes what it needs from the shared list"
)]
use super::*;

/// FAPs drawn as curves in the timeline.
pub(super) const CURVES: [(u8, &str, egui::Color32); 6] = [
    (3, "open_jaw", egui::Color32::from_rgb(240, 190, 60)),
    (4, "lower_t_midlip", egui::Color32::from_rgb(120, 200, 250)),
    (5, "raise_b_midlip", egui::Color32::from_rgb(250, 120, 120)),
    (6, "stretch_l_cornerlip", egui::Color32::from_rgb(140, 230, 140)),
    (16, "push_b_lip", egui::Color32::from_rgb(210, 140, 250)),
    (17, "push_t_lip", egui::Color32::from_rgb(250, 160, 210)),
];

impl PlayerApp {
    /// The timeline: phoneme/viseme strip, words, FAP curves, playhead. Click or drag to seek.
    pub(super) fn timeline(&mut self, ui: &mut egui::Ui) {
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
}
