//! The streaming form of a performance: sentence after sentence synthesized and encoded on a worker thread, so a
//! player starts within one sentence's latency however long the text is.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::Receiver;
use std::thread::JoinHandle;

#[cfg(feature = "espeak")]
use fap_codec::FaceGeometry;

#[cfg(feature = "espeak")]
use crate::SpeakSettings;
use crate::{Error, Performance};

/// One sentence of a [`PerformanceStream`], ready to play.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// 0, 1, 2 … in the order of the text.
    pub index: usize,
    /// Where it starts in the whole performance (ms): the sum of the segments before it.
    pub start_ms: f64,
    /// Its first frame's index in the whole performance.
    pub first_frame: usize,
    /// Where its text starts in the whole text (characters).
    pub text_position: usize,
    /// The sentence: its audio (padded with silence to a whole number of frames, so segments join without drift),
    /// its timeline from 0 and its FAP frames, behaviour included.
    pub performance: Performance,
}

/// Segments as a worker thread (`hypoface-speech`) makes them; an iterator of results, in order. Dropping it stops
/// the worker after the sentence it is on.
#[derive(Debug)]
pub struct PerformanceStream {
    segments: Receiver<Result<Segment, Error>>,
    worker: Option<JoinHandle<()>>,
    sentences: usize,
    pacer: StreamPacer,
}

/// Paces a stream's worker by playback: with a lead set, the worker starts a sentence only while what it has made
/// is less than the lead ahead of the position the player reports, so a long text's synthesis does not take the
/// CPU from the frames it plays. Unpaced (the default) it synthesizes as fast as it can. Cloned handles share one
/// state; any thread may set it.
#[derive(Clone, Debug, Default)]
pub struct StreamPacer(Arc<PacerState>);

#[derive(Debug, Default)]
struct PacerState {
    /// f64 bits: the player's position (ms).
    position_ms: AtomicU64,
    /// f64 bits: the lead (ms); 0 means unpaced.
    lead_ms: AtomicU64,
    closed: AtomicBool,
}

impl StreamPacer {
    /// Keeps the worker at most `lead_ms` ahead of the position (`None`: unpaced).
    pub fn set_lead_ms(&self, lead_ms: Option<f64>) {
        let v = lead_ms.filter(|l| l.is_finite() && *l > 0.0).unwrap_or(0.0);
        self.0.lead_ms.store(v.to_bits(), Ordering::Relaxed);
    }

    /// Where playback is now (ms from the start of the text).
    pub fn set_position_ms(&self, t_ms: f64) {
        self.0.position_ms.store(t_ms.max(0.0).to_bits(), Ordering::Relaxed);
    }

    /// Stops the worker before its next sentence (also when it is waiting for playback).
    pub fn close(&self) {
        self.0.closed.store(true, Ordering::Relaxed);
    }

    /// Whether it was closed.
    pub fn is_closed(&self) -> bool {
        self.0.closed.load(Ordering::Relaxed)
    }

