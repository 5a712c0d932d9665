//! Text markup: SSML as espeak-ng takes it (`<speak>`, `<break>`, `<prosody rate pitch volume>`, `<emphasis>`,
//! `<say-as>`, `<mark>`, `<voice>`, `<s>`, `<p>`, `<sub>`, `<audio>`), plus one element for the face:
//! `<express name="joy" intensity="0.8">…</express>` shows an expression over the words it holds (intensity 0–1 or
//! a percentage, 1 when left out; they nest and add).
//!
//! The markup is checked here (well-formed, known elements and attributes, entities) and bad markup is an error
//! with its line and column. It then goes to espeak-ng with each face element turned into a pair of `<mark>`s, so
//! espeak-ng's sample-exact mark events give its times; `<emphasis>` gets a pair too (the brows rise a little and
//! the head nods over emphasized words). The face's marks are taken out of the timeline again; the caller's own
//! `<mark>`s stay in it.

use fap_codec::{ExpressionKind, ExpressionMix};
use hypoface_lipsync::Timeline;

use crate::Error;

const PREFIX: &str = "hypoface:";

/// Elements espeak-ng's SSML reader knows, and the face's own.
const ELEMENTS: [&str; 14] = [
    "speak", "voice", "prosody", "emphasis", "break", "say-as", "mark", "s", "p", "sub", "audio", "phoneme",
    "metadata", "express",
];

/// True when `text` is markup: its first character that is not white space is `<`.
pub fn is_markup(text: &str) -> bool {
    text.trim_start().starts_with('<')
}

/// An expression over a stretch of the speech.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExpressionSpan {
    /// Which.
    pub kind: ExpressionKind,
    /// How strong, 0–1.
    pub intensity: f32,
    /// From (ms).
    pub start_ms: f64,
    /// To (ms).
    pub end_ms: f64,
}

/// What the face's markup asks for over a timeline.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MarkupSpans {
    /// `<express>` spans.
    pub expressions: Vec<ExpressionSpan>,
    /// `<emphasis>` spans (ms).
    pub emphasis_ms: Vec<(f64, f64)>,
}

