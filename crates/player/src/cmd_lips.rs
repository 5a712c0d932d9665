//! `hypoface lips-to-fap`: the paper's §4 encoder from the command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use hypoface::fap::{FaceGeometry, LipEncoder, LipMapping, LipShape, MuscleModel};
use serde::Serialize;

/// Arguments of `hypoface lips-to-fap` (each parameter 0-255, SAPI-4 mouth semantics).
#[derive(Args)]
pub struct LipsArgs {
    /// MouthHeight.
    #[arg(long, default_value_t = 0)]
    mouth_height: u32,
    /// MouthWidth (128 = neutral).
    #[arg(long, default_value_t = 128)]
    mouth_width: u32,
    /// MouthUpturn (128 = neutral).
    #[arg(long, default_value_t = 128)]
    mouth_upturn: u32,
    /// JawOpen.
    #[arg(long, default_value_t = 0)]
    jaw_open: u32,
    /// TeethUpperVisible.
    #[arg(long, default_value_t = 0)]
    teeth_upper: u32,
    /// TeethLowerVisible.
    #[arg(long, default_value_t = 0)]
    teeth_lower: u32,
    /// TonguePosn.
    #[arg(long, default_value_t = 0)]
    tongue: u32,
    /// LipTension.
    #[arg(long, default_value_t = 0)]
    lip_tension: u32,
    /// Eq. 7's α.
    #[arg(long, default_value_t = 0.075)]
    alpha: f32,
    /// A head file (JSON with "feature_points", e.g. assets/head.json); default: the default head.
    #[arg(long)]
    head: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
#[allow(non_snake_case, reason = "the standard's names")]
struct FapuJson {
    IRISD0: f32,
    ES0: f32,
    ENS0: f32,
    MNS0: f32,
    MW0: f32,
}

#[derive(Serialize)]
struct FapJson {
    id: u8,
    name: &'static str,
    value: f32,
    unit: &'static str,
}

#[derive(Serialize)]
struct IntermediateJson {
    lip_depth_mw: f32,
    jaw_theta_rad: f32,
    f1: f32,
    f2: f32,
    width_ratio: f32,
    eq8_width_ratio: f32,
    teeth_gap: f32,
    muscles_degenerate: bool,
}

#[derive(Serialize)]
struct Json {
    face: &'static str,
    fapu: FapuJson,
    faps: Vec<FapJson>,
    intermediate: IntermediateJson,
}

fn byte(name: &str, v: u32) -> anyhow::Result<u8> {
    u8::try_from(v).map_err(|_| anyhow::anyhow!("--{name} {v} is out of range: lip-shape parameters are 0-255"))
}

#[derive(serde::Deserialize)]
struct PointsOnly {
    feature_points: std::collections::HashMap<hypoface::core::FeaturePointId, PointJson>,
}

#[derive(serde::Deserialize)]
#[serde(untagged)]
enum PointJson {
    Plain([f32; 3]),
    WithVertex { position: [f32; 3] },
}

/// `hypoface lips-to-fap`.
pub fn lips_to_fap(a: &LipsArgs) -> anyhow::Result<ExitCode> {
    let shape = LipShape {
        mouth_height: byte("mouth-height", a.mouth_height)?,
        mouth_width: byte("mouth-width", a.mouth_width)?,
        mouth_upturn: byte("mouth-upturn", a.mouth_upturn)?,
        jaw_open: byte("jaw-open", a.jaw_open)?,
        teeth_upper_visible: byte("teeth-upper", a.teeth_upper)?,
        teeth_lower_visible: byte("teeth-lower", a.teeth_lower)?,
        tongue_posn: byte("tongue", a.tongue)?,
        lip_tension: byte("lip-tension", a.lip_tension)?,
    };
    let (points, face) = match &a.head {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            let f: PointsOnly = serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
            let pts = f.feature_points.into_iter().map(|(k, v)| {
                let p = match v {
                    PointJson::Plain(p) | PointJson::WithVertex { position: p } => p,
                };
                (k, hypoface::core::Vec3::from_array(p))
            });
            (pts.collect(), "file")
        }
        None => {
            let head = hypoface::head_gen::generate(&hypoface::head_gen::HeadParams::default())?;
            (head.feature_point_positions(), "default")
        }
    };
    let mapping = LipMapping {
        alpha: a.alpha,
        ..LipMapping::default()
    };
    let enc = LipEncoder::new(FaceGeometry::new(points)?, mapping, MuscleModel::default())?;
    let e = enc.encode(&shape);
    let f = e.fapu;
    let j = Json {
        face,
        fapu: FapuJson {
            IRISD0: f.IRISD0,
            ES0: f.ES0,
            ENS0: f.ENS0,
            MNS0: f.MNS0,
            MW0: f.MW0,
        },
        faps: e
            .faps
            .iter()
            .map(|x| FapJson {
                id: x.id.get(),
                name: x.id.info().name,
                value: x.value,
                unit: x.id.info().unit.name(),
            })
            .collect(),
        intermediate: IntermediateJson {
            lip_depth_mw: e.intermediate.lip_depth_mw,
            jaw_theta_rad: e.intermediate.jaw_theta_rad,
            f1: e.intermediate.f1,
            f2: e.intermediate.f2,
            width_ratio: e.intermediate.width_ratio,
            eq8_width_ratio: e.intermediate.eq8_width_ratio,
            teeth_gap: e.intermediate.teeth_gap,
            muscles_degenerate: e.intermediate.muscles_degenerate,
        },
    };
    if a.json {
        println!("{}", serde_json::to_string(&j)?);
    } else {
        for x in &j.faps {
            println!("{:3} {:24} {:9.1} {}", x.id, x.name, x.value, x.unit);
        }
        println!(
            "lip depth (eq. 8) {:.2} MW/1024; jaw {:.4} rad; muscles f1 {:.3}, f2 {:.3}",
            j.intermediate.lip_depth_mw, j.intermediate.jaw_theta_rad, j.intermediate.f1, j.intermediate.f2
        );
    }
    Ok(ExitCode::SUCCESS)
}
