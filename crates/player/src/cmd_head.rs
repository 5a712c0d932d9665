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
    /// Import a glTF (.glb/.gltf) or OBJ head: find which way it looks, its units and its MPEG-4 feature points,
    /// and save it for `--head` (DIR/head.json, DIR/head.glb).
    Import(ImportArgs),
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

/// Arguments of `hypoface head import`.
#[derive(Args)]
pub struct ImportArgs {
    /// The head: .glb, .gltf or .obj.
    file: PathBuf,
    /// Output folder (head.json, head.glb).
    #[arg(long)]
    out: PathBuf,
    /// Points to use instead of (or besides) the ones found: a JSON object from FDP id to a position in the file's
    /// coordinates (`{"2.2": [x, y, z]}`) or to a vertex of a named mesh (`{"9.3": {"mesh": "Head", "vertex": 812}}`).
    #[arg(long, value_name = "POINTS.json")]
    points: Option<PathBuf>,
    /// Import only what sits under this glTF node (its subtree), OBJ object or group, or mesh name: picks one of
    /// several heads in a scene.
    #[arg(long, value_name = "NAME")]
    node: Option<String>,
    /// Print the result as JSON (feature points in the file's own coordinates).
    #[arg(long)]
    json: bool,
}

/// Arguments of `hypoface bench import`.
#[derive(Args)]
pub struct BenchImportArgs {
    /// Heads to import (.glb, .gltf, .obj); none: the two built-in test heads.
    files: Vec<PathBuf>,
    /// Runs per head (the median is reported).
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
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
    /// Render this head instead of the default one: a folder `hypoface head import` wrote, or a glTF/OBJ file.
    #[arg(long, value_name = "DIR|FILE")]
    head: Option<PathBuf>,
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
        HeadCommand::Render(a) if a.head.is_some() => render_imported(a),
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
        HeadCommand::Import(a) => import(a),
        HeadCommand::Expressions(a) => expressions(a),
        HeadCommand::Blendshapes(a) => crate::cmd_gltf::blendshapes(a),
    }
}

