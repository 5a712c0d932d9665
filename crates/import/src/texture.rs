//! Base-colour textures: a PNG, JPEG or WebP image decoded (within size limits), sampled bilinearly at texture
//! coordinates with the sampler's wrap modes, in linear RGB. The importer bakes a mesh's texture into its vertex
//! colours, so an imported avatar keeps its skin, lip and eye colours at the mesh's resolution.
//!
//! References: glTF 2.0 specification §3.8 (textures, images, samplers: wrap modes 10497 repeat, 33071 clamp to
//! edge, 33648 mirrored repeat; texture coordinates with (0, 0) at the image's top-left), `KHR_texture_transform`
//! (offset, rotation, scale), and IEC 61966-2-1 (the sRGB transfer function).

use std::io::Cursor;

use glam::{Mat3, Vec2};

/// The largest image side decoded, texels.
const MAX_SIDE: u32 = 8192;
/// The most bytes one decoded image may take.
const MAX_DECODED_BYTES: u64 = 512 << 20;

/// How a texture coordinate outside [0, 1] is brought back in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Wrap {
    Repeat,
    Clamp,
    Mirror,
}

impl Wrap {
    /// The glTF sampler's wrap code (absent: repeat).
    pub fn from_gltf(code: Option<u64>) -> Wrap {
        match code {
            Some(33071) => Wrap::Clamp,
            Some(33648) => Wrap::Mirror,
            _ => Wrap::Repeat,
        }
    }

    /// `t` (in texels, `n` of them) as an index.
    fn index(self, t: i64, n: u32) -> usize {
        let n = i64::from(n.max(1));
        let i = match self {
            Wrap::Clamp => t.clamp(0, n - 1),
            Wrap::Repeat => t.rem_euclid(n),
            Wrap::Mirror => {
                let p = t.rem_euclid(2 * n);
                if p < n { p } else { 2 * n - 1 - p }
            }
        };
        i as usize
    }
}

/// A decoded image: its 8-bit sRGB texels, top row first (turned into linear light when sampled, through a table).
#[derive(Clone, Debug)]
pub(crate) struct Image {
    pub width: u32,
    pub height: u32,
    texels: Vec<[u8; 3]>,
    /// What the image was (for the import's report): "PNG", "JPEG", "WebP".
    pub format: &'static str,
}

/// An image as a material samples it: wrap modes and `KHR_texture_transform`. Shares its image with every other
/// use of it (an atlas under several primitives is decoded once).
#[derive(Clone, Debug)]
pub(crate) struct Texture {
    pub image: std::rc::Rc<Image>,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    /// `KHR_texture_transform`, applied to coordinates before sampling.
    pub transform: Mat3,
}

/// The sRGB transfer function inverted: an 8-bit sRGB value as linear light.
fn linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// [`linear`] of every 8-bit value.
fn linear_table() -> &'static [f32; 256] {
    static TABLE: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|c| linear(c as u8)))
}

impl Image {
    /// Decodes a PNG, JPEG or WebP image (told by its bytes); `Err` says why it is not drawn (another format such as
    /// KTX2, a damaged file, one too large).
    pub fn decode(bytes: &[u8]) -> Result<Image, String> {
        if bytes.starts_with(&[0xAB, b'K', b'T', b'X', b' ', b'2', b'0']) {
            return Err("KTX2 (KHR_texture_basisu) is not decoded".into());
        }
        let reader = image::ImageReader::new(Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| format!("its format cannot be told: {e}"))?;
        let format = match reader.format() {
            Some(image::ImageFormat::Png) => "PNG",
            Some(image::ImageFormat::Jpeg) => "JPEG",
            Some(image::ImageFormat::WebP) => "WebP",
            Some(f) => return Err(format!("{f:?} images are not decoded (PNG, JPEG and WebP are)")),
            None => return Err("not a PNG, JPEG or WebP image".into()),
        };
        let mut reader = reader;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_SIDE);
        limits.max_image_height = Some(MAX_SIDE);
        limits.max_alloc = Some(MAX_DECODED_BYTES);
        reader.limits(limits);
        let rgb = reader
            .decode()
            .map_err(|e| format!("the {format} image cannot be decoded: {e}"))?
            .into_rgb8();
        let (width, height) = rgb.dimensions();
        if width == 0 || height == 0 {
            return Err(format!("the {format} image is empty"));
        }
        Ok(Image {
            width,
            height,
            texels: rgb.pixels().map(|p| p.0).collect(),
            format,
        })
    }
}

impl Texture {
    /// `image` sampled with repeating wrap and no transform (glTF's defaults and OBJ's).
    pub fn new(image: std::rc::Rc<Image>) -> Texture {
        Texture {
            image,
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            transform: Mat3::IDENTITY,
        }
    }

