//! The controls above the viewport (text, voice, rate, file, overlays), the transport bar, and the camera's input.

#[allow(
    unused_imports,
    reason = "each part of the window takes what it needs from the shared list"
)]
use super::*;

impl PlayerApp {
    pub(super) fn controls(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let width = ui.available_width() - 420.0;
            let enter = if self.editing_text || self.text.chars().count() <= TEXT_PREVIEW_CHARS {
                let edit = ui.add(
                    egui::TextEdit::singleline(&mut self.text)
                        .id(egui::Id::unique(TEXT_FIELD_ID))
                        .hint_text("Type a sentence")
                        .desired_width(width),
                );
                if edit.lost_focus() {
                    self.editing_text = false;
                }
                edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter))
            } else {
                let shown = format!("{} ({} characters)", preview(&self.text, 90), self.text.chars().count());
                let clicked = ui
                    .add_sized(
                        [width, ui.spacing().interact_size.y],
                        egui::Button::new(egui::RichText::new(shown)).truncate(),
                    )
                    .on_hover_text("Click to edit the text")
                    .clicked();
                if clicked {
                    self.editing_text = true;
                    ui.memory_mut(|m| m.request_focus(egui::Id::unique(TEXT_FIELD_ID)));
                }
                false
            };
            // Busy until the first sentence plays; the rest streams in while it does.
            let busy = self.streaming().is_some_and(|(received, _)| received == 0);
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
            if let Some((received, sentences)) = self.streaming()
                && received > 0
            {
                // Seeking stops where the synthesis is: the timeline ends there until the rest comes.
                ui.label(format!("synthesizing: {received} of {sentences} sentences ready"));
            }
        });
        ui.horizontal(|ui| {
            ui.label(".fap or recording:");
            ui.add(egui::TextEdit::singleline(&mut self.fap_path).desired_width(360.0));
            if ui.button("Open").clicked() && !self.fap_path.trim().is_empty() {
                self.open_file(PathBuf::from(self.fap_path.trim()));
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
        ui.horizontal(|ui| {
            ui.label("expression:");
            ui.selectable_value(&mut self.expression, None, "neutral");
            for k in ExpressionKind::ALL {
                ui.selectable_value(&mut self.expression, Some(k), k.name());
            }
            ui.add(egui::Slider::new(&mut self.expression_intensity, 0.0..=1.0).text("intensity"));
        });
    }

    pub(super) fn transport(&mut self, ui: &mut egui::Ui) {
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

    pub(super) fn camera_input(&mut self, response: &egui::Response, ui: &egui::Ui) {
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
}

/// The text field's id, so that a click on the long text's preview can give it the focus.
const TEXT_FIELD_ID: &str = "hypoface-text";

/// The first `max_chars` characters of `text`, cut at a word where one is near, with an ellipsis when shortened.
pub(super) fn preview(text: &str, max_chars: usize) -> std::borrow::Cow<'_, str> {
    let Some((cut, _)) = text.char_indices().nth(max_chars) else {
        return text.into();
    };
    let head = &text[..cut];
    let head = match head.rfind(char::is_whitespace) {
        Some(space) if space >= cut / 2 => &head[..space],
        _ => head,
    };
    format!("{}…", head.trim_end()).into()
}

#[cfg(test)]
mod tests {
    use super::preview;

    #[test]
    fn a_preview_keeps_short_texts_and_cuts_long_ones_at_a_word() {
        assert_eq!(preview("Hello there.", 40), "Hello there.");
        assert_eq!(preview("one two three four", 12), "one two…");
        // No space in the second half: cut at the character, never inside one (multi-byte letters).
        assert_eq!(preview("ééééééééé", 4), "éééé…");
        assert_eq!(preview("", 4), "");
    }
}
