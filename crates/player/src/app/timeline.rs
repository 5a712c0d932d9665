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

/// The span a timeline shows at first, at most (ms): a long text is paged through, not squeezed.
const DEFAULT_SPAN_MS: f64 = 4_000.0;

/// What part of the performance the timeline shows.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct TimelineView {
    /// The visible span (ms); `None`: the default, the whole text up to [`DEFAULT_SPAN_MS`].
    pub span_ms: Option<f64>,
    /// Where the visible span starts (ms).
    pub start_ms: f64,
    /// The user zoomed or panned: the view stops following the playhead until the next performance.
    pub user_moved: bool,
}

/// The timeline's fonts: phoneme symbols; viseme numbers and curve names; words; the visible span's caption.
const PHONEME_FONT: egui::FontId = egui::FontId::monospace(10.0);
const SMALL_MONO_FONT: egui::FontId = egui::FontId::monospace(9.0);
const WORD_FONT: egui::FontId = egui::FontId::proportional(12.0);
const CAPTION_FONT: egui::FontId = egui::FontId::proportional(11.0);
/// The overlays' font (`overlays.rs`).
pub(super) const OVERLAY_FONT: egui::FontId = egui::FontId::monospace(12.0);

/// The fonts and sizes the timeline and the overlays write in.
const FONTS: [egui::FontId; 5] = [PHONEME_FONT, SMALL_MONO_FONT, OVERLAY_FONT, WORD_FONT, CAPTION_FONT];

/// Rasterizes the glyphs the timeline and the overlays will need into egui's font atlas, once, before the first
/// Speak: otherwise the frame that first shows a performance also rasterizes its labels' glyphs and uploads the
/// atlas (5–6 ms on a 2-core machine, all of it added to Speak → first moving frame). epaint keeps each glyph at four
/// sub-pixel offsets (quarter pixels): the text is laid out at each of them.
pub(super) fn warm_fonts(ctx: &egui::Context) {
    let printable: String = (' '..='~').chain("–…·ʃʒθðŋɪʊəɛæɑɔʌɜː".chars()).collect();
    // The style is read before the fonts are locked: the context's lock is not re-entrant.
    let style = ctx.global_style();
    let points_per_pixel = 1.0 / ctx.pixels_per_point().max(0.1);
    let styled = [
        egui::TextStyle::Body,
        egui::TextStyle::Button,
        egui::TextStyle::Monospace,
        egui::TextStyle::Small,
    ]
    .iter()
    .filter_map(|s| style.text_styles.get(s).cloned());
    let fonts_used: Vec<egui::FontId> = FONTS.into_iter().chain(styled).collect();
    ctx.fonts_mut(|fonts| {
        for font in fonts_used {
            for quarter in 0..4u8 {
                let mut job = egui::text::LayoutJob::default();
                let format = egui::TextFormat::simple(font.clone(), egui::Color32::WHITE);
                job.append(&printable, f32::from(quarter) * 0.25 * points_per_pixel, format);
                fonts.layout_job(job);
            }
        }
    });
}

