//! Importers for timing from other engines, each into a [`Timeline`]: Amazon Polly speech marks, Azure viseme events,
//! Rhubarb Lip Sync (TSV and JSON), a CSV of time + the eight SAPI-4 parameters, and MBROLA `.pho`.

use serde::Deserialize;

use crate::{
    LipShape, LipsyncError, OCULUS_NAMES, PhonemeSpan, Timeline, WordSpan, sapi_to_mpeg4, visemes_for_phoneme,
};

fn err(format: &'static str, line: usize, field: &str, message: impl Into<String>) -> LipsyncError {
    LipsyncError::Import {
        format,
        line,
        field: field.into(),
        message: message.into(),
    }
}

fn span(symbol: &str, viseme: u8, sapi: Option<u8>, start_ms: f64, end_ms: f64, lips: Option<LipShape>) -> PhonemeSpan {
    PhonemeSpan {
        ipa: None,
        symbol: symbol.into(),
        start_ms,
        end_ms,
        viseme,
        sapi_viseme: sapi,
        oculus: OCULUS_NAMES[viseme.min(14) as usize],
        word: None,
        lips,
    }
}

/// (line, start ms, symbol, MPEG-4 viseme, SAPI viseme, explicit lips).
type Start = (usize, f64, String, u8, Option<u8>, Option<LipShape>);

/// Builds spans from (time, symbol, viseme, sapi, lips) starts: each ends at the next start, the last after `tail_ms`.
fn from_starts(format: &'static str, starts: Vec<Start>, tail_ms: f64) -> Result<Timeline, LipsyncError> {
    let mut tl = Timeline::default();
    for (k, (line, t, sym, v, sapi, lips)) in starts.iter().enumerate() {
        if let Some(prev) = k.checked_sub(1).map(|p| starts[p].1)
            && *t < prev
        {
            return Err(err(
                format,
                *line,
                "time",
                format!("{t} ms is before the previous entry ({prev} ms)"),
            ));
        }
        let end = starts.get(k + 1).map(|n| n.1).unwrap_or(t + tail_ms);
        tl.phonemes.push(span(sym, *v, *sapi, *t, end.max(*t), *lips));
    }
    tl.duration_ms = tl.phonemes.last().map(|p| p.end_ms).unwrap_or(0.0);
    Ok(tl)
}

fn finite(format: &'static str, line: usize, field: &str, v: f64) -> Result<f64, LipsyncError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(err(format, line, field, format!("{v} is not a time >= 0")))
    }
}

/// Amazon Polly speech marks: one JSON object per line, `{"time": ms, "type": "viseme"|"word"|…, "value": …}`.
/// Viseme values are Polly's en-US set `p t S T f k i r s u @ a e E o O sil`.
pub fn import_polly(text: &str) -> Result<Timeline, LipsyncError> {
    const F: &str = "Polly speech marks";
    #[derive(Deserialize)]
    struct Mark {
        time: f64,
        #[serde(rename = "type")]
        kind: String,
        value: String,
    }
    let mut starts = Vec::new();
    let mut words = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let m: Mark = serde_json::from_str(line).map_err(|e| err(F, n, "line", e.to_string()))?;
        let t = finite(F, n, "time", m.time)?;
        match m.kind.as_str() {
            "viseme" => {
                let v = match m.value.as_str() {
                    "sil" => 0,
                    "p" => 1,
                    "f" => 2,
                    "T" => 3,
                    "t" => 4,
                    "k" => 5,
                    "S" => 6,
                    "s" => 7,
                    "r" => 9,
                    "a" => 10,
                    "@" | "e" | "E" => 11,
                    "i" => 12,
                    "o" | "O" => 13,
                    "u" => 14,
                    other => {
                        return Err(err(F, n, "value", format!("{other:?} is not a Polly viseme")));
                    }
                };
                starts.push((n, t, m.value, v, None, None));
            }
            "word" => words.push(WordSpan {
                text: m.value,
                start_ms: t,
                text_position: 0,
            }),
            "sentence" | "ssml" => {}
            other => {
                return Err(err(F, n, "type", format!("{other:?} is not a speech mark type")));
            }
        }
    }
    let mut tl = from_starts(F, starts, 0.0)?;
    tl.words = words;
    Ok(tl)
}