    /// The colour at texture coordinate `uv` (after the transform), bilinear between texel centres.
    pub fn sample(&self, uv: Vec2) -> [f32; 3] {
        let uv = self.transform.transform_point2(uv);
        if !uv.is_finite() {
            return [0.0; 3];
        }
        // Coordinates a billion texels out are held there (no integer overflow below; they mean nothing anyway).
        let img = &*self.image;
        let x = (uv.x * img.width as f32 - 0.5).clamp(-1e9, 1e9);
        let y = (uv.y * img.height as f32 - 0.5).clamp(-1e9, 1e9);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let lut = linear_table();
        let at = |i: i64, j: i64| {
            let c = self.wrap_s.index(i, img.width);
            let r = self.wrap_t.index(j, img.height);
            img.texels[r * img.width as usize + c].map(|v| lut[v as usize])
        };
        let (a, b, c, d) = (at(x0, y0), at(x0 + 1, y0), at(x0, y0 + 1), at(x0 + 1, y0 + 1));
        let mut out = [0.0; 3];
        for (k, o) in out.iter_mut().enumerate() {
            let top = a[k] + (b[k] - a[k]) * fx;
            let bottom = c[k] + (d[k] - c[k]) * fx;
            *o = top + (bottom - top) * fy;
        }
        out
    }
}

/// `KHR_texture_transform`'s matrix: T(offset) · R(rotation) · S(scale), as the extension defines it.
pub(crate) fn texture_transform(offset: Vec2, rotation: f32, scale: Vec2) -> Mat3 {
    let (s, c) = rotation.sin_cos();
    let t = Mat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, offset.x, offset.y, 1.0]);
    // Column-major, as the extension's GLSL: first column (cos, sin), second (−sin, cos).
    let r = Mat3::from_cols_array(&[c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0]);
    let sc = Mat3::from_cols_array(&[scale.x, 0.0, 0.0, 0.0, scale.y, 0.0, 0.0, 0.0, 1.0]);
    t * r * sc
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    fn png(width: u32, height: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Vec<u8> {
        let img = image::RgbImage::from_fn(width, height, |x, y| image::Rgb(f(x, y)));
        let mut bytes = Vec::new();
        img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png)
            .unwrap();
        bytes
    }

    #[test]
    fn texels_are_linear_and_sampled_between_their_centres() {
        // Two texels: black and sRGB 188 (linear 0.5029).
        let image = Image::decode(&png(2, 1, |x, _| if x == 0 { [0, 0, 0] } else { [188, 188, 188] })).unwrap();
        assert_eq!((image.width, image.height, image.format), (2, 1, "PNG"));
        let t = Texture::new(std::rc::Rc::new(image));
        let full = linear(188);
        assert!((full - 0.5029).abs() < 1e-3, "{full}");
        // At the texel centres, the texels; halfway between, the mean; past the last centre, clamped or wrapped.
        assert!(t.sample(Vec2::new(0.25, 0.5))[0].abs() < 1e-6);
        assert!((t.sample(Vec2::new(0.75, 0.5))[0] - full).abs() < 1e-6);
        assert!((t.sample(Vec2::new(0.5, 0.5))[0] - full / 2.0).abs() < 1e-6);
        // Repeat: u = 1.0 lies halfway between the last texel and the first again.
        assert!((t.sample(Vec2::new(1.0, 0.5))[0] - full / 2.0).abs() < 1e-6);
        let clamped = Texture {
            wrap_s: Wrap::Clamp,
            ..t.clone()
        };
        assert!((clamped.sample(Vec2::new(1.0, 0.5))[0] - full).abs() < 1e-6);
        assert_eq!(t.sample(Vec2::new(f32::MAX, -f32::MAX)).len(), 3);
        assert_eq!(Wrap::Mirror.index(-1, 4), 0);
        assert_eq!(Wrap::Mirror.index(4, 4), 3);
        assert_eq!(Wrap::Repeat.index(-1, 4), 3);
    }

    #[test]
    fn the_texture_transform_offsets_rotates_and_scales() {
        let m = texture_transform(Vec2::new(0.5, 0.0), std::f32::consts::FRAC_PI_2, Vec2::new(2.0, 1.0));
        // (1, 0) scaled to (2, 0), rotated by 90° as the extension's matrix does to (0, 2), offset to (0.5, 2).
        let p = m.transform_point2(Vec2::new(1.0, 0.0));
        assert!((p - Vec2::new(0.5, 2.0)).length() < 1e-5, "{p}");
    }

    #[test]
    fn other_formats_and_damaged_images_say_why_they_are_not_drawn() {
        let ktx = [0xAB, b'K', b'T', b'X', b' ', b'2', b'0', 0xBB, b'\r', b'\n'];
        assert!(Image::decode(&ktx).unwrap_err().contains("KTX2"));
        let mut bad = png(4, 4, |_, _| [1, 2, 3]);
        bad.truncate(bad.len() / 2);
        assert!(Image::decode(&bad).unwrap_err().contains("PNG"));
        assert!(Image::decode(b"not an image").is_err());
        // A header claiming a huge image is refused by the limits, not allocated.
        let mut huge = png(1, 1, |_, _| [0, 0, 0]);
        huge[16..20].copy_from_slice(&100_000u32.to_be_bytes());
        huge[20..24].copy_from_slice(&100_000u32.to_be_bytes());
        assert!(Image::decode(&huge).is_err());
    }
}
