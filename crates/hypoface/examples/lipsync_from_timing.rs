//! Lip sync without espeak-ng (and without the GPL): mouth cues from Rhubarb Lip Sync (or timing from Amazon Polly,
//! Azure, MBROLA …) → FAP stream → the default head's vertices. Builds with `--no-default-features`.
//!
//! `cargo run -p hypoface --no-default-features --features default-head --example lipsync_from_timing [FILE.tsv]`
use hypoface::lipsync::import_rhubarb_tsv;
use hypoface::{Face, FapId, Performance, SpeakSettings};

/// "Bob met Pam", as Rhubarb writes its TSV: seconds, then the mouth shape (A closed … F rounded, X at rest).
const CUES: &str =
    "0.00\tX\n0.20\tA\n0.32\tD\n0.50\tA\n0.60\tC\n0.78\tB\n0.90\tA\n1.02\tD\n1.20\tA\n1.40\tX\n1.60\tX\n";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let tsv = match std::env::args().nth(1) {
        Some(path) => std::fs::read_to_string(path)?,
        None => CUES.to_string(),
    };
    let timeline = import_rhubarb_tsv(&tsv)?;
    let face = Face::default_head()?;
    let settings = SpeakSettings {
        behaviour: false,
        ..SpeakSettings::default()
    };
    let performance = Performance::from_timeline("Bob met Pam", timeline, Vec::new(), &settings, &face.geometry)?;
    let mut vertices = face.mesh.positions.clone();
    let chin = face.feature_vertices[&"2.1".parse()?] as usize;
    let (mut lowest, mut open_frames) = (0.0f32, 0);
    for frame in &performance.stream.frames {
        face.deform(&face.pose(frame)?, &mut vertices)?;
        lowest = lowest.max(face.mesh.positions[chin].y - vertices[chin].y);
        open_frames += usize::from(frame.get(FapId::OPEN_JAW).unwrap_or(0.0) > 0.0);
    }
    println!(
        "{} frames at {} fps from {} mouth cues; the jaw opens on {open_frames} of them, the chin drops up to {lowest:.1} mm",
        performance.stream.frames.len(),
        performance.stream.fps,
        tsv.lines().count()
    );
    Ok(())
}
