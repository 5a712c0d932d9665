//! The streaming performance on real espeak-ng: sentences arrive in order, each a whole number of frames, and joined
//! they make one performance whose audio and frames line up.
#![cfg(all(feature = "espeak", feature = "default-head"))]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code")]

use hypoface::{Face, Performance, SpeakSettings};

#[test]
fn sentences_stream_in_order_and_join_without_drift() {
    let face = Face::default_head().unwrap();
    let text = "Bob met Pam by the map. Is it far? Maybe not!";
    let settings = SpeakSettings::default();
    let stream = Performance::stream(text, &settings, &face.geometry).unwrap();
    assert_eq!(stream.sentence_count(), 3);
    let segments: Vec<_> = stream.map(Result::unwrap).collect();
    assert_eq!(segments.len(), 3);
    let (mut start_ms, mut first_frame) = (0.0, 0);
    for (k, s) in segments.iter().enumerate() {
        assert_eq!(s.index, k);
        assert!((s.start_ms - start_ms).abs() < 1e-6);
        assert_eq!(s.first_frame, first_frame);
        let p = &s.performance;
        // Whole frames of audio: the frames cover the audio exactly.
        let audio_frames = p.samples.len() as f64 / p.sample_rate as f64 * settings.fps;
        assert!(
            (audio_frames - p.stream.frames.len() as f64).abs() < 0.01,
            "{audio_frames}"
        );
        assert!(p.timeline.unknown.is_empty());
        start_ms += p.timeline.duration_ms;
        first_frame += p.stream.frames.len();
    }
    assert!(segments[1].performance.title.starts_with("Is it far?"));
    let joined = Performance::stream(text, &settings, &face.geometry)
        .unwrap()
        .join(text)
        .unwrap();
    assert!(first_frame > 30 && start_ms > 1000.0);
    // Joined, the audio and the frames line up: as many frames as the audio lasts.
    let audio_ms = joined.samples.len() as f64 * 1000.0 / joined.sample_rate as f64;
    assert!((joined.timeline.duration_ms - audio_ms).abs() < 1e-6);
    assert!((audio_ms * settings.fps / 1000.0 - joined.stream.frames.len() as f64).abs() < 0.01);
    assert_eq!(joined.timeline.words.len(), 11);
    // The same text streams to the same phonemes and words. (Not to the same samples: within one process espeak-ng
    // times a text it has spoken before a few milliseconds differently; `hypoface say`, one text per process, gives
    // the same bytes every run.)
    let again = Performance::stream(text, &settings, &face.geometry)
        .unwrap()
        .join(text)
        .unwrap();
    let symbols = |p: &Performance| p.timeline.phonemes.iter().map(|s| s.symbol.clone()).collect::<Vec<_>>();
    assert_eq!(symbols(&again), symbols(&joined));
    let words = |p: &Performance| p.timeline.words.iter().map(|w| w.text.clone()).collect::<Vec<_>>();
    assert_eq!(words(&again), words(&joined));
}

#[test]
fn an_empty_text_is_an_error_not_an_empty_stream() {
    let face = Face::default_head().unwrap();
    assert!(Performance::stream("  \n", &SpeakSettings::default(), &face.geometry).is_err());
}

#[test]
fn a_paced_stream_waits_for_playback_and_stops_when_closed() {
    use std::sync::mpsc::{RecvTimeoutError, channel};
    use std::time::Duration;
    let face = Face::default_head().unwrap();
    let text = "One sentence here. Then a second one. And a third.";
    let consume = |stream: hypoface::PerformanceStream| {
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            for s in stream {
                if tx.send(s.map(|s| s.index)).is_err() {
                    return;
                }
            }
        });
        rx
    };
    // Paced from the start (a lead set after `stream` returns may come after the worker passed the first sentence).
    let paced = || {
        let pacer = hypoface::StreamPacer::default();
        pacer.set_lead_ms(Some(1.0));
        let stream = Performance::stream_paced(text, &SpeakSettings::default(), &face.geometry, pacer).unwrap();
        (stream.pacer(), stream)
    };
    let (pacer, stream) = paced();
    assert_eq!(stream.sentence_count(), 3);
    let rx = consume(stream);
    assert_eq!(rx.recv_timeout(Duration::from_secs(20)).unwrap().unwrap(), 0);
    // Playback is at 0 and the second sentence starts more than 1 ms ahead: it is held back.
    assert!(matches!(
        rx.recv_timeout(Duration::from_millis(300)),
        Err(RecvTimeoutError::Timeout)
    ));
    pacer.set_position_ms(1e9);
    assert_eq!(rx.recv_timeout(Duration::from_secs(20)).unwrap().unwrap(), 1);
    assert_eq!(rx.recv_timeout(Duration::from_secs(20)).unwrap().unwrap(), 2);
    // Closed while it waits: the worker stops, the stream ends.
    let (pacer, stream) = paced();
    let rx = consume(stream);
    assert_eq!(rx.recv_timeout(Duration::from_secs(20)).unwrap().unwrap(), 0);
    pacer.close();
    assert!(matches!(
        rx.recv_timeout(Duration::from_secs(20)),
        Err(RecvTimeoutError::Disconnected)
    ));
}
