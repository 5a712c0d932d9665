//! The ASCII `.fap` file: reader (strict and lenient) and writer.
//!
//! Grammar (whitespace-separated tokens; lines whose first non-blank character is `#` are comments):
//! ```text
//! header    := version name… fps nframes        (fps and nframes are the last two tokens; the name may have spaces)
//! frame     := maskline valueline
//! maskline  := 68 flags 0/1, FAP 1 first        (Greta writes a 69th: the lenient reader drops it)
//! valueline := frameno [v1 v2 blend def] [e1 i1 e2 i2 init_face def] value(k) for each masked k in 3..68
//! ```

use std::io::Read as _;
use std::path::Path;

use serde::Serialize;

use crate::{Expression, FAP_COUNT, FapError, FapFrame, FapId, FapStream, Viseme};

/// How forgiving the reader is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ReadMode {
    /// The standard grammar: the first deviation is an error with its line and column.
    Strict,
    /// Reads what real tools write (69 mask flags, 1-based or irregular frame numbers, a wrong frame count, odd
    /// versions, stray tokens, out-of-range viseme fields) and lists every repair.
    #[default]
    Lenient,
}

/// Reader limits and mode.
#[derive(Clone, Copy, Debug)]
pub struct ReadOptions {
    /// Strict or lenient.
    pub mode: ReadMode,
    /// Frames at most.
    pub max_frames: usize,
    /// Bytes in one line at most.
    pub max_line_bytes: usize,
    /// Bytes in a file at most ([`read_fap_file`]).
    pub max_file_bytes: u64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            mode: ReadMode::Lenient,
            max_frames: 1_000_000,
            max_line_bytes: 64 * 1024,
            max_file_bytes: 512 * 1024 * 1024,
        }
    }
}

impl ReadOptions {
    /// Strict mode with default limits.
    pub fn strict() -> Self {
        ReadOptions {
            mode: ReadMode::Strict,
            ..Default::default()
        }
    }
}

/// A note from the reader: something repaired (lenient mode) or flagged (a value outside its FAP's default range, a
/// negative unidirectional FAP).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ReadNote {
    /// 1-based line.
    pub line: usize,
    /// What.
    pub message: String,
}

/// What the reader returns.
#[derive(Clone, Debug, PartialEq)]
pub struct FapRead {
    /// The frames.
    pub stream: FapStream,
    /// Repairs made (always empty in strict mode).
    pub repairs: Vec<ReadNote>,
    /// Values flagged but kept.
    pub warnings: Vec<ReadNote>,
}

struct Tok<'a> {
    text: &'a str,
    column: usize,
}

fn tokens(line: &str) -> Vec<Tok<'_>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices() {
        if c.is_whitespace() {
            if let Some(s) = start.take() {
                out.push(Tok {
                    text: &line[s..i],
                    column: s + 1,
                });
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push(Tok {
            text: &line[s..],
            column: s + 1,
        });
    }
    out
}

struct Reader<'a> {
    opts: ReadOptions,
    lines: std::iter::Enumerate<std::str::Split<'a, char>>,
    repairs: Vec<ReadNote>,
    warnings: Vec<ReadNote>,
}

impl<'a> Reader<'a> {
    fn strict(&self) -> bool {
        self.opts.mode == ReadMode::Strict
    }

    fn err(line: usize, column: usize, message: impl Into<String>) -> FapError {
        FapError::Parse {
            line,
            column,
            message: message.into(),
        }
    }

    /// Strict: an error. Lenient: a repair note.
    fn deviation(&mut self, line: usize, column: usize, message: String) -> Result<(), FapError> {
        if self.strict() {
            Err(Self::err(line, column, message))
        } else {
            self.repairs.push(ReadNote { line, message });
            Ok(())
        }
    }

