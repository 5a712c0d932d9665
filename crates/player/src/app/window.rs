//! The window's start: its arguments, the window options and the choice of device and renderer.

#[allow(
    unused_imports,
    reason = "each part of the window takes what it needs from the shared list"
)]
use super::*;

/// Arguments of `hypoface play`.
#[derive(Args, Clone, Debug, Default)]
pub struct PlayArgs {
    /// Play with this head instead of the default one: a folder `hypoface head import` wrote, or a glTF/OBJ file.
    #[arg(long, value_name = "DIR|FILE")]
    pub head: Option<PathBuf>,
    /// Speak this text as soon as the window opens.
    #[arg(long)]
    pub say: Option<String>,
    /// Open and play a `.fap` file, or a recording (`.wav`/`.flac`/`.ogg`, its transcript from a `.txt` beside it).
    #[arg(long)]
    pub fap: Option<PathBuf>,
    /// The `.wav` to play with `--fap`.
    #[arg(long, requires = "fap")]
    pub wav: Option<PathBuf>,
    /// Voice name, identifier or language.
    #[arg(long)]
    pub voice: Option<String>,
    /// Speaking rate, words per minute (80–450).
    #[arg(long, default_value_t = 175)]
    pub rate: u32,
    /// No sound: play on a wall clock.
    #[arg(long)]
    pub mute: bool,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800")]
    pub size: String,
    /// Multisample anti-aliasing of the 3-D views: 1 (off) or 4. Default: 4 on a GPU, 1 on a software rasterizer
    /// (lavapipe), where 4× costs several times the frame.
    #[arg(long)]
    pub msaa: Option<u32>,
    /// The window's renderer: `wgpu` (the head on eframe's device), `glow` (egui on OpenGL, the head on a wgpu
    /// device of its own, pixels copied) or `auto`: wgpu on a GPU, glow where the only adapter is a software
    /// rasterizer (lavapipe), on which egui's wgpu path costs several times the glow path.
    #[arg(long, default_value = "auto", value_parser = ["auto", "wgpu", "glow"])]
    pub renderer: String,
    /// The head's level of detail: `full` (62k triangles), `light` (the same head one subdivision level coarser,
    /// bound to the same net: it poses alike), `auto` (light on a software rasterizer, full on a GPU).
    #[arg(long, default_value = "auto", value_parser = ["auto", "full", "light"])]
    pub detail: String,
    /// The 3-D view's resolution as a fraction of the viewport's (0.25–1; egui scales the image up). Default: 1 on
    /// a GPU, 0.7 on a software rasterizer.
    #[arg(long, value_name = "FRACTION")]
    pub render_scale: Option<f32>,
    /// Set by `play` once it knows the adapter: whether the head is drawn by a software rasterizer.
    #[arg(skip)]
    pub software: bool,
    /// Start with the feature points and the hypothetical-face net drawn over the face.
    #[arg(long)]
    pub overlay: bool,
    /// Scripted session for tests: screenshot the neutral face, speak `--say` (or a default sentence; or play the
    /// `--fap` file), screenshot the widest-open mouth, write `DIR/report.json`, close.
    #[arg(long)]
    pub shots: Option<PathBuf>,
    /// Correct the feature points of the `--head DIR` by hand: drag a point and it slides on the surface, the net and
    /// the binding follow; Save writes DIR/head.json.
    #[arg(long, requires = "head")]
    pub edit_points: bool,
    /// Start with an expression on (the row of expression buttons): NAME[:INTENSITY 0-1], e.g. joy:0.7.
    #[arg(long, value_name = "NAME:INTENSITY")]
    pub express: Option<String>,
}

impl PlayArgs {
    /// The 3-D view's resolution as a fraction of the viewport's.
    pub fn render_scale(&self) -> f32 {
        self.render_scale
            .unwrap_or(if self.software { 0.7 } else { 1.0 })
            .clamp(0.25, 1.0)
    }

    /// The window's defaults (what `hypoface` with no arguments opens).
    pub fn default_window() -> PlayArgs {
        PlayArgs {
            rate: 175,
            size: "1280x800".into(),
            renderer: "auto".into(),
            detail: "auto".into(),
            ..Default::default()
        }
    }
}

fn parse_size(s: &str) -> anyhow::Result<[f32; 2]> {
    let (w, h) = s.split_once('x').context("--size is WIDTHxHEIGHT, e.g. 1280x800")?;
    let (w, h): (f32, f32) = (w.parse()?, h.parse()?);
    anyhow::ensure!(
        (320.0..=7680.0).contains(&w) && (240.0..=4320.0).contains(&h),
        "--size {s} is out of range"
    );
    Ok([w, h])
}

/// The default sentence of the window and the scripted session.
pub const WINDOW_SENTENCE: &str = "Bob met Pam by the map.";

/// Opens the window and runs until it is closed.
pub fn play(args: &PlayArgs) -> anyhow::Result<std::process::ExitCode> {
    let size = parse_size(&args.size)?;
    anyhow::ensure!(
        ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"]
            .iter()
            .any(|v| std::env::var_os(v).is_some()),
        "no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); `hypoface say TEXT --out DIR` \
         renders to files, `xvfb-run hypoface` opens the window on a virtual display"
    );
    let imported = match &args.head {
        Some(path) => Some(Face::import(path).with_context(|| format!("--head {}", path.display()))?),
        None => None,
    };
    let full = match &imported {
        Some(face) => face.clone(),
        None => Face::default_head()?,
    };
    // The head's own device, for the glow window (and to see what adapter there is, for `auto`).
    let own = match args.renderer.as_str() {
        "wgpu" => None,
        "glow" => Some(HeadlessGpu::new()?),
        _ => HeadlessGpu::new()
            .ok()
            .filter(|g| g.info.device_type == eframe::wgpu::DeviceType::Cpu),
    };
    // A software rasterizer draws the lighter mesh of the same head (bound to the same net, so it poses alike).
    let software = own
        .as_ref()
        .is_some_and(|g| g.info.device_type == eframe::wgpu::DeviceType::Cpu);
    let light = match args.detail.as_str() {
        "light" => true,
        "full" => false,
        _ => software,
    };
    // An imported head has one mesh: the one the user gave.
    let face = Arc::new(if light && imported.is_none() {
        Face::default_head_light(&full)?
    } else {
        full
    });
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size(size)
            .with_title("hypoface"),
        renderer: if own.is_some() {
            eframe::Renderer::Glow
        } else {
            eframe::Renderer::Wgpu
        },
        // On a software rasterizer every fragment of the window costs: egui's dithering noise is left out there.
        dithering: !software,
        ..Default::default()
    };
    let mut args = args.clone();
    args.software = software;
    let mut failure: Option<anyhow::Error> = None;
    let result = eframe::run_native(
        "hypoface",
        options,
        Box::new(|cc| {
            let device = match own {
                Some(g) => HeadDevice::Own(Box::new(g)),
                None => HeadDevice::Shared(
                    cc.wgpu_render_state
                        .clone()
                        .ok_or("eframe started without a wgpu device")?,
                ),
            };
            match PlayerApp::new(&cc.egui_ctx, device, face, &args) {
                Ok(app) => Ok(Box::new(app) as Box<dyn eframe::App>),
                Err(e) => {
                    let msg = format!("{e:#}");
                    failure = Some(e);
                    Err(msg.into())
                }
            }
        }),
    );
    if let Some(e) = failure {
        return Err(e);
    }
    result.map_err(|e| anyhow::anyhow!("the window: {e}"))?;
    Ok(std::process::ExitCode::SUCCESS)
}