/// `hypoface head render --head`: an imported head's three views (with `--overlay`, its points and net).
fn render_imported(a: &RenderArgs) -> anyhow::Result<ExitCode> {
    let path = a.head.as_ref().context("--head")?;
    let imported = hypoface::import::ImportedHead::open(path).with_context(|| format!("--head {}", path.display()))?;
    let face = hypoface::Face::from_imported(&imported).with_context(|| format!("--head {}", path.display()))?;
    let normals = face.normals(&face.mesh.positions)?;
    let colors = face.mesh.vertex_colors();
    let neutral = face.neutral_pose()?.points;
    let points: Vec<glam::Vec3> = face.feature_points.values().copied().collect();
    let confidence: Vec<f32> = face
        .feature_points
        .keys()
        .map(|id| imported.confidence.get(id).copied().unwrap_or(0.0))
        .collect();
    let views = hypoface_render::MeshViews {
        positions: &face.mesh.positions,
        normals: &normals,
        colors: &colors,
        triangles: &face.mesh.triangles,
        net: &face.net,
        net_points: &neutral,
        feature_points: &points,
        feature_point_confidence: &confidence,
    };
    for p in hypoface_render::render_mesh_views(&views, &a.out, a.overlay)? {
        println!("{}", p.display());
    }
    if let Some(y_mm) = a.zoom {
        // Aimed as on the default head (80 mm deep there: 27 mm behind its nose tip).
        let nose_tip_z = "9.3"
            .parse()
            .ok()
            .and_then(|id| face.feature_points.get(&id))
            .map_or(106.9, |p| p.z);
        let view = hypoface_render::View {
            target: glam::Vec3::new(0.0, y_mm, nose_tip_z - 27.0),
            distance: 160.0,
            ..hypoface_render::View::head(20.0, (640, 480))
        };
        let (img, _) = hypoface_render::render(&view, &face.mesh.positions, &normals, &colors, &face.mesh.triangles);
        let path = a.out.join("zoom.png");
        img.save(&path).with_context(|| path.display().to_string())?;
        println!("{}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `hypoface head import`: import, bind (to check that the head animates) and save.
fn import(a: &ImportArgs) -> anyhow::Result<ExitCode> {
    use hypoface::import::{ImportOptions, Scene, import_scene};
    let start = std::time::Instant::now();
    let scene = Scene::read(&a.file)?;
    let mut options = ImportOptions {
        node: a.node.clone(),
        ..Default::default()
    };
    if let Some(path) = &a.points {
        options.points = read_points(path, &scene)?;
    }
    let mut head = import_scene(&scene, &options)?;
    // Binding is part of the import: a head that cannot be bound is not saved.
    let face = hypoface::Face::from_imported(&head).context("binding the imported head")?;
    head.import_ms = start.elapsed().as_secs_f64() * 1e3;
    head.write_dir(&a.out)?;
    let mut summary = head.summary_json();
    summary["bound"] = face.binding.report.bound.into();
    summary["unbound"] = face.binding.report.unbound.into();
    let f = face.geometry.fapu;
    summary["fapu"] = serde_json::json!({
        "IRISD0": f.IRISD0, "ES0": f.ES0, "ENS0": f.ENS0, "MNS0": f.MNS0, "MW0": f.MW0,
    });
    summary["out"] = a.out.display().to_string().into();
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "{}: {} meshes, units {}, {} feature points ({} missing), fit {:.2} mm, {} bound / {} unbound vertices, {:.0} ms -> {}",
            a.file.display(),
            head.meshes.len(),
            summary["units"].as_str().unwrap_or("?"),
            head.feature_points.len(),
            head.missing.len(),
            head.fit_median_mm,
            face.binding.report.bound,
            face.binding.report.unbound,
            head.import_ms,
            a.out.display()
        );
        if !head.left_out.is_empty() {
            println!(
                "left out (separate objects beside the head): {}",
                head.left_out.join(", ")
            );
        }
        for t in &head.textures {
            println!("texture: {t}");
        }
        if !head.confidence_calibrated() {
            println!(
                "confidences: measured on heads the template fitted within {} mm; this one's fit is {:.2} mm, so \
                 they are likely too high",
                hypoface::import::CALIBRATED_FIT_MM,
                head.fit_median_mm
            );
        }
        let doubtful = head.points_to_check();
        if !doubtful.is_empty() {
            println!(
                "to check (confidence under {}; `hypoface play --head {} --edit-points` moves them): {}",
                hypoface::import::CHECK_BELOW_CONFIDENCE,
                a.out.display(),
                doubtful
                    .iter()
                    .map(|(id, c)| format!("{id} {:.2}", (c * 100.0).floor() / 100.0))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `hypoface bench import`.
pub fn bench_import(a: &BenchImportArgs) -> anyhow::Result<ExitCode> {
    use hypoface::import::test_heads::{VariantSpec, variant_head};
    use hypoface::import::{ImportOptions, Scene, Units, import_scene};
    anyhow::ensure!(a.runs > 0, "--runs must be > 0");
    let mut files = a.files.clone();
    if files.is_empty() {
        let dir = std::env::temp_dir().join("hypoface-bench-import");
        std::fs::create_dir_all(&dir).with_context(|| dir.display().to_string())?;
        for (name, cell_mm, body_vertices, units) in [
            ("head-50k.obj", 1.3, 0, Units::Cm),
            ("body-100k.obj", 1.15, 50_000, Units::M),
        ] {
            let head = variant_head(&VariantSpec {
                settings: vec!["mouth_width=52".into(), "nose_protrusion=21".into()],
                cell_mm,
                units,
                turn: glam::Quat::from_rotation_y(0.4),
                offset: glam::Vec3::new(0.0, 1.0, 0.0),
                eyes: true,
                body_vertices,
                levels: 3,
                filled_mouth_open_jaw: None,
                filled_eyes: false,
            })?;
            let path = dir.join(name);
            std::fs::write(&path, head.obj).with_context(|| path.display().to_string())?;
            files.push(path);
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mut rows = Vec::new();
    for file in &files {
        let (mut read, mut locate, mut bind, mut total) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut vertices = 0;
        for _ in 0..a.runs {
            let t0 = std::time::Instant::now();
            let scene = Scene::read(file)?;
            let t1 = std::time::Instant::now();
            let head = import_scene(&scene, &ImportOptions::default())?;
            let t2 = std::time::Instant::now();
            let face = hypoface::Face::from_imported(&head)?;
            let t3 = std::time::Instant::now();
            vertices = scene.vertex_count();
            std::hint::black_box(&face);
            read.push((t1 - t0).as_secs_f64() * 1e3);
            locate.push((t2 - t1).as_secs_f64() * 1e3);
            bind.push((t3 - t2).as_secs_f64() * 1e3);
            total.push((t3 - t0).as_secs_f64() * 1e3);
        }
        rows.push(serde_json::json!({
            "file": file.display().to_string(), "vertices": vertices, "runs": a.runs,
            "read_ms": median(read), "locate_ms": median(locate), "bind_ms": median(bind), "total_ms": median(total),
        }));
    }
    let threads = rayon::current_num_threads();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({"threads": threads, "heads": rows}))?
        );
    } else {
        println!("import + locate + bind, median of {} runs, {threads} threads:", a.runs);
        for r in &rows {
            println!(
                "  {:>7} vertices  read {:7.1} ms  locate {:7.1} ms  bind {:7.1} ms  total {:7.1} ms  {}",
                r["vertices"],
                r["read_ms"].as_f64().unwrap_or(0.0),
                r["locate_ms"].as_f64().unwrap_or(0.0),
                r["bind_ms"].as_f64().unwrap_or(0.0),
                r["total_ms"].as_f64().unwrap_or(0.0),
                r["file"].as_str().unwrap_or("")
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `--points`: FDP id → a position (file coordinates) or a vertex of a named mesh.
fn read_points(
    path: &std::path::Path,
    scene: &hypoface::import::Scene,
) -> anyhow::Result<std::collections::BTreeMap<hypoface::FeaturePointId, hypoface::Vec3>> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let json: serde_json::Value = serde_json::from_str(&text).with_context(|| path.display().to_string())?;
    let map = json
        .as_object()
        .with_context(|| format!("{}: a JSON object from FDP id to a point was expected", path.display()))?;
    let mut out = std::collections::BTreeMap::new();
    for (k, v) in map {
        let id: hypoface::FeaturePointId = k
            .parse()
            .map_err(|e| anyhow::anyhow!("{}: {k:?} is not a feature point id: {e}", path.display()))?;
        let p = if let Some(a) = v.as_array() {
            let c: Vec<f32> = a.iter().filter_map(|x| x.as_f64()).map(|x| x as f32).collect();
            anyhow::ensure!(c.len() == 3, "{}: {k}: [x, y, z] was expected", path.display());
            hypoface::Vec3::new(c[0], c[1], c[2])
        } else {
            let mesh = v["mesh"]
                .as_str()
                .with_context(|| format!("{}: {k}: \"mesh\" was expected", path.display()))?;
            let vertex = v["vertex"]
                .as_u64()
                .with_context(|| format!("{}: {k}: \"vertex\" was expected", path.display()))?;
            let m = scene
                .meshes
                .iter()
                .find(|m| m.name == mesh)
                .with_context(|| format!("{}: {k}: the file has no mesh {mesh:?}", path.display()))?;
            *m.positions.get(vertex as usize).with_context(|| {
                format!(
                    "{}: {k}: mesh {mesh:?} has {} vertices",
                    path.display(),
                    m.positions.len()
                )
            })?
        };
        out.insert(id, p);
    }
    Ok(out)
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