impl MarkupSpans {
    /// The expression mix at `t_ms`: each span eases in and out over `ease_ms` centred on its edges.
    pub fn mix_at(&self, t_ms: f64, ease_ms: f64) -> ExpressionMix {
        let mut m = ExpressionMix::NEUTRAL;
        let half = (ease_ms * 0.5).max(1e-6);
        for s in &self.expressions {
            let rise = smoothstep((t_ms - (s.start_ms - half)) / (2.0 * half));
            let fall = 1.0 - smoothstep((t_ms - (s.end_ms - half)) / (2.0 * half));
            let w = (rise.min(fall) as f32) * s.intensity;
            if w > 0.0 {
                m = m.plus(&ExpressionMix::single(s.kind, w));
            }
        }
        m
    }
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Checks markup and turns it into the SSML espeak-ng reads (the face's elements as `<mark>` pairs).
pub fn prepare_markup(text: &str) -> Result<String, Error> {
    let mut out = String::with_capacity(text.len() + 64);
    let mut stack: Vec<(String, usize, usize)> = Vec::new();
    let mut seen_root = false;
    let mut cur = Cursor::new(text);
    while let Some(c) = cur.peek() {
        let (line, column) = (cur.line, cur.column);
        if c == '<' {
            let start = cur.pos;
            if cur.rest().starts_with("<!--") {
                cur.skip_past("-->", "the end of the comment `-->`")?;
                continue;
            }
            if cur.rest().starts_with("<?") {
                if seen_root {
                    return Err(err(line, column, "an XML declaration may only come first"));
                }
                cur.skip_past("?>", "the end of the declaration `?>`")?;
                out.push_str(&text[start..cur.pos]);
                continue;
            }
            if cur.rest().starts_with("<!") {
                return Err(err(
                    line,
                    column,
                    "document types and CDATA are not supported in SSML here",
                ));
            }
            let tag = cur.tag()?;
            if !ELEMENTS.contains(&tag.name.as_str()) {
                return Err(err(
                    line,
                    column,
                    &format!(
                        "unknown element <{}>; expected one of {}",
                        tag.name,
                        ELEMENTS.join(", ")
                    ),
                ));
            }
            if tag.closing {
                match stack.pop() {
                    Some((open, _, _)) if open == tag.name => {}
                    Some((open, l, c)) => {
                        return Err(err(
                            line,
                            column,
                            &format!(
                                "</{}> closes <{open}> (opened at {l}:{c}); expected </{open}>",
                                tag.name
                            ),
                        ));
                    }
                    None => return Err(err(line, column, &format!("</{}> closes nothing", tag.name))),
                }
                match tag.name.as_str() {
                    "express" => push_mark(&mut out, &format!("{PREFIX}/express")),
                    "emphasis" => {
                        push_mark(&mut out, &format!("{PREFIX}/emphasis"));
                        out.push_str(&tag.to_xml());
                    }
                    _ => out.push_str(&tag.to_xml()),
                }
                continue;
            }
            if stack.is_empty() {
                if seen_root {
                    return Err(err(
                        line,
                        column,
                        "text after </speak>: one <speak> element holds everything",
                    ));
                }
                if tag.name != "speak" {
                    return Err(err(
                        line,
                        column,
                        &format!("<{}> outside <speak>; expected <speak>", tag.name),
                    ));
                }
                seen_root = true;
            } else if tag.name == "speak" {
                return Err(err(line, column, "<speak> inside <speak>"));
            }
            check_attributes(&tag, line, column)?;
            match tag.name.as_str() {
                "express" => {
                    let (kind, intensity) = express_attributes(&tag, line, column)?;
                    push_mark(&mut out, &format!("{PREFIX}express:{}:{intensity}", kind.name()));
                }
                "mark" => {
                    let name = tag.attr("name").unwrap_or_default();
                    if name.starts_with(PREFIX) {
                        return Err(err(
                            line,
                            column,
                            &format!("mark names starting {PREFIX:?} are the face's own"),
                        ));
                    }
                    push_mark(&mut out, name);
                }
                "emphasis" if !tag.self_closing => {
                    out.push_str(&tag.to_xml());
                    push_mark(&mut out, &format!("{PREFIX}emphasis"));
                }
                _ => out.push_str(&tag.to_xml()),
            }
            if !tag.self_closing {
                stack.push((tag.name, line, column));
            }
        } else if c == '&' {
            let start = cur.pos;
            cur.entity()?;
            out.push_str(&text[start..cur.pos]);
        } else {
            cur.bump();
            if stack.is_empty() && !c.is_whitespace() {
                return Err(err(line, column, "text outside <speak>…</speak>"));
            }
            out.push(c);
        }
    }
    if let Some((open, l, c)) = stack.pop() {
        return Err(err(
            l,
            c,
            &format!("<{open}> is never closed; expected </{open}> before the end"),
        ));
    }
    if !seen_root {
        return Err(err(1, 1, "no <speak> element"));
    }
    Ok(out)
}

/// Takes the face's marks out of `timeline.marks` and pairs them into spans; the caller's marks stay.
pub fn take_markup_spans(timeline: &mut Timeline) -> MarkupSpans {
    let mut spans = MarkupSpans::default();
    let mut open_express: Vec<(ExpressionKind, f32, f64)> = Vec::new();
    let mut open_emphasis: Vec<f64> = Vec::new();
    let end = timeline.duration_ms;
    timeline.marks.retain(|m| {
        let Some(rest) = m.name.strip_prefix(PREFIX) else {
            return true;
        };
        if let Some(args) = rest.strip_prefix("express:") {
            let mut it = args.split(':');
            if let (Some(kind), Some(w)) = (
                it.next().and_then(ExpressionKind::from_name),
                it.next().and_then(|w| w.parse::<f32>().ok()),
            ) {
                open_express.push((kind, w, m.time_ms));
            }
        } else if rest == "/express" {
            if let Some((kind, intensity, start_ms)) = open_express.pop() {
                spans.expressions.push(ExpressionSpan {
                    kind,
                    intensity,
                    start_ms,
                    end_ms: m.time_ms,
                });
            }
        } else if rest == "emphasis" {
            open_emphasis.push(m.time_ms);
        } else if rest == "/emphasis"
            && let Some(s) = open_emphasis.pop()
        {
            spans.emphasis_ms.push((s, m.time_ms));
        }
        false
    });
    // A span espeak-ng left open (its closing mark came after the last sound) runs to the end.
    for (kind, intensity, start_ms) in open_express {
        spans.expressions.push(ExpressionSpan {
            kind,
            intensity,
            start_ms,
            end_ms: end,
        });
    }
    spans.emphasis_ms.extend(open_emphasis.into_iter().map(|s| (s, end)));
    spans.expressions.sort_by(|a, b| a.start_ms.total_cmp(&b.start_ms));
    spans.emphasis_ms.sort_by(|a, b| a.0.total_cmp(&b.0));
    spans
}

/// Appends `<mark name="name"/>`. espeak-ng 1.51 loses a mark that follows a sentence's punctuation (`world.
/// <mark/>Yes` reports nothing), so such a mark goes just before the punctuation: at the end of the last word.
fn push_mark(out: &mut String, name: &str) {
    let mark = format!("<mark name=\"{}\"/>", name.replace('"', "&quot;"));
    let trimmed = out.trim_end_matches(char::is_whitespace);
    let punctuation_at = trimmed.trim_end_matches(['.', '!', '?', ',']).len();
    if punctuation_at < trimmed.len() {
        out.insert_str(punctuation_at, &mark);
    } else {
        out.push_str(&mark);
    }
}

fn err(line: usize, column: usize, message: &str) -> Error {
    Error::Markup {
        line,
        column,
        message: message.to_string(),
    }
}

fn check_attributes(tag: &Tag, line: usize, column: usize) -> Result<(), Error> {
    let allowed: &[&str] = match tag.name.as_str() {
        "speak" => &["version", "xmlns", "xml:lang", "xmlns:xsi", "xsi:schemaLocation"],
        "voice" => &["name", "gender", "age", "variant", "xml:lang", "languages"],
        "prosody" => &["rate", "pitch", "volume", "range", "duration", "contour"],
        "emphasis" => &["level"],
        "break" => &["time", "strength"],
        "say-as" => &["interpret-as", "format", "detail"],
        "mark" => &["name"],
        "s" | "p" => &["xml:lang"],
        "sub" => &["alias"],
        "audio" => &["src"],
        "phoneme" => &["ph", "alphabet"],
        "express" => &["name", "intensity"],
        _ => &[],
    };
    for (name, _) in &tag.attrs {
        if !allowed.contains(&name.as_str()) {
            return Err(err(
                line,
                column,
                &format!(
                    "<{}> has no attribute {name:?}; expected {}",
                    tag.name,
                    if allowed.is_empty() {
                        "none".to_string()
                    } else {
                        allowed.join(", ")
                    }
                ),
            ));
        }
    }
    if tag.name == "mark" && tag.attr("name").is_none() {
        return Err(err(line, column, "<mark> needs a name=\"…\""));
    }
    Ok(())
}

fn express_attributes(tag: &Tag, line: usize, column: usize) -> Result<(ExpressionKind, f32), Error> {
    let name = tag.attr("name").ok_or_else(|| {
        err(
            line,
            column,
            "<express> needs name=\"joy|sadness|anger|fear|disgust|surprise\"",
        )
    })?;
    let kind = ExpressionKind::from_name(name).ok_or_else(|| {
        err(
            line,
            column,
            &format!("<express name={name:?}>: expected joy, sadness, anger, fear, disgust or surprise"),
        )
    })?;
    let intensity = match tag.attr("intensity") {
        None => 1.0,
        Some(v) => {
            let v = v.trim();
            let parsed = match v.strip_suffix('%') {
                Some(p) => p.trim().parse::<f32>().map(|x| x / 100.0),
                None => v.parse::<f32>(),
            };
            match parsed {
                Ok(x) if (0.0..=1.0).contains(&x) => x,
                _ => {
                    return Err(err(
                        line,
                        column,
                        &format!("<express intensity={v:?}>: expected a number in [0, 1] or a percentage"),
                    ));
                }
            }
        }
    };
    Ok((kind, intensity))
}

struct Tag {
    name: String,
    attrs: Vec<(String, String)>,
    closing: bool,
    self_closing: bool,
}

impl Tag {
    /// The tag again, its values in double quotes (espeak-ng 1.51 misreads single-quoted ones: `name='a'` gives
    /// the mark name `a' `).
    fn to_xml(&self) -> String {
        if self.closing {
            return format!("</{}>", self.name);
        }
        let mut s = format!("<{}", self.name);
        for (n, v) in &self.attrs {
            s.push_str(&format!(" {n}=\"{}\"", v.replace('"', "&quot;")));
        }
        s.push_str(if self.self_closing { "/>" } else { ">" });
        s
    }

    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }
}

struct Cursor<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
    column: usize,
}