impl PlayerApp {
    /// The timeline: phoneme/viseme strip, words, FAP curves, playhead, over the visible span only (a 3-minute text
    /// costs a frame no more than a 3-second one). Click or drag to seek; scroll to zoom about the pointer; shift +
    /// scroll (or a horizontal scroll) to pan. The view pages along with the playhead.
    pub(super) fn timeline(&mut self, ui: &mut egui::Ui) {
        let Some(p) = self.performance.clone() else {
            ui.label("Nothing spoken yet.");
            return;
        };
        let duration = p.duration_ms().max(1.0);
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(ui.available_width(), 150.0), egui::Sense::click_and_drag());
        let playhead = self.clock.position_ms();
        let view = &mut self.timeline_view;
        let mut span = view
            .span_ms
            .unwrap_or(duration.min(DEFAULT_SPAN_MS))
            .clamp(200.0, duration.max(200.0));
        if response.hovered() {
            let (scroll, shift) = ui.input(|i| (i.smooth_scroll_delta, i.modifiers.shift));
            let (zoom, pan) = if shift {
                (0.0, scroll.y + scroll.x)
            } else {
                (scroll.y, scroll.x)
            };
            if zoom != 0.0 || pan != 0.0 {
                view.user_moved = true;
                let at = response
                    .hover_pos()
                    .map_or(0.5, |p| ((p.x - rect.left()) / rect.width().max(1.0)) as f64);
                let t_at = view.start_ms + at * span;
                let new_span =
                    (span * (1.0f64 - f64::from(zoom) / 400.0).clamp(0.5, 2.0)).clamp(200.0, duration.max(200.0));
                view.start_ms = t_at - at * new_span - f64::from(pan) / f64::from(rect.width().max(1.0)) * new_span;
                span = new_span;
                view.span_ms = Some(span);
            }
        }
        if !view.user_moved && (playhead < view.start_ms || playhead > view.start_ms + span) {
            // Page along: the playhead enters the new page a tenth from its left edge.
            view.start_ms = playhead - 0.1 * span;
        }
        view.start_ms = view.start_ms.clamp(0.0, (duration - span).max(0.0));
        let (t0, t1) = (view.start_ms, view.start_ms + span);
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 2.0, egui::Color32::from_gray(24));
        let x_of = |t: f64| rect.left() + ((t - t0) / span) as f32 * rect.width();
        let strip = egui::Rect::from_min_max(rect.min, egui::pos2(rect.right(), rect.top() + 34.0));
        let font = PHONEME_FONT;
        let phonemes = &p.timeline.phonemes;
        let first = phonemes.partition_point(|s| s.end_ms < t0);
        for (k, s) in phonemes
            .iter()
            .enumerate()
            .skip(first)
            .take_while(|(_, s)| s.start_ms <= t1)
        {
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
                    SMALL_MONO_FONT,
                    egui::Color32::GRAY,
                );
            }
        }
        let words = &p.timeline.words;
        let first_word = words.partition_point(|w| w.start_ms < t0).saturating_sub(1);
        for w in words[first_word..].iter().take_while(|w| w.start_ms <= t1) {
            let x = x_of(w.start_ms);
            painter.line_segment(
                [egui::pos2(x, strip.bottom()), egui::pos2(x, rect.bottom())],
                egui::Stroke::new(1.0, egui::Color32::from_gray(70)),
            );
            painter.text(
                egui::pos2(x + 2.0, strip.bottom() + 2.0),
                egui::Align2::LEFT_TOP,
                &w.text,
                WORD_FONT,
                egui::Color32::from_rgb(200, 220, 255),
            );
        }
        // FAP curves over the visible frames, each scaled to its own peak over the whole performance.
        let plot = egui::Rect::from_min_max(egui::pos2(rect.left(), strip.bottom() + 18.0), rect.max);
        let n = p.stream.frames.len();
        let fps = f64::from(p.stream.fps);
        let k0 = ((t0 * fps / 1000.0).floor() as usize).min(n);
        let k1 = ((t1 * fps / 1000.0).ceil() as usize + 1).min(n);
        let peaks = self.curve_peaks(&p);
        for (i, (fap, name, color)) in CURVES.iter().enumerate() {
            let Some(id) = FapId::new(*fap) else { continue };
            let peak = peaks[i];
            let step = ((k1 - k0) / rect.width().max(1.0) as usize).max(1);
            let pts: Vec<egui::Pos2> = (k0..k1)
                .step_by(step)
                .map(|k| {
                    let t = k as f64 * 1000.0 / fps;
                    let v = p.stream.frames[k].get(id).unwrap_or(0.0);
                    egui::pos2(x_of(t), plot.center().y - v / peak * plot.height() * 0.45)
                })
                .collect();
            painter.add(egui::Shape::line(pts, egui::Stroke::new(1.2, *color)));
            painter.text(
                egui::pos2(plot.right() - 4.0, plot.top() + 2.0 + 11.0 * i as f32),
                egui::Align2::RIGHT_TOP,
                format!("{fap} {name}"),
                SMALL_MONO_FONT,
                *color,
            );
        }
        if span < duration {
            painter.text(
                egui::pos2(rect.left() + 4.0, rect.bottom() - 4.0),
                egui::Align2::LEFT_BOTTOM,
                format!(
                    "{:.1}–{:.1} s of {:.1} s (scroll: zoom, shift+scroll: pan)",
                    t0 / 1e3,
                    t1 / 1e3,
                    duration / 1e3
                ),
                CAPTION_FONT,
                egui::Color32::GRAY,
            );
        }
        let x = x_of(playhead);
        painter.line_segment(
            [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
            egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 80, 60)),
        );
        if (response.clicked() || response.dragged())
            && let Some(pos) = response.interact_pointer_pos()
        {
            let t = t0 + ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0) as f64 * span;
            self.seek(t.clamp(0.0, duration));
        }
    }

    /// Each curve's peak over the whole performance (at least 1), computed once per performance.
    fn curve_peaks(&mut self, p: &Arc<Performance>) -> [f32; CURVES.len()] {
        if let Some((q, peaks)) = &self.curve_peaks
            && Arc::ptr_eq(q, p)
        {
            return *peaks;
        }
        let mut peaks = [1.0f32; CURVES.len()];
        for (i, (fap, _, _)) in CURVES.iter().enumerate() {
            if let Some(id) = FapId::new(*fap) {
                peaks[i] = p
                    .stream
                    .frames
                    .iter()
                    .fold(0.0f32, |m, f| m.max(f.get(id).unwrap_or(0.0).abs()))
                    .max(1.0);
            }
        }
        self.curve_peaks = Some((p.clone(), peaks));
        peaks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One frame of a bare context; whether it changed the font atlas.
    fn frame_grows_atlas(ctx: &egui::Context, draw: impl FnMut(&mut egui::Ui)) -> bool {
        let mut out = ctx.run_ui(egui::RawInput::default(), draw);
        let grew = !out.textures_delta.set.is_empty();
        // No painter takes the deltas here (egui asserts in debug builds that someone did).
        out.textures_delta.clear();
        grew
    }

    /// Labels as the timeline writes them: at fractional positions, in each of its fonts.
    fn labels(ui: &mut egui::Ui) {
        let painter = ui.painter();
        for (k, font) in FONTS.iter().enumerate() {
            for (i, text) in ["@", "aI", "3:", "tS", "19", "3 open_jaw", "harbour, dawn."]
                .iter()
                .enumerate()
            {
                let x = 10.0 + 37.37 * i as f32 + 0.13 * k as f32;
                painter.text(
                    egui::pos2(x, 20.0 * k as f32 + 0.61),
                    egui::Align2::CENTER_CENTER,
                    *text,
                    font.clone(),
                    egui::Color32::WHITE,
                );
            }
        }
    }

    #[test]
    fn after_the_warm_up_the_timelines_labels_rasterize_no_new_glyphs() {
        let ctx = egui::Context::default();
        // The first frame loads the fonts (and their atlas) in any case.
        frame_grows_atlas(&ctx, |_| {});
        assert!(
            frame_grows_atlas(&ctx, |ui| warm_fonts(ui.ctx())),
            "the warm-up adds glyphs"
        );
        assert!(
            !frame_grows_atlas(&ctx, labels),
            "labels after the warm-up needed new glyphs"
        );
        // Without the warm-up the same labels do rasterize glyphs: the test can tell.
        let cold = egui::Context::default();
        frame_grows_atlas(&cold, |_| {});
        assert!(frame_grows_atlas(&cold, labels));
    }
}