    /// The next line that is neither blank nor a comment: (1-based number, tokens).
    fn next_line(&mut self) -> Result<Option<(usize, Vec<Tok<'a>>)>, FapError> {
        for (i, raw) in self.lines.by_ref() {
            let n = i + 1;
            if raw.len() > self.opts.max_line_bytes {
                return Err(FapError::Limit {
                    line: n,
                    column: self.opts.max_line_bytes + 1,
                    message: format!("line longer than {} bytes", self.opts.max_line_bytes),
                });
            }
            let line = raw.strip_suffix('\r').unwrap_or(raw);
            let trimmed = line.trim_start();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            return Ok(Some((n, tokens(line))));
        }
        Ok(None)
    }
}

fn parse_int(t: &Tok<'_>, line: usize, what: &str) -> Result<i64, FapError> {
    t.text.parse::<i64>().map_err(|_| {
        Reader::err(
            line,
            t.column,
            format!("expected an integer {what}, found {:?}", t.text),
        )
    })
}

fn parse_value(t: &Tok<'_>, line: usize, what: &str) -> Result<f32, FapError> {
    let v = t.text.parse::<f64>().map_err(|_| {
        Reader::err(
            line,
            t.column,
            format!("expected a number for {what}, found {:?}", t.text),
        )
    })?;
    let v32 = v as f32;
    if !v32.is_finite() {
        return Err(Reader::err(
            line,
            t.column,
            format!("{what} {:?} is not a finite number", t.text),
        ));
    }
    Ok(v32)
}