/// Azure Speech viseme events as JSON: `[{"AudioOffset": ticks, "VisemeId": 0-21}, …]` (100-ns ticks).
pub fn import_azure(text: &str) -> Result<Timeline, LipsyncError> {
    const F: &str = "Azure viseme events";
    #[derive(Deserialize)]
    #[serde(rename_all = "PascalCase")]
    struct Ev {
        audio_offset: u64,
        viseme_id: u8,
    }
    let evs: Vec<Ev> = serde_json::from_str(text).map_err(|e| err(F, e.line(), "json", e.to_string()))?;
    let mut starts = Vec::new();
    for (k, e) in evs.iter().enumerate() {
        let v = sapi_to_mpeg4(e.viseme_id)
            .ok_or_else(|| err(F, k + 1, "VisemeId", format!("{} is not a viseme id 0-21", e.viseme_id)))?;
        starts.push((
            k + 1,
            e.audio_offset as f64 / 10_000.0,
            format!("azure{}", e.viseme_id),
            v,
            Some(e.viseme_id),
            None,
        ));
    }
    from_starts(F, starts, 0.0)
}

fn rhubarb_viseme(format: &'static str, line: usize, shape: &str) -> Result<u8, LipsyncError> {
    // A closed (P B M), B clenched (K S T…), C open (EH AE), D wide (AA), E rounded (AO ER), F puckered (UW OW W),
    // G F/V, H L, X idle.
    Ok(match shape {
        "A" => 1,
        "B" => 7,
        "C" => 11,
        "D" => 10,
        "E" => 13,
        "F" => 14,
        "G" => 2,
        "H" => 8,
        "X" => 0,
        other => {
            return Err(err(
                format,
                line,
                "value",
                format!("{other:?} is not a Rhubarb mouth shape A-H or X"),
            ));
        }
    })
}

/// Rhubarb Lip Sync TSV: `seconds<TAB>shape` per line.
pub fn import_rhubarb_tsv(text: &str) -> Result<Timeline, LipsyncError> {
    const F: &str = "Rhubarb TSV";
    let mut starts = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let mut it = line.split('\t');
        let (Some(t), Some(shape)) = (it.next(), it.next()) else {
            return Err(err(F, n, "line", "expected \"seconds<TAB>shape\""));
        };
        let t: f64 = t
            .trim()
            .parse()
            .map_err(|_| err(F, n, "time", format!("{t:?} is not a number")))?;
        let t = finite(F, n, "time", t)? * 1000.0;
        let shape = shape.trim();
        starts.push((n, t, shape.to_owned(), rhubarb_viseme(F, n, shape)?, None, None));
    }
    from_starts(F, starts, 0.0)
}

/// Rhubarb Lip Sync JSON: `{"mouthCues": [{"start": s, "end": s, "value": "A"}, …]}`.
pub fn import_rhubarb_json(text: &str) -> Result<Timeline, LipsyncError> {
    const F: &str = "Rhubarb JSON";
    #[derive(Deserialize)]
    #[serde(rename_all = "camelCase")]
    struct Doc {
        mouth_cues: Vec<Cue>,
    }
    #[derive(Deserialize)]
    struct Cue {
        start: f64,
        end: f64,
        value: String,
    }
    let d: Doc = serde_json::from_str(text).map_err(|e| err(F, e.line(), "json", e.to_string()))?;
    let mut tl = Timeline::default();
    for (k, c) in d.mouth_cues.iter().enumerate() {
        let (a, b) = (finite(F, k + 1, "start", c.start)?, finite(F, k + 1, "end", c.end)?);
        if b < a {
            return Err(err(F, k + 1, "end", "ends before it starts"));
        }
        tl.phonemes.push(span(
            &c.value,
            rhubarb_viseme(F, k + 1, &c.value)?,
            None,
            a * 1000.0,
            b * 1000.0,
            None,
        ));
    }
    tl.duration_ms = tl.phonemes.last().map(|p| p.end_ms).unwrap_or(0.0);
    Ok(tl)
}

