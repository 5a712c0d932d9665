//! `hypoface head render`: views of the default head, with the feature points and the net, and the paper's lip
//! figures (Fig. 10, Fig. 11) on it.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Args, Subcommand};

/// `hypoface head …`.
#[derive(Subcommand)]
pub enum HeadCommand {
    /// Render front, three-quarter and side views (and Fig. 10/11) to PNG.
    Render(RenderArgs),
    /// Render the six expressions of FAP 2 (joy, sadness, anger, fear, disgust, surprise) beside the neutral face,
    /// front (top row) and three-quarter (bottom row), into one PNG.
    Expressions(ExpressionsArgs),
    /// Write the head as a glTF avatar with ARKit's 52 blend shapes and the 15 visemes (`viseme_sil` … `viseme_U`)
    /// as morph targets, generated through the hypothetical face (metres, +y up, facing +z).
    Blendshapes(crate::cmd_gltf::BlendShapesArgs),
}

/// Arguments of `hypoface head expressions`.
#[derive(Args)]
pub struct ExpressionsArgs {
    /// Output PNG.
    #[arg(long, default_value = "out/expressions.png")]
    out: PathBuf,
    /// Intensity of each expression, 0-1.
    #[arg(long, default_value_t = 1.0)]
    intensity: f32,
    /// Size of one tile, WIDTHxHEIGHT.
    #[arg(long, default_value = "300x340")]
    tile: String,
}

/// Arguments of `hypoface head render`.
#[derive(Args)]
pub struct RenderArgs {
    /// Output folder.
    #[arg(long, default_value = "out/head")]
    out: PathBuf,
    /// Draw the feature points and the hypothetical-face net over the views.
    #[arg(long)]
    overlay: bool,
    /// A variant head: set one of the head's anthropometric parameters, `NAME=MM` (e.g. `mouth_width=56`);
    /// repeatable.
    #[arg(long = "set", value_name = "NAME=MM")]
    settings: Vec<String>,
    /// Also a close-up (`zoom.png`) from 20° at this height (mm; -69 is the mouth, 0 the eyes).
    #[arg(long, value_name = "Y_MM", allow_negative_numbers = true)]
    zoom: Option<f32>,
}

/// Runs a `head` subcommand.
pub fn run(cmd: &HeadCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        HeadCommand::Render(a) => {
            let params = hypoface::head_gen::HeadParams::default().with_settings(&a.settings)?;
            let rig = hypoface::head_gen::HeadRig::new(hypoface::head_gen::generate(&params)?)?;
            for p in hypoface_render::render_views(&rig.head, &a.out, a.overlay)? {
                println!("{}", p.display());
            }
            for p in hypoface_render::render_lip_figures(&rig, &a.out)? {
                println!("{}", p.display());
            }
            if let Some(y_mm) = a.zoom {
                let view = hypoface_render::View {
                    target: glam::Vec3::new(0.0, y_mm, 80.0),
                    distance: 160.0,
                    ..hypoface_render::View::head(20.0, (640, 480))
                };
                let head = &rig.head;
                let (img, _) = hypoface_render::render(
                    &view,
                    &head.mesh.positions,
                    &head.normals()?,
                    &head.colors(),
                    &head.mesh.all_triangles(),
                );
                let path = a.out.join("zoom.png");
                img.save(&path).with_context(|| path.display().to_string())?;
                println!("{}", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        HeadCommand::Expressions(a) => expressions(a),
        HeadCommand::Blendshapes(a) => crate::cmd_gltf::blendshapes(a),
    }
}

/// The neutral face and each expression as a FAP 2 frame alone (the face expands it: [`hypoface::fap::expand_expression`]),
/// rendered by the CPU rasterizer, tiled.
fn expressions(a: &ExpressionsArgs) -> anyhow::Result<ExitCode> {
    use hypoface::{ExpressionKind, ExpressionMix, Face, FapFrame, Vec3};
    anyhow::ensure!((0.0..=1.0).contains(&a.intensity), "--intensity must be in [0, 1]");
    let (tw, th) = crate::cmd_say::parse_size(&a.tile).context("--tile")?;
    let face = Face::default_head()?;
    let colors = face.mesh.vertex_colors();
    let mut kinds: Vec<Option<ExpressionKind>> = vec![None];
    kinds.extend(ExpressionKind::ALL.map(Some));
    let mut sheet = image::RgbImage::new(tw * kinds.len() as u32, th * 2);
    let mut positions = face.mesh.positions.clone();
    for (col, kind) in kinds.iter().enumerate() {
        let mut frame = FapFrame::new();
        frame.expression = kind.and_then(|k| ExpressionMix::single(k, a.intensity).to_fap());
        face.deform(&face.pose(&frame)?, &mut positions)?;
        let normals = face.normals(&positions)?;
        for (row, yaw) in [(0u32, 0.0f32), (1, 35.0)] {
            let view = hypoface_render::View {
                target: Vec3::new(0.0, -22.0, 40.0),
                distance: 500.0,
                ..hypoface_render::View::head(yaw, (tw, th))
            };
            let (img, _) = hypoface_render::render(&view, &positions, &normals, &colors, &face.mesh.triangles);
            image::imageops::replace(&mut sheet, &img, i64::from(tw) * col as i64, i64::from(th * row));
        }
    }
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
    }
    sheet.save(&a.out).with_context(|| a.out.display().to_string())?;
    let names: Vec<&str> = kinds
        .iter()
        .map(|k| k.map_or("neutral", ExpressionKind::name))
        .collect();
    println!(
        "{}: {} (front above, three-quarter below)",
        a.out.display(),
        names.join(", ")
    );
    Ok(ExitCode::SUCCESS)
}