/// Reads `.fap` text.
pub fn read_fap_str(text: &str, opts: &ReadOptions) -> Result<FapRead, FapError> {
    let mut r = Reader {
        opts: *opts,
        lines: text.split('\n').enumerate(),
        repairs: Vec::new(),
        warnings: Vec::new(),
    };

    // Header.
    let Some((hl, head)) = r.next_line()? else {
        return Err(Reader::err(
            1,
            1,
            "empty file: expected the header \"version name fps nframes\"",
        ));
    };
    if head.len() < 3 {
        let col = head.last().map(|t| t.column + t.text.len()).unwrap_or(1);
        return Err(Reader::err(
            hl,
            col,
            format!(
                "header has {} tokens: expected \"version name fps nframes\"",
                head.len()
            ),
        ));
    }
    let version_tok = &head[0];
    let version: f64 = version_tok.text.parse().map_err(|_| {
        Reader::err(
            hl,
            version_tok.column,
            format!("expected a version number, found {:?}", version_tok.text),
        )
    })?;
    if !["2.0", "2.1", "2.2"]
        .iter()
        .any(|v| v.parse::<f64>().ok() == Some(version))
    {
        r.deviation(
            hl,
            version_tok.column,
            format!("version {} is not 2.0, 2.1 or 2.2", version_tok.text),
        )?;
    }
    let fps_tok = &head[head.len() - 2];
    let count_tok = &head[head.len() - 1];
    let fps = parse_value(fps_tok, hl, "the frame rate")?;
    if fps <= 0.0 {
        return Err(Reader::err(
            hl,
            fps_tok.column,
            format!("frame rate {} is not positive", fps_tok.text),
        ));
    }
    let declared = parse_int(count_tok, hl, "frame count")?;
    if declared < 0 {
        return Err(Reader::err(hl, count_tok.column, "frame count is negative"));
    }
    let name = head[1..head.len() - 2]
        .iter()
        .map(|t| t.text)
        .collect::<Vec<_>>()
        .join(" ");
    let mut stream = FapStream {
        version: version_tok.text.to_owned(),
        name,
        fps,
        frames: Vec::with_capacity((declared as usize).min(opts.max_frames).min(100_000)),
    };

    let mut prev_frameno: Option<i64> = None;
    while let Some((ml, mask)) = r.next_line()? {
        if stream.frames.len() >= opts.max_frames {
            return Err(FapError::Limit {
                line: ml,
                column: 1,
                message: format!("more than {} frames", opts.max_frames),
            });
        }
        let fi = stream.frames.len();
        // Mask line.
        let mut flags = [false; FAP_COUNT];
        match mask.len() {
            FAP_COUNT => {}
            69 => {
                let extra = &mask[FAP_COUNT];
                r.deviation(
                    ml,
                    extra.column,
                    "69 mask flags (as Greta writes): the 69th is ignored".into(),
                )?;
            }
            n => {
                let col = mask
                    .get(FAP_COUNT)
                    .map(|t| t.column)
                    .unwrap_or_else(|| mask.last().map(|t| t.column + t.text.len()).unwrap_or(1));
                return Err(Reader::err(
                    ml,
                    col,
                    format!("frame {fi}: mask line has {n} flags, expected 68"),
                ));
            }
        }
        for (k, t) in mask.iter().take(FAP_COUNT).enumerate() {
            flags[k] = match t.text {
                "0" => false,
                "1" => true,
                other => {
                    let v = parse_int(t, ml, "mask flag (0 or 1)")?;
                    r.deviation(
                        ml,
                        t.column,
                        format!("mask flag {other:?} for FAP {} read as {}", k + 1, v != 0),
                    )?;
                    v != 0
                }
            };
        }
        // Value line.
        let Some((vl, vals)) = r.next_line()? else {
            return Err(Reader::err(
                ml,
                1,
                format!("frame {fi}: the mask line has no value line after it"),
            ));
        };
        let expected = 1 + flags[0] as usize * 4 + flags[1] as usize * 6 + flags[2..].iter().filter(|f| **f).count();
        if vals.len() < expected {
            let col = vals.last().map(|t| t.column + t.text.len()).unwrap_or(1);
            return Err(Reader::err(
                vl,
                col,
                format!(
                    "frame {fi}: {} values, the mask on line {ml} asks for {expected} (frame number included)",
                    vals.len()
                ),
            ));
        }
        if vals.len() > expected {
            r.deviation(
                vl,
                vals[expected].column,
                format!(
                    "frame {fi}: {} tokens after the {expected} the mask asks for are ignored",
                    vals.len() - expected
                ),
            )?;
        }
        let frameno = parse_int(&vals[0], vl, "frame number")?;
        match prev_frameno {
            None if frameno == 0 || frameno == 1 => {}
            None => r.deviation(
                vl,
                vals[0].column,
                format!("first frame is numbered {frameno}, expected 0 or 1"),
            )?,
            Some(p) if frameno == p + 1 => {}
            Some(p) if frameno >= p => r.deviation(
                vl,
                vals[0].column,
                format!("frame number {frameno} after {p}: renumbered"),
            )?,
            Some(p) => {
                return Err(Reader::err(
                    vl,
                    vals[0].column,
                    format!("frame number {frameno} after {p}: frames go backwards"),
                ));
            }
        }
        prev_frameno = Some(frameno);

        let mut frame = FapFrame::new();
        let mut it = vals[1..expected].iter();
        let mut small = |r: &mut Reader<'_>, what: &str, max: i64| -> Result<u8, FapError> {
            let Some(t) = it.next() else {
                return Err(Reader::err(vl, 1, "value line ended early"));
            };
            let v = parse_value(t, vl, what)?;
            let rounded = v.round() as i64;
            if (rounded as f32 - v).abs() > 0.0 || !(0..=max).contains(&rounded) {
                let clamped = rounded.clamp(0, max);
                r.deviation(
                    vl,
                    t.column,
                    format!("{what} {} is not an integer 0-{max}: read as {clamped}", t.text),
                )?;
                return Ok(clamped as u8);
            }
            Ok(rounded as u8)
        };
        if flags[0] {
            frame.viseme = Some(Viseme {
                select1: small(&mut r, "viseme_select1", 14)?,
                select2: small(&mut r, "viseme_select2", 14)?,
                blend: small(&mut r, "viseme_blend", 63)?,
                def: small(&mut r, "viseme_def", 1)? != 0,
            });
        }
        if flags[1] {
            frame.expression = Some(Expression {
                select1: small(&mut r, "expression_select1", 6)?,
                intensity1: small(&mut r, "expression_intensity1", 63)?,
                select2: small(&mut r, "expression_select2", 6)?,
                intensity2: small(&mut r, "expression_intensity2", 63)?,
                init_face: small(&mut r, "init_face", 1)? != 0,
                def: small(&mut r, "expression_def", 1)? != 0,
            });
        }
        let mut it = vals[1 + flags[0] as usize * 4 + flags[1] as usize * 6..expected].iter();
        for (k, _) in flags.iter().enumerate().skip(2).filter(|(_, f)| **f) {
            let Some(t) = it.next() else { break };
            let id = FapId::new(k as u8 + 1).ok_or(FapError::UnknownFap(k as u32 + 1))?;
            let info = id.info();
            let v = parse_value(t, vl, info.name)?;
            if info.unidirectional && v < 0.0 {
                r.warnings.push(ReadNote {
                    line: vl,
                    message: format!("frame {fi}: {} is unidirectional but {v} is negative", info.name),
                });
            }
            if v.abs() > info.default_range() {
                r.warnings.push(ReadNote {
                    line: vl,
                    message: format!(
                        "frame {fi}: {} = {v} is outside the default range ±{}",
                        info.name,
                        info.default_range()
                    ),
                });
            }
            frame.set(id, v)?;
        }
        stream.frames.push(frame);
    }
    if stream.frames.len() as i64 != declared {
        r.deviation(
            hl,
            count_tok.column,
            format!(
                "header declares {declared} frames, the file has {}",
                stream.frames.len()
            ),
        )?;
    }
    Ok(FapRead {
        stream,
        repairs: r.repairs,
        warnings: r.warnings,
    })
}