/// CSV of time (ms) and the eight SAPI-4 parameters: `time_ms,mouth_height,mouth_width,mouth_upturn,jaw_open,
/// teeth_upper_visible,teeth_lower_visible,tongue_posn,lip_tension` (a header line is optional).
pub fn import_lip_csv(text: &str) -> Result<Timeline, LipsyncError> {
    const F: &str = "lip-shape CSV";
    let names = ["time_ms"]
        .into_iter()
        .chain(crate::LIP_PARAMETER_NAMES)
        .collect::<Vec<_>>();
    let mut starts = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || (i == 0 && line.starts_with("time")) {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != 9 {
            return Err(err(
                F,
                n,
                "line",
                format!("{} fields, expected 9 ({})", fields.len(), names.join(",")),
            ));
        }
        let t: f64 = fields[0]
            .parse()
            .map_err(|_| err(F, n, "time_ms", format!("{:?} is not a number", fields[0])))?;
        let t = finite(F, n, "time_ms", t)?;
        let mut v = [0u8; 8];
        for k in 0..8 {
            v[k] = fields[k + 1].parse::<u8>().map_err(|_| {
                err(
                    F,
                    n,
                    names[k + 1],
                    format!("{:?} is not an integer 0-255", fields[k + 1]),
                )
            })?;
        }
        let shape = LipShape::from_array(v);
        starts.push((
            n,
            t,
            "csv".to_owned(),
            if v[0] == 0 && v[3] == 0 { 0 } else { 10 },
            None,
            Some(shape),
        ));
    }
    from_starts(F, starts, 0.0)
}

