//! `hypoface head render`: views of the default head, with the feature points and the net, and the paper's lip
//! figures (Fig. 10, Fig. 11) on it.

use std::path::PathBuf;
use std::process::ExitCode;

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
}

/// Runs a `head` subcommand.
pub fn run(cmd: &HeadCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        HeadCommand::Render(a) => {
            let params = hypoface_head_gen::HeadParams::default().with_settings(&a.settings)?;
            let rig = hypoface_head_gen::HeadRig::new(hypoface_head_gen::generate(&params)?)?;
            for p in hypoface_head_gen::render::render_views(&rig.head, &a.out, a.overlay)? {
                println!("{}", p.display());
            }
            for p in hypoface_head_gen::render_lip_figures(&rig, &a.out)? {
                println!("{}", p.display());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
