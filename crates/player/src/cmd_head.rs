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
    }
}