    /// Waits while a sentence starting at `start_ms` would be more than the lead ahead; `false` when closed.
    #[cfg(feature = "espeak")]
    fn wait_until_due(&self, start_ms: f64) -> bool {
        loop {
            if self.is_closed() {
                return false;
            }
            let lead = f64::from_bits(self.0.lead_ms.load(Ordering::Relaxed));
            let position = f64::from_bits(self.0.position_ms.load(Ordering::Relaxed));
            if lead <= 0.0 || start_ms - position <= lead {
                return true;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
    }
}

impl Drop for PerformanceStream {
    fn drop(&mut self) {
        self.pacer.close();
    }
}

impl PerformanceStream {
    /// How many sentences the text was split into (the segments to expect).
    pub fn sentence_count(&self) -> usize {
        self.sentences
    }

    /// The handle that paces the worker by playback ([`StreamPacer`]).
    pub fn pacer(&self) -> StreamPacer {
        self.pacer.clone()
    }

    /// Waits for every segment and joins them into one performance (the same audio and frames a player that plays
    /// the segments one after the other shows).
    pub fn join(mut self, title: &str) -> Result<Performance, Error> {
        let mut all: Option<Performance> = None;
        for s in &mut self {
            let s = s?;
            match &mut all {
                None => all = Some(s.performance),
                Some(a) => a.append(s),
            }
        }
        let mut p = all.ok_or_else(|| Error::Stream("no sentence came".into()))?;
        p.title = title.to_string();
        Ok(p)
    }
}

impl Performance {
    /// Appends the next segment of a stream to the performance made of the segments before it (a player that
    /// starts on the first segment grows its performance as the others come): audio, timeline, frames, lip shapes,
    /// expressions and markup spans, shifted to the segment's start.
    pub fn append(&mut self, s: Segment) {
        self.samples.extend_from_slice(&s.performance.samples);
        self.timeline.append(s.performance.timeline, s.text_position);
        self.stream.frames.extend(s.performance.stream.frames);
        self.lips.extend(s.performance.lips);
        self.opening_gate.extend(s.performance.opening_gate);
        self.expressions.extend(s.performance.expressions);
        let dt = s.start_ms;
        for e in s.performance.markup.expressions {
            self.markup.expressions.push(crate::ExpressionSpan {
                start_ms: e.start_ms + dt,
                end_ms: e.end_ms + dt,
                ..e
            });
        }
        let shifted = s.performance.markup.emphasis_ms.iter().map(|&(a, b)| (a + dt, b + dt));
        self.markup.emphasis_ms.extend(shifted);
    }
}

impl Iterator for PerformanceStream {
    type Item = Result<Segment, Error>;

    fn next(&mut self) -> Option<Self::Item> {
        match self.segments.recv() {
            Ok(s) => Some(s),
            Err(_) => {
                if let Some(w) = self.worker.take()
                    && w.join().is_err()
                {
                    return Some(Err(Error::Stream("the synthesis thread panicked".into())));
                }
                None
            }
        }
    }
}

/// Splits text after sentence ends (`.`, `!`, `?`, `;` followed by white space) and at line breaks; each piece keeps
/// its trailing white space, so the pieces put together are the text. Pieces of white space alone join the one
/// before.
pub fn sentences(text: &str) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    let mut start = 0;
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        let end_here = match c {
            '\n' => true,
            '.' | '!' | '?' | ';' => chars.peek().is_none_or(|(_, n)| n.is_whitespace()),
            _ => false,
        };
        if end_here {
            // Take the white space after the end with this sentence.
            let mut end = i + c.len_utf8();
            while let Some(&(j, n)) = chars.peek() {
                if !n.is_whitespace() {
                    break;
                }
                end = j + n.len_utf8();
                chars.next();
            }
            out.push(&text[start..end]);
            start = end;
        }
    }
    if start < text.len() {
        out.push(&text[start..]);
    }
    // White space alone is no sentence: it joins the one before (or the next, at the start).
    let mut merged: Vec<&str> = Vec::new();
    let mut pending_start: Option<usize> = None;
    for piece in out {
        let offset = piece.as_ptr() as usize - text.as_ptr() as usize;
        if piece.trim().is_empty() {
            match merged.last_mut() {
                Some(last) => {
                    let s = last.as_ptr() as usize - text.as_ptr() as usize;
                    *last = &text[s..offset + piece.len()];
                }
                None => pending_start = pending_start.or(Some(offset)),
            }
        } else {
            let s = pending_start.take().unwrap_or(offset);
            merged.push(&text[s..offset + piece.len()]);
        }
    }
    merged
}

#[cfg(feature = "espeak")]
impl Performance {
    /// Speaks `text` sentence by sentence on a worker thread: the first [`Segment`] arrives after one sentence's
    /// synthesis and encoding, the rest while it plays. Each sentence's behaviour is planned on that sentence.
    pub fn stream(text: &str, settings: &SpeakSettings, face: &FaceGeometry) -> Result<PerformanceStream, Error> {
        Self::stream_paced(text, settings, face, StreamPacer::default())
    }

