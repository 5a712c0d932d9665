//! `hypoface bench lids`: do the lids close? Poses the head with its upper lids closed by FAPs 19–20 (and the lower
//! lids raised by 21–22, as a blink does), renders the eyes' region as part labels from the front and from 25° above
//! and to the side, and counts the eyeball pixels still seen: all of them at rest (the eye open), none once closed.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Args;
use hypoface::core::PartLabel;
use hypoface::{Face, FapFrame, FapId, FeaturePointId};
use serde::Serialize;

/// Arguments of `hypoface bench lids`.
#[derive(Args)]
pub struct BenchLidsArgs {
    /// Measure this head instead of the default one: a folder `hypoface head import` wrote, or a glTF/OBJ file.
    #[arg(long, value_name = "DIR|FILE")]
    head: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Also write colour renders of the eyes at rest and closed (front): DIR/lids-rest.png, DIR/lids-closed.png.
    #[arg(long, value_name = "DIR")]
    png: Option<PathBuf>,
}

#[derive(Serialize)]
struct LidCase {
    /// What the lids were told (FAP values in IRISD/1024).
    case: &'static str,
    close_upper: f32,
    close_lower: f32,
    /// Eyeball pixels seen, left eye and right eye (front and angled views together).
    eyeball_pixels: [usize; 2],
    /// Of those at rest.
    share_of_rest: [f64; 2],
}

/// The eyeball pixels of each eye seen in label renders of the eyes' region (around `centre`) under `frame`.
fn eyeball_pixels(
    face: &Face,
    frame: &FapFrame,
    centre: hypoface::Vec3,
    positions: &mut [hypoface::Vec3],
) -> anyhow::Result<[usize; 2]> {
    let pose = face.pose(frame)?;
    face.deform(&pose, positions)?;
    let labels: Vec<u8> = face.mesh.parts.iter().map(|p| *p as u8).collect();
    let (left, right) = (PartLabel::LeftEye as u8, PartLabel::RightEye as u8);
    let mut count = [0usize; 2];
    for yaw in [0.0f32, 25.0, -25.0] {
        let view = hypoface_render::View {
            target: centre,
            distance: 260.0,
            ..hypoface_render::View::head(yaw, (480, 200))
        };
        let ids = hypoface_render::render_labels(&view, positions, &face.mesh.triangles, &labels);
        count[0] += ids.iter().filter(|i| **i == left).count();
        count[1] += ids.iter().filter(|i| **i == right).count();
    }
    Ok(count)
}

/// A colour render of the eyes' region of the posed `positions` (front).
fn eyes_png(
    face: &Face,
    positions: &[hypoface::Vec3],
    centre: hypoface::Vec3,
    path: &std::path::Path,
) -> anyhow::Result<()> {
    let normals = face.normals(positions)?;
    let colors: Vec<hypoface::Vec3> = face
        .mesh
        .materials
        .iter()
        .map(|m| hypoface::Vec3::new(m[0], m[1], m[2]))
        .collect();
    let view = hypoface_render::View {
        target: centre,
        distance: 260.0,
        ..hypoface_render::View::head(0.0, (960, 400))
    };
    let (img, _) = hypoface_render::render(&view, positions, &normals, &colors, &face.mesh.triangles);
    img.save(path).with_context(|| path.display().to_string())
}

/// Runs the measurement.
pub fn bench_lids(a: &BenchLidsArgs) -> anyhow::Result<ExitCode> {
    let face = match &a.head {
        Some(path) => Face::import(path).with_context(|| format!("--head {}", path.display()))?,
        None => Face::default_head()?,
    };
    let id = |n: &str| -> anyhow::Result<FeaturePointId> { Ok(n.parse()?) };
    let (Some(l), Some(r)) = (
        face.feature_points.get(&id("3.5")?).copied(),
        face.feature_points.get(&id("3.6")?).copied(),
    ) else {
        anyhow::bail!("the head has no pupils 3.5/3.6")
    };
    // The eyes' region: between the pupils.
    let centre = (l + r) * 0.5;
    let mut positions = vec![hypoface::Vec3::ZERO; face.mesh.positions.len()];
    let cases: [(&str, f32, f32); 4] = [
        ("rest", 0.0, 0.0),
        ("half closed (19-20 at 512)", 512.0, 0.0),
        ("upper lids closed (19-20 at 1024)", 1024.0, 0.0),
        ("blink (19-20 at 1024, 21-22 at 205)", 1024.0, 205.0),
    ];
    let mut out = Vec::new();
    let mut rest = [0usize; 2];
    for (case, upper, lower) in cases {
        let mut frame = FapFrame::new();
        for (fap, v) in [
            (FapId::CLOSE_T_L_EYELID, upper),
            (FapId::CLOSE_T_R_EYELID, upper),
            (FapId::CLOSE_B_L_EYELID, lower),
            (FapId::CLOSE_B_R_EYELID, lower),
        ] {
            frame.set(fap, v)?;
        }
        let px = eyeball_pixels(&face, &frame, centre, &mut positions)?;
        if let Some(dir) = &a.png
            && (upper == 0.0 || lower > 0.0)
        {
            std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
            let name = if upper == 0.0 {
                "lids-rest.png"
            } else {
                "lids-closed.png"
            };
            eyes_png(&face, &positions, centre, &dir.join(name))?;
        }
        if upper == 0.0 {
            rest = px;
        }
        let share = |k: usize| {
            if rest[k] == 0 {
                0.0
            } else {
                px[k] as f64 / rest[k] as f64
            }
        };
        out.push(LidCase {
            case,
            close_upper: upper,
            close_lower: lower,
            eyeball_pixels: px,
            share_of_rest: [share(0), share(1)],
        });
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        for c in &out {
            println!(
                "{:<40} eyeball pixels seen: left {:>6} ({:>5.1} % of rest), right {:>6} ({:>5.1} %)",
                c.case,
                c.eyeball_pixels[0],
                c.share_of_rest[0] * 100.0,
                c.eyeball_pixels[1],
                c.share_of_rest[1] * 100.0
            );
        }
        if rest == [0, 0] {
            println!("no eyeball is seen at rest: the mesh has no eye openings (no lids to close)");
        }
    }
    Ok(ExitCode::SUCCESS)
}