impl<'a> Cursor<'a> {
    fn new(text: &'a str) -> Self {
        Cursor {
            text,
            pos: 0,
            line: 1,
            column: 1,
        }
    }

    fn rest(&self) -> &'a str {
        &self.text[self.pos..]
    }

    fn peek(&self) -> Option<char> {
        self.rest().chars().next()
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        if c == '\n' {
            self.line += 1;
            self.column = 1;
        } else {
            self.column += 1;
        }
        Some(c)
    }

    fn here(&self, message: &str) -> Error {
        err(self.line, self.column, message)
    }

    fn skip_past(&mut self, end: &str, what: &str) -> Result<(), Error> {
        let (line, column) = (self.line, self.column);
        while !self.rest().starts_with(end) {
            if self.bump().is_none() {
                return Err(err(line, column, &format!("this never ends: expected {what}")));
            }
        }
        for _ in end.chars() {
            self.bump();
        }
        Ok(())
    }

    fn skip_space(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.bump();
        }
    }

    fn name(&mut self) -> String {
        let mut s = String::new();
        while let Some(c) = self.peek() {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | ':' | '.') {
                s.push(c);
                self.bump();
            } else {
                break;
            }
        }
        s
    }

    /// A tag from `<` to `>`.
    fn tag(&mut self) -> Result<Tag, Error> {
        self.bump(); // '<'
        let closing = self.peek() == Some('/');
        if closing {
            self.bump();
        }
        let name = self.name();
        if name.is_empty() {
            return Err(self.here("expected an element name after `<` (write `&lt;` for a literal `<`)"));
        }
        let mut attrs: Vec<(String, String)> = Vec::new();
        loop {
            self.skip_space();
            match self.peek() {
                None => return Err(self.here(&format!("<{name} is never closed: expected `>`"))),
                Some('>') => {
                    self.bump();
                    return Ok(Tag {
                        name,
                        attrs,
                        closing,
                        self_closing: false,
                    });
                }
                Some('/') if !closing => {
                    self.bump();
                    if self.peek() != Some('>') {
                        return Err(self.here("expected `>` after `/`"));
                    }
                    self.bump();
                    return Ok(Tag {
                        name,
                        attrs,
                        closing,
                        self_closing: true,
                    });
                }
                Some(_) if closing => return Err(self.here(&format!("expected `>` to end </{name}"))),
                Some(_) => {
                    let (line, column) = (self.line, self.column);
                    let attr = self.name();
                    if attr.is_empty() {
                        return Err(self.here(&format!("expected an attribute name or `>` in <{name}>")));
                    }
                    self.skip_space();
                    if self.peek() != Some('=') {
                        return Err(self.here(&format!("expected `=` after attribute {attr:?}")));
                    }
                    self.bump();
                    self.skip_space();
                    let quote = match self.peek() {
                        Some(q @ ('"' | '\'')) => q,
                        _ => return Err(self.here(&format!("expected a quoted value for attribute {attr:?}"))),
                    };
                    self.bump();
                    let mut value = String::new();
                    loop {
                        match self.bump() {
                            None => {
                                return Err(err(line, column, &format!("the value of {attr:?} is never closed")));
                            }
                            Some(c) if c == quote => break,
                            Some('<') => return Err(self.here("`<` inside an attribute value")),
                            Some(c) => value.push(c),
                        }
                    }
                    if attrs.iter().any(|(n, _)| *n == attr) {
                        return Err(err(line, column, &format!("attribute {attr:?} given twice")));
                    }
                    attrs.push((attr, value));
                }
            }
        }
    }

    /// An entity from `&` to `;`.
    fn entity(&mut self) -> Result<(), Error> {
        let (line, column) = (self.line, self.column);
        self.bump(); // '&'
        let mut body = String::new();
        loop {
            match self.peek() {
                Some(';') => {
                    self.bump();
                    break;
                }
                Some(c) if (c.is_alphanumeric() || c == '#') && body.len() < 12 => {
                    body.push(c);
                    self.bump();
                }
                _ => {
                    return Err(err(
                        line,
                        column,
                        "a bare `&`: expected an entity such as `&amp;`, `&lt;`, `&gt;`, `&quot;`, `&apos;` or `&#…;`",
                    ));
                }
            }
        }
        let known = matches!(body.as_str(), "amp" | "lt" | "gt" | "quot" | "apos")
            || body
                .strip_prefix("#x")
                .map(|h| u32::from_str_radix(h, 16).is_ok())
                .or_else(|| body.strip_prefix('#').map(|d| d.parse::<u32>().is_ok()))
                .unwrap_or(false);
        if known {
            Ok(())
        } else {
            Err(err(line, column, &format!("unknown entity `&{body};`")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hypoface_lipsync::Mark;

    fn error_at(text: &str) -> (usize, usize, String) {
        match prepare_markup(text) {
            Err(Error::Markup { line, column, message }) => (line, column, message),
            other => panic!("{text:?} gave {other:?}"),
        }
    }

    #[test]
    fn express_becomes_a_pair_of_marks_and_the_rest_passes_through() {
        let text = "<speak>Hello <express name='joy' intensity=\"80%\">Bob <emphasis>met</emphasis> Pam</express>\
                    <break time='200ms'/> &amp; <mark name=\"end\"/>bye. <mark name='next'/>Yes.</speak>";
        let out = prepare_markup(text).unwrap();
        // Values in double quotes; a mark after a sentence's end moves before its full stop.
        assert_eq!(
            out,
            "<speak>Hello <mark name=\"hypoface:express:joy:0.8\"/>Bob <emphasis><mark name=\"hypoface:emphasis\"/>met\
             <mark name=\"hypoface:/emphasis\"/></emphasis> Pam<mark name=\"hypoface:/express\"/>\
             <break time=\"200ms\"/> &amp; <mark name=\"end\"/>bye<mark name=\"next\"/>. Yes.</speak>"
        );
        assert!(is_markup("  <speak>x</speak>") && !is_markup("Bob <b>"));
        assert!(
            prepare_markup("<?xml version=\"1.0\"?>\n<speak><!-- c --><prosody rate=\"slow\">x</prosody></speak>")
                .is_ok()
        );
    }

    #[test]
    fn bad_markup_names_its_line_and_column() {
        assert_eq!(error_at("<speak>\n  <express name=\"glee\">x</express></speak>").0, 2);
        let (l, c, m) = error_at("<speak>\n  <express name=\"glee\">x</express></speak>");
        assert_eq!((l, c), (2, 3));
        assert!(m.contains("glee") && m.contains("joy"), "{m}");
        let (l, c, m) = error_at("<speak>Hi <prosody rate='slow'>there</speak>");
        assert_eq!((l, c), (1, 37));
        assert!(m.contains("expected </prosody>"), "{m}");
        let (l, c, m) = error_at("<speak>Hi <emphasis>there</speak");
        assert_eq!(l, 1);
        assert!(c > 25 && m.contains("never closed"), "{c} {m}");
        let (_, _, m) = error_at("<speak><bold>x</bold></speak>");
        assert!(m.contains("unknown element <bold>"), "{m}");
        let (_, _, m) = error_at("<speak>a & b</speak>");
        assert!(m.contains("bare `&`"), "{m}");
        let (_, _, m) = error_at("<speak><express name='joy' intensity='2'>x</express></speak>");
        assert!(m.contains("[0, 1]"), "{m}");
        let (_, _, m) = error_at("<speak><break tme='1s'/></speak>");
        assert!(m.contains("no attribute \"tme\""), "{m}");
        let (_, _, m) = error_at("<speak>x</speak> more");
        assert!(m.contains("outside"), "{m}");
        let (l, c, m) = error_at("<speak>\n<express name='joy'>x\n</speak>");
        assert_eq!((l, c), (3, 1));
        assert!(m.contains("closes <express>"), "{m}");
        let (_, _, m) = error_at("<express name='joy'>x</express>");
        assert!(m.contains("outside <speak>"), "{m}");
        let (_, _, m) = error_at("<speak><mark/></speak>");
        assert!(m.contains("needs a name"), "{m}");
    }

    #[test]
    fn marks_pair_into_spans_and_the_callers_marks_stay() {
        let mut t = Timeline {
            duration_ms: 2000.0,
            ..Timeline::default()
        };
        for (name, ms) in [
            ("hypoface:express:joy:0.8", 100.0),
            ("user", 150.0),
            ("hypoface:emphasis", 300.0),
            ("hypoface:/emphasis", 500.0),
            ("hypoface:express:surprise:1", 600.0),
            ("hypoface:/express", 900.0),
        ] {
            t.marks.push(Mark {
                name: name.into(),
                time_ms: ms,
            });
        }
        let s = take_markup_spans(&mut t);
        assert_eq!(t.marks.len(), 1);
        assert_eq!(t.marks[0].name, "user");
        assert_eq!(s.emphasis_ms, vec![(300.0, 500.0)]);
        assert_eq!(s.expressions.len(), 2);
        // The inner span closes first; the outer one, left open, runs to the end.
        assert_eq!(
            (s.expressions[0].kind, s.expressions[0].end_ms),
            (ExpressionKind::Joy, 2000.0)
        );
        assert_eq!(
            (
                s.expressions[1].kind,
                s.expressions[1].start_ms,
                s.expressions[1].end_ms
            ),
            (ExpressionKind::Surprise, 600.0, 900.0)
        );
        // The mix eases in about the span's edges and is full inside.
        let m = s.mix_at(750.0, 150.0);
        assert!((m.weights[0] - 0.8).abs() < 1e-6 && (m.weights[5] - 1.0).abs() < 1e-6);
        assert_eq!(s.mix_at(600.0, 150.0).weights[5], 0.5);
        assert_eq!(s.mix_at(20.0, 150.0).weights[0], 0.0);
    }
}