    /// [`Performance::stream`] paced by `pacer` from its first sentence on: a lead set on it before the call holds
    /// the second sentence back already (set on [`PerformanceStream::pacer`] after [`Performance::stream`], it may
    /// come too late: the worker can have passed the first sentence by then).
    pub fn stream_paced(
        text: &str,
        settings: &SpeakSettings,
        face: &FaceGeometry,
        pacer: StreamPacer,
    ) -> Result<PerformanceStream, Error> {
        if text.trim().is_empty() {
            return Err(Error::InvalidArgument("the text is empty".into()));
        }
        // Markup is one piece: its elements may span sentences.
        let pieces: Vec<String> = if crate::is_markup(text) {
            crate::prepare_markup(text)?;
            vec![text.to_owned()]
        } else {
            sentences(text).into_iter().map(str::to_owned).collect()
        };
        let sentences = pieces.len();
        let (tx, rx) = std::sync::mpsc::channel();
        let (settings, face) = (settings.clone(), face.clone());
        let worker_pacer = pacer.clone();
        let worker = std::thread::Builder::new()
            .name("hypoface-speech".into())
            .spawn(move || {
                let (mut start_ms, mut first_frame, mut text_position) = (0.0, 0usize, 0usize);
                for (index, piece) in pieces.into_iter().enumerate() {
                    if index > 0 && !worker_pacer.wait_until_due(start_ms) {
                        return;
                    }
                    let n_chars = piece.chars().count();
                    let segment = speak_segment(&piece, &settings, &face).map(|performance| {
                        let s = Segment {
                            index,
                            start_ms,
                            first_frame,
                            text_position,
                            performance,
                        };
                        start_ms += s.performance.timeline.duration_ms;
                        first_frame += s.performance.stream.frames.len();
                        s
                    });
                    text_position += n_chars;
                    let failed = segment.is_err();
                    if tx.send(segment).is_err() || failed {
                        return;
                    }
                }
            })
            .map_err(|e| Error::Stream(format!("cannot start the synthesis thread: {e}")))?;
        Ok(PerformanceStream {
            segments: rx,
            worker: Some(worker),
            sentences,
            pacer,
        })
    }
}

/// One sentence, its audio padded with silence to a whole number of frames.
#[cfg(feature = "espeak")]
fn speak_segment(text: &str, settings: &SpeakSettings, face: &FaceGeometry) -> Result<Performance, Error> {
    let (espeak_text, mut u) = crate::performance::synthesize_text(text, settings)?;
    let rate = u.timeline.sample_rate.max(1) as f64;
    let frames = (u.samples.len() as f64 / rate * settings.fps).ceil().max(1.0);
    let padded = (frames / settings.fps * rate).round() as usize;
    u.samples.resize(padded.max(u.samples.len()), 0);
    let duration_ms = u.samples.len() as f64 * 1000.0 / rate;
    if let Some(last) = u.timeline.phonemes.last_mut() {
        last.end_ms = duration_ms;
    }
    u.timeline.duration_ms = duration_ms;
    let mut p = Performance::from_timeline(&espeak_text, u.timeline, u.samples, settings, face)?;
    p.title = text.to_string();
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sentences_split_at_ends_and_put_together_give_the_text() {
        let t = "Hello! I am hypoface, v1.2.  How are you?\nFine; thanks.";
        let s = sentences(t);
        assert_eq!(
            s,
            [
                "Hello! ",
                "I am hypoface, v1.2.  ",
                "How are you?\n",
                "Fine; ",
                "thanks."
            ]
        );
        assert_eq!(s.concat(), t);
        assert_eq!(sentences("  one. "), ["  one. "]);
        assert_eq!(sentences("no end"), ["no end"]);
        assert!(sentences("").is_empty());
    }
}