/// Reads a `.fap` file (bytes that are not UTF-8 are replaced, and noted, in lenient mode).
pub fn read_fap_file(path: &Path, opts: &ReadOptions) -> Result<FapRead, FapError> {
    let io = |source| FapError::Io {
        path: path.display().to_string(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(opts.max_file_bytes + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > opts.max_file_bytes {
        return Err(FapError::Limit {
            line: 1,
            column: 1,
            message: format!("file larger than {} bytes", opts.max_file_bytes),
        });
    }
    read_fap_bytes(&bytes, opts)
}

/// Reads `.fap` bytes.
pub fn read_fap_bytes(bytes: &[u8], opts: &ReadOptions) -> Result<FapRead, FapError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => read_fap_str(text, opts),
        Err(e) => {
            let line = bytes[..e.valid_up_to()].iter().filter(|b| **b == b'\n').count() + 1;
            if opts.mode == ReadMode::Strict {
                return Err(FapError::Parse {
                    line,
                    column: 1,
                    message: "the file is not valid UTF-8 (or ASCII)".into(),
                });
            }
            let text = String::from_utf8_lossy(bytes);
            let mut read = read_fap_str(&text, opts)?;
            read.repairs.insert(
                0,
                ReadNote {
                    line,
                    message: "bytes that are not UTF-8 were replaced".into(),
                },
            );
            Ok(read)
        }
    }
}

/// Writes a stream as a `.fap` file that Xface's reader accepts: a `2.1` header, 68 mask flags, frames numbered from
/// 0, integer values (rounded).
pub fn write_fap(stream: &FapStream) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let name: String = stream
        .name
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect::<String>()
        .trim()
        .to_owned();
    let name = if name.is_empty() || name.starts_with('#') {
        "hypoface".to_owned()
    } else {
        name
    };
    let fps = if stream.fps.fract() == 0.0 {
        format!("{}", stream.fps as i64)
    } else {
        format!("{}", stream.fps)
    };
    let _ = writeln!(s, "2.1 {name} {fps} {}", stream.frames.len());
    for (n, f) in stream.frames.iter().enumerate() {
        let flags: Vec<&str> = FapId::all().map(|id| if f.is_set(id) { "1" } else { "0" }).collect();
        let _ = writeln!(s, "{}", flags.join(" "));
        let _ = write!(s, "{n}");
        if let Some(v) = f.viseme {
            let _ = write!(s, " {} {} {} {}", v.select1, v.select2, v.blend, v.def as u8);
        }
        if let Some(e) = f.expression {
            let _ = write!(
                s,
                " {} {} {} {} {} {}",
                e.select1, e.intensity1, e.select2, e.intensity2, e.init_face as u8, e.def as u8
            );
        }
        for (_, v) in f.iter() {
            let _ = write!(s, " {}", v.round() as i64);
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strict(text: &str) -> Result<FapRead, FapError> {
        read_fap_str(text, &ReadOptions::strict())
    }
    fn lenient(text: &str) -> Result<FapRead, FapError> {
        read_fap_str(text, &ReadOptions::default())
    }
    fn mask(set: &[usize]) -> String {
        (1..=68)
            .map(|i| if set.contains(&i) { "1" } else { "0" })
            .collect::<Vec<_>>()
            .join(" ")
    }
    fn pos(e: FapError) -> (usize, usize) {
        match e {
            FapError::Parse { line, column, .. } | FapError::Limit { line, column, .. } => (line, column),
            e => panic!("{e}"),
        }
    }

    #[test]
    fn visemes_expressions_and_low_level_values() {
        let text = format!(
            "# written by hand\n2.1 viseme test 25 2\n{}\n0 1 10 40 0 3 20 0 0 1 0 100 -20\n{}\n1 0 0 0 0 -15\n",
            mask(&[1, 2, 3, 17]),
            mask(&[1, 17])
        );
        let r = strict(&text).unwrap();
        let s = &r.stream;
        assert_eq!((s.name.as_str(), s.fps, s.frames.len()), ("viseme test", 25.0, 2));
        let f0 = &s.frames[0];
        assert_eq!(
            f0.viseme,
            Some(Viseme {
                select1: 1,
                select2: 10,
                blend: 40,
                def: false
            })
        );
        assert_eq!(
            f0.expression,
            Some(Expression {
                select1: 3,
                intensity1: 20,
                select2: 0,
                intensity2: 0,
                init_face: true,
                def: false
            })
        );
        assert_eq!(f0.get(FapId::new(3).unwrap()), Some(100.0));
        assert_eq!(f0.get(FapId::new(17).unwrap()), Some(-20.0));
        assert_eq!(s.frames[1].get(FapId::new(17).unwrap()), Some(-15.0));
        // Write → read gives the same frames.
        let back = strict(&write_fap(s)).unwrap();
        assert_eq!(back.stream.frames, s.frames);
    }

    #[test]
    fn quirks_real_tools_write() {
        // CRLF, trailing spaces, a name with spaces, 1-based frames, floats, 69 flags, comments between frames.
        let text = format!(
            "2.1 AU Interpolation_1111.fap 25 2 \r\n{} 0\r\n1 12.0 \r\n# comment\r\n{} 0\r\n2 -3.5\r\n",
            mask(&[3]),
            mask(&[3])
        );
        assert_eq!(pos(strict(&text).unwrap_err()), (2, 137));
        let r = lenient(&text).unwrap();
        assert_eq!(r.stream.name, "AU Interpolation_1111.fap");
        assert_eq!(r.stream.frames.len(), 2);
        assert_eq!(r.stream.frames[1].get(FapId::new(3).unwrap()), Some(-3.5));
        assert_eq!(r.repairs.len(), 2, "{:?}", r.repairs);
        // A negative unidirectional value is flagged, not dropped.
        assert_eq!(r.warnings.len(), 1);
        // Without the 69th flag it is strict-clean: 1-based frames are standard.
        let text = text.replace(" 0\r\n1 12", "\r\n1 12").replace(" 0\r\n2 -3", "\r\n2 -3");
        assert!(strict(&text).is_ok());
    }

    #[test]
    fn strict_errors_point_at_line_and_column() {
        let m = mask(&[3]);
        let cases: Vec<(String, (usize, usize))> = vec![
            (String::new(), (1, 1)),
            ("2.1 x 25\n".into(), (1, 5)),
            ("2.1 25\n".into(), (1, 7)),
            ("2.1 x 25 1\n".into(), (1, 10)),
            (format!("2.1 x 25 1\n{m}\n"), (2, 1)),
            (format!("2.1 x 25 1\n{m}\n0\n"), (3, 2)),
            (format!("2.1 x 25 1\n{m}\n0 abc\n"), (3, 3)),
            (format!("2.1 x 25 1\n{m}\n0 1e999\n"), (3, 3)),
            (format!("2.1 x 25 1\n{m}\n0 nan\n"), (3, 3)),
            ("2.1 x 25 1\n0 1\n0 5\n".to_string(), (2, 4)),
            (format!("2.1 x 25 1\n{}\n0 5\n", m.replacen('0', "2", 1)), (2, 1)),
            (format!("3.0 x 25 1\n{m}\n0 5\n"), (1, 1)),
            (format!("2.1 x 25 1\n{m}\n5 5\n"), (3, 1)),
            (format!("2.1 x 0 1\n{m}\n0 5\n"), (1, 7)),
            (format!("2.1 x 25 2\n{m}\n0 5\n{m}\n0 5\n"), (5, 1)),
            (format!("2.1 x 25 1\n{m}\n0 5 6\n"), (3, 5)),
        ];
        let mut wrong = Vec::new();
        for (text, want) in cases {
            let e = strict(&text).expect_err(&text);
            let msg = e.to_string();
            if pos(e) != want {
                wrong.push(format!("{text:?}: {msg}, expected {want:?}"));
            }
        }
        assert!(wrong.is_empty(), "{wrong:#?}");
    }

    #[test]
    fn limits_bound_memory() {
        let m = mask(&[3]);
        let text = format!("2.1 x 25 3\n{m}\n0 1\n{m}\n1 1\n{m}\n2 1\n");
        let opts = ReadOptions {
            max_frames: 2,
            ..Default::default()
        };
        assert!(matches!(
            read_fap_str(&text, &opts),
            Err(FapError::Limit { line: 6, .. })
        ));
        let long = format!("2.1 {} 25 0\n", "x".repeat(100));
        let opts = ReadOptions {
            max_line_bytes: 50,
            ..Default::default()
        };
        assert!(matches!(
            read_fap_str(&long, &opts),
            Err(FapError::Limit { line: 1, .. })
        ));
        // A huge declared frame count allocates nothing up front.
        assert_eq!(lenient("2.1 x 25 99999999999\n").unwrap().stream.frames.len(), 0);
    }

    #[test]
    fn lenient_repairs_are_listed() {
        let m = mask(&[1]);
        let text = format!("2.3 x 25 5\n{m}\n3 20 1 70 0\n{m}\n3 1 1 1 1\n");
        let r = lenient(&text).unwrap();
        // version, first frame number, select out of range, blend out of range, repeated frame number, count
        assert_eq!(r.repairs.len(), 6, "{:#?}", r.repairs);
        assert_eq!(r.stream.frames[0].viseme.unwrap().select1, 14);
        assert!(strict(&text).is_err());
    }

    #[test]
    fn not_utf8_is_repaired_leniently() {
        let mut bytes = b"2.1 caf\xe9 25 1\n".to_vec();
        bytes.extend(format!("{}\n0 4\n", mask(&[3])).as_bytes());
        assert!(read_fap_bytes(&bytes, &ReadOptions::strict()).is_err());
        let r = read_fap_bytes(&bytes, &ReadOptions::default()).unwrap();
        assert_eq!(r.repairs.len(), 1);
    }
}
