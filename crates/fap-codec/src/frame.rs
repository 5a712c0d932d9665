//! FAP frames and streams.

use serde::Serialize;

use crate::{FAP_COUNT, FapError, FapId};

/// FAP 1: a blend of two visemes (ISO/IEC 14496-2; viseme table: 0 none, 1 p/b/m, 2 f/v, 3 T/D, 4 t/d, 5 k/g,
/// 6 tS/dZ/S, 7 s/z, 8 n/l, 9 r, 10 A:, 11 e, 12 I, 13 Q, 14 U). Shape = viseme1·blend/63 + viseme2·(1 − blend/63).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Viseme {
    /// First viseme, 0–14.
    pub select1: u8,
    /// Second viseme, 0–14.
    pub select2: u8,
    /// Blend, 0–63.
    pub blend: u8,
    /// The low-level FAPs of this frame define the viseme.
    pub def: bool,
}

/// FAP 2: two expressions with intensities (1 joy, 2 sadness, 3 anger, 4 fear, 5 disgust, 6 surprise).
/// Face = expression1·intensity1/63 + expression2·intensity2/63.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Expression {
    /// First expression, 0–6.
    pub select1: u8,
    /// Its intensity, 0–63.
    pub intensity1: u8,
    /// Second expression, 0–6.
    pub select2: u8,
    /// Its intensity, 0–63.
    pub intensity2: u8,
    /// Initialise the face.
    pub init_face: bool,
    /// The low-level FAPs of this frame define the expression.
    pub def: bool,
}

/// Names of the 15 viseme values (visage|SDK naming, as in Oculus's set).
pub const VISEME_NAMES: [&str; 15] = [
    "sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou",
];

/// Names of the 7 expression values.
pub const EXPRESSION_NAMES: [&str; 7] = ["neutral", "joy", "sadness", "anger", "fear", "disgust", "surprise"];

/// One frame: which FAPs are set, their values in FAPU, and the high-level viseme and expression.
#[derive(Clone, Debug, PartialEq)]
pub struct FapFrame {
    mask: u128,
    values: [f32; FAP_COUNT],
    /// FAP 1, when set.
    pub viseme: Option<Viseme>,
    /// FAP 2, when set.
    pub expression: Option<Expression>,
}

impl Default for FapFrame {
    fn default() -> Self {
        FapFrame {
            mask: 0,
            values: [0.0; FAP_COUNT],
            viseme: None,
            expression: None,
        }
    }
}

impl FapFrame {
    /// An empty frame (no FAP set).
    pub fn new() -> Self {
        Self::default()
    }

    /// The value of low-level FAP `id` (3–68) if set.
    pub fn get(&self, id: FapId) -> Option<f32> {
        let i = id.get() as usize;
        (i >= 3 && self.mask & (1 << i) != 0).then(|| self.values[i - 1])
    }

    /// Sets low-level FAP `id` (3–68; FAP 1 and 2 are [`FapFrame::viseme`] and [`FapFrame::expression`]).
    pub fn set(&mut self, id: FapId, value: f32) -> Result<(), FapError> {
        let i = id.get() as usize;
        if i < 3 {
            return Err(FapError::UnknownFap(i as u32));
        }
        if !value.is_finite() {
            return Err(FapError::NonFinite {
                what: format!("FAP {i}"),
            });
        }
        self.mask |= 1 << i;
        self.values[i - 1] = value;
        Ok(())
    }

    /// Unsets low-level FAP `id`.
    pub fn clear(&mut self, id: FapId) {
        self.mask &= !(1u128 << id.get());
    }

    /// Whether FAP `id` (1–68) is present.
    pub fn is_set(&self, id: FapId) -> bool {
        match id.get() {
            1 => self.viseme.is_some(),
            2 => self.expression.is_some(),
            i => self.mask & (1 << i) != 0,
        }
    }

    /// The low-level FAPs that are set, in order.
    pub fn iter(&self) -> impl Iterator<Item = (FapId, f32)> + '_ {
        FapId::all().filter_map(|id| self.get(id).map(|v| (id, v)))
    }

    /// Number of FAPs present (FAP 1 and 2 included).
    pub fn count(&self) -> usize {
        self.mask.count_ones() as usize + self.viseme.is_some() as usize + self.expression.is_some() as usize
    }
}

/// A sequence of frames at a fixed rate.
#[derive(Clone, Debug, PartialEq)]
pub struct FapStream {
    /// The file's version token ("2.1").
    pub version: String,
    /// The file's name field.
    pub name: String,
    /// Frames per second.
    pub fps: f32,
    /// The frames, frame 0 at t = 0.
    pub frames: Vec<FapFrame>,
}

impl FapStream {
    /// An empty stream at `fps`.
    pub fn new(name: &str, fps: f32) -> Result<Self, FapError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(FapError::BadFrameRate(fps));
        }
        Ok(FapStream {
            version: "2.1".into(),
            name: name.into(),
            fps,
            frames: Vec::new(),
        })
    }

    /// Duration in milliseconds: frames / fps.
    pub fn duration_ms(&self) -> f64 {
        self.frames.len() as f64 * 1000.0 / self.fps as f64
    }

    /// The frame at time `t_ms`, linearly interpolated between the neighbouring frames. A FAP set in only one of the
    /// two is held at that value; viseme and expression come from the earlier frame. Before the start and after the
    /// end the first and last frame hold.
    pub fn sample(&self, t_ms: f64) -> FapFrame {
        let Some(last) = self.frames.len().checked_sub(1) else {
            return FapFrame::new();
        };
        let pos = (t_ms * self.fps as f64 / 1000.0).clamp(0.0, last as f64);
        let pos = if pos.is_nan() { 0.0 } else { pos };
        let i = (pos.floor() as usize).min(last);
        let j = (i + 1).min(last);
        let a = (pos - i as f64) as f32;
        let (f0, f1) = (&self.frames[i], &self.frames[j]);
        let mut out = FapFrame {
            mask: f0.mask | f1.mask,
            values: [0.0; FAP_COUNT],
            viseme: f0.viseme,
            expression: f0.expression,
        };
        for id in FapId::all().skip(2) {
            let v = match (f0.get(id), f1.get(id)) {
                (Some(x), Some(y)) => x + (y - x) * a,
                (Some(x), None) | (None, Some(x)) => x,
                (None, None) => continue,
            };
            out.values[id.get() as usize - 1] = v;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(n: u8) -> FapId {
        FapId::new(n).unwrap()
    }

    #[test]
    fn set_get_clear() {
        let mut f = FapFrame::new();
        assert!(f.set(id(1), 3.0).is_err());
        assert!(f.set(id(3), f32::NAN).is_err());
        f.set(id(3), 100.0).unwrap();
        f.set(id(68), -5.0).unwrap();
        assert_eq!(f.get(id(3)), Some(100.0));
        assert_eq!(f.iter().count(), 2);
        f.clear(id(3));
        assert_eq!(f.get(id(3)), None);
        assert_eq!(f.count(), 1);
    }

    #[test]
    fn sampling_interpolates_between_frames() {
        let mut s = FapStream::new("t", 25.0).unwrap();
        for v in [0.0, 100.0] {
            let mut f = FapFrame::new();
            f.set(id(3), v).unwrap();
            s.frames.push(f);
        }
        assert_eq!(s.sample(20.0).get(id(3)), Some(50.0));
        assert_eq!(s.sample(-5.0).get(id(3)), Some(0.0));
        assert_eq!(s.sample(1e9).get(id(3)), Some(100.0));
        assert_eq!(s.duration_ms(), 80.0);
        assert!(FapStream::new("x", 0.0).is_err());
    }
}
