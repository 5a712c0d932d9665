//! Weight tracks of a real performance (espeak-ng speech on the default head): the ARKit fit keeps the lips sealed at
//! every p, b and m (the weights' own FAPs close them), blinks reach 1 on one side at a time, the Oculus visemes hold
//! PP at the bilabials, and the files say what they hold.
#![cfg(all(feature = "espeak", feature = "default-head"))]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use hypoface::{ARKIT_NAMES, ArkitSolver, ArkitTable, Face, FapFrame, FapId, Performance, SpeakSettings};

fn gap_mns0(face: &Face, frame: &FapFrame) -> f32 {
    let posed = face.geometry.apply(frame);
    let id = |n: &str| n.parse().unwrap();
    posed.points[&id("2.2")].distance(posed.points[&id("2.3")]) / face.geometry.fapu.MNS0
}

#[test]
fn the_arkit_fit_seals_every_bilabial_and_blinks_fully() {
    let face = Face::default_head().unwrap();
    let p = Performance::speak(
        "Maybe Bob will bring the map. Impossible problems become possible.",
        &SpeakSettings::default(),
        &face.geometry,
    )
    .unwrap();
    let track = p.arkit_weights(&face.geometry).unwrap();
    assert_eq!(track.names.len(), 52);
    assert_eq!(track.frames.len(), p.stream.frames.len());
    let solver = ArkitSolver::new(&face.geometry, &ArkitTable::builtin()).unwrap();
    let fps = f64::from(p.stream.fps);
    let (jaw, close) = (17, 18);
    assert_eq!((ARKIT_NAMES[jaw], ARKIT_NAMES[close]), ("jawOpen", "mouthClose"));
    let mut bilabials = 0;
    for s in p.timeline.phonemes.iter().filter(|s| s.viseme == 1) {
        let first = ((s.end_ms - (1000.0 / fps).max(50.0)) * fps / 1000.0).ceil().max(0.0) as usize;
        let last = ((s.end_ms * fps / 1000.0).floor() as usize).min(track.frames.len() - 1);
        let best = (first..=last)
            .map(|k| gap_mns0(&face, &solver.faps(&track.frames[k]).unwrap()))
            .fold(f32::INFINITY, f32::min);
        assert!(
            best <= 0.05,
            "/{}/ at {:.0} ms: the weights leave the lips {best:.3} MNS0 apart",
            s.symbol,
            s.start_ms
        );
        bilabials += 1;
    }
    assert!(bilabials >= 8, "{bilabials}");
    for w in &track.frames {
        assert!(w.iter().all(|x| (0.0..=1.0).contains(x)), "{w:?}");
        assert!(w[close] <= w[jaw] + 1e-6, "mouthClose above jawOpen: {w:?}");
    }
    // A blink's middle frame (the lids fully closed by the behaviour) fits eyeBlink 1 on both sides.
    for (k, f) in p.stream.frames.iter().enumerate() {
        if f.get(FapId::CLOSE_T_L_EYELID).unwrap_or(0.0) >= 1000.0 {
            assert!(track.weight(k, "eyeBlinkLeft") > 0.95 && track.weight(k, "eyeBlinkRight") > 0.95);
        }
    }
    // One side alone: the other stays open.
    let mut wink = FapFrame::new();
    wink.set(FapId::CLOSE_T_L_EYELID, 1024.0).unwrap();
    wink.set(FapId::CLOSE_B_L_EYELID, 205.0).unwrap();
    let (w, residual) = solver.solve(&wink, None);
    assert!(w[0] > 0.98 && w[7] < 0.02, "left {} right {}", w[0], w[7]);
    assert!(residual < 0.05, "{residual}");
    // The residual is reported per frame and small next to the motion it fits.
    let r = track.residual.as_ref().unwrap();
    let mean = r.iter().sum::<f32>() / r.len() as f32;
    assert!(mean < 1.5, "mean residual {mean} mm");
}

#[test]
fn oculus_vrm_and_rhubarb_tracks_follow_the_visemes() {
    let face = Face::default_head().unwrap();
    let p = Performance::speak("Bob met Pam by the map.", &SpeakSettings::default(), &face.geometry).unwrap();
    let o = p.oculus_weights();
    assert_eq!(o.names[1], "PP");
    for (k, w) in o.frames.iter().enumerate() {
        assert!(w.iter().sum::<f32>() <= 1.0 + 1e-5, "frame {k}: {w:?}");
    }
    let fps = f64::from(p.stream.fps);
    for s in p
        .timeline
        .phonemes
        .iter()
        .filter(|s| s.viseme == 1 && s.end_ms - s.start_ms > 2000.0 / fps)
    {
        let k = (((s.start_ms + s.end_ms) / 2.0) * fps / 1000.0).round() as usize;
        assert!(
            o.weight(k, "PP") >= 0.5,
            "/{}/ at {:.0} ms: PP {}",
            s.symbol,
            s.start_ms,
            o.weight(k, "PP")
        );
    }
    let v = p.vrm_weights(&face.geometry).unwrap();
    assert_eq!(v.names.len(), 17);
    assert!(v.frames.iter().any(|w| w[0] > 0.5), "aa never opens");
    let cues = p.rhubarb_cues();
    let first: Vec<&str> = cues.lines().take(3).collect();
    assert!(first[0].ends_with("\tX") || first[0].ends_with("\tA"), "{cues}");
    assert!(
        cues.lines().any(|l| l.ends_with("\tA")) && cues.lines().any(|l| l.ends_with("\tD")),
        "{cues}"
    );
    // CSV: the header and one row per frame.
    let csv = o.to_csv();
    assert!(csv.starts_with("t_ms,sil,PP,FF,TH,DD,kk,CH,SS,nn,RR,aa,E,ih,oh,ou\n"));
    assert_eq!(csv.lines().count(), o.frames.len() + 1);
}