/// MBROLA `.pho`: `phoneme duration_ms [position pitch]…` per line, `;` comments. SAMPA symbols shared with espeak's
/// mnemonics map through the same table.
pub fn import_mbrola(text: &str) -> Result<Timeline, LipsyncError> {
    const F: &str = "MBROLA .pho";
    let mut tl = Timeline::default();
    let mut t = 0.0;
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let line = line.split(';').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut it = line.split_whitespace();
        let (Some(sym), Some(dur)) = (it.next(), it.next()) else {
            return Err(err(
                F,
                n,
                "line",
                "expected \"phoneme duration_ms [position pitch]...\"",
            ));
        };
        let d: f64 = dur
            .parse()
            .map_err(|_| err(F, n, "duration", format!("{dur:?} is not a number")))?;
        let d = finite(F, n, "duration", d)?;
        let rest: Vec<&str> = it.collect();
        if !rest.len().is_multiple_of(2) || rest.iter().any(|x| x.parse::<f64>().is_err()) {
            return Err(err(
                F,
                n,
                "pitch",
                "pitch targets come in (position %, Hz) number pairs",
            ));
        }
        let sampa = match sym {
            "{" => "a",
            "Q" => "0",
            "@U" => "oU",
            "I@" => "i@",
            s => s,
        };
        let v = visemes_for_phoneme(sampa);
        if v.is_none() && !tl.unknown.iter().any(|u| u == sym) {
            tl.unknown.push(sym.to_owned());
        }
        let (m, s) = v.map(|v| (v.mpeg4, Some(v.sapi))).unwrap_or((0, None));
        tl.phonemes.push(span(sym, m, s, t, t + d, None));
        t += d;
    }
    tl.duration_ms = t;
    Ok(tl)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polly() {
        let t = import_polly(
            "{\"time\":0,\"type\":\"word\",\"start\":0,\"end\":3,\"value\":\"Bob\"}\n\
             {\"time\":6,\"type\":\"viseme\",\"value\":\"p\"}\n{\"time\":80,\"type\":\"viseme\",\"value\":\"a\"}\n\
             {\"time\":200,\"type\":\"viseme\",\"value\":\"sil\"}\n",
        )
        .unwrap();
        assert_eq!(t.phonemes.len(), 3);
        assert_eq!((t.phonemes[0].viseme, t.phonemes[0].end_ms), (1, 80.0));
        assert_eq!(t.words[0].text, "Bob");
        let e = import_polly(
            "{\"time\":0,\"type\":\"viseme\",\"value\":\"p\"}\n{\"time\":5,\"type\":\"viseme\",\"value\":\"Z\"}\n",
        )
        .unwrap_err();
        assert!(
            matches!(e, LipsyncError::Import { line: 2, ref field, .. } if field == "value"),
            "{e}"
        );
        assert!(matches!(
            import_polly("{oops"),
            Err(LipsyncError::Import { line: 1, .. })
        ));
    }

    #[test]
    fn azure() {
        let t = import_azure(r#"[{"AudioOffset":500000,"VisemeId":21},{"AudioOffset":1500000,"VisemeId":2},{"AudioOffset":3000000,"VisemeId":0}]"#)
            .unwrap();
        assert_eq!((t.phonemes[0].start_ms, t.phonemes[0].viseme), (50.0, 1));
        assert_eq!(t.phonemes[1].viseme, 10);
        assert!(matches!(
            import_azure(r#"[{"AudioOffset":0,"VisemeId":30}]"#),
            Err(LipsyncError::Import { line: 1, .. })
        ));
        assert!(import_azure(r#"[{"AudioOffset":10,"VisemeId":3},{"AudioOffset":5,"VisemeId":3}]"#).is_err());
    }

    #[test]
    fn rhubarb() {
        let t = import_rhubarb_tsv("0.00\tX\n0.05\tA\n0.27\tD\n0.40\tX\n").unwrap();
        assert_eq!(t.phonemes.len(), 4);
        assert_eq!(t.phonemes[1].viseme, 1);
        assert!((t.phonemes[1].end_ms - 270.0).abs() < 1e-9);
        assert!(matches!(
            import_rhubarb_tsv("0.0\tQ\n"),
            Err(LipsyncError::Import { line: 1, .. })
        ));
        assert!(matches!(
            import_rhubarb_tsv("x\tA\n"),
            Err(LipsyncError::Import { line: 1, .. })
        ));
        let j = import_rhubarb_json(
            r#"{"metadata":{"soundFile":"a.wav","duration":0.5},"mouthCues":[{"start":0.0,"end":0.1,"value":"X"},{"start":0.1,"end":0.5,"value":"G"}]}"#,
        )
        .unwrap();
        assert_eq!((j.phonemes[1].viseme, j.duration_ms), (2, 500.0));
        assert!(import_rhubarb_json(r#"{"mouthCues":[{"start":0.3,"end":0.1,"value":"A"}]}"#).is_err());
    }

    #[test]
    fn csv() {
        let t = import_lip_csv("time_ms,mouth_height,mouth_width,mouth_upturn,jaw_open,teeth_upper_visible,teeth_lower_visible,tongue_posn,lip_tension\n0,0,128,128,0,0,0,0,0\n100,243,0,153,32,0,0,0,48\n").unwrap();
        assert_eq!(t.phonemes[1].lips.unwrap().to_array(), [243, 0, 153, 32, 0, 0, 0, 48]);
        let e = import_lip_csv("0,0,128,128,0,0,0,0,300\n").unwrap_err();
        assert!(
            matches!(e, LipsyncError::Import { line: 1, ref field, .. } if field == "lip_tension"),
            "{e}"
        );
        assert!(import_lip_csv("0,1,2\n").is_err());
    }

    #[test]
    fn mbrola() {
        let t = import_mbrola("; hello\n_ 50\nh 60 0 120\n@ 70 50 130\nl 60\n@U 150 20 110 80 100\n_ 100\n").unwrap();
        assert_eq!(t.phonemes.len(), 6);
        assert_eq!(t.duration_ms, 490.0);
        assert_eq!(t.phonemes[4].viseme, 13);
        assert!(t.unknown.is_empty());
        assert!(matches!(
            import_mbrola("a x\n"),
            Err(LipsyncError::Import { line: 1, .. })
        ));
        assert!(matches!(
            import_mbrola("a 10 50\n"),
            Err(LipsyncError::Import { line: 1, .. })
        ));
    }
}
