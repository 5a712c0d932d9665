//! `hypoface bench stream`: how soon a long text can start playing. The library's streaming form
//! (`Performance::stream`, sentence by sentence on a worker thread) against the whole-text form (`Performance::speak`)
//! in the same process, runs interleaved, medians reported.

use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use hypoface::{Face, Performance, SpeakSettings};
use serde::Serialize;

/// A long text of about 3,000 characters (about three minutes of speech).
pub const LONG_TEXT: &str = "The harbour was quiet before dawn. A few gulls walked along the wet stones, and the fishing boats \
rocked against their ropes. Old Mara opened the shutters of her shop and looked at the sky. Would the rain hold off \
until noon? She hoped so, because the market needed dry weather. Her grandson Pablo arrived with a basket of bread, \
still warm from the bakery on the hill. They shared a cup of coffee and watched the lighthouse blink its last few \
turns. Then the first customers came: a teacher who wanted matches, a sailor looking for rope, and two children who \
only wanted to see the parrot. The parrot, of course, said nothing at all. It never spoke when people were watching. \
By nine o'clock the square was full. Farmers brought cheese, plums, beans and bright red peppers. A man with a violin \
played by the fountain, badly but with feeling. Somebody laughed; somebody else argued about the price of fish. Mara \
sold twelve lamps, four blankets and a clock that had not worked for years. Pablo counted the coins twice, to be sure. \
At midday the clouds finally broke. Everyone ran for the arcades, holding bags over their heads, and the violinist \
kept playing under the bridge. Thunder rolled over the bay. In the shop it smelled of wax and old paper. Mara told \
Pablo about the winter of the great storm, when the sea came up into the square and the boats floated between the \
houses. He had heard the story many times. He did not mind. By evening the sky was clear and green, and the lamps \
along the quay were lit one by one. The boats went out again, their engines humming. Mara closed the shutters, \
counted the day's money, and decided it had been a good day after all. Tomorrow there would be another market, \
another argument about fish, and perhaps, if they were lucky, a word from the parrot. Pablo walked home past the \
bakery, past the school and the church, and up the steep street to the top of the hill. From there he could see the \
whole town: the roofs, the quay, the lighthouse and the dark water beyond. He thought about the sailors far out at \
sea, about the storm his grandmother remembered, and about the places he might visit one day. Maybe he would build a \
boat of his own. Maybe he would sail to the islands in the south, where the water was warm and the fish were blue. \
Or maybe he would stay, and open the shop every morning, and watch the gulls walk along the stones. The next day began \
with fog. Nobody could see the lighthouse, only hear its horn, low and patient, every thirty seconds. Mara lit the lamps \
early and put the kettle on. A stranger came in, shaking water from a long grey coat, and asked whether she sold maps \
of the coast. She did, in a drawer nobody had opened for a decade. The stranger spread one on the counter, traced a \
line with a finger from the harbour to a small island, and asked how long the crossing took. Three hours, said Mara, \
if the wind is kind. And if it is not? Then you stay at home, she said, and drink coffee. The stranger laughed and \
bought the map anyway.";

/// Arguments of `hypoface bench stream`.
#[derive(Args)]
pub struct BenchStreamArgs {
    /// Runs of each form (interleaved); medians are reported.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// The text (default: a paragraph of about 3,000 characters).
    #[arg(long)]
    text: Option<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report {
    characters: usize,
    sentences: usize,
    speech_s: f64,
    runs: usize,
    first_segment_ms: f64,
    all_segments_ms: f64,
    whole_text_ms: f64,
    first_over_whole: f64,
}

/// Runs the benchmark.
pub fn bench_stream(a: &BenchStreamArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(a.runs > 0, "--runs must be > 0");
    let text = a.text.as_deref().unwrap_or(LONG_TEXT);
    let face = Face::default_head()?;
    let settings = SpeakSettings::default();
    let (mut first, mut all, mut whole) = (Vec::new(), Vec::new(), Vec::new());
    let (mut sentences, mut speech_s) = (0, 0.0);
    for _ in 0..a.runs {
        let t = Instant::now();
        let mut stream = Performance::stream(text, &settings, &face.geometry)?;
        sentences = stream.sentence_count();
        let head = stream.next().ok_or_else(|| anyhow::anyhow!("no sentence came"))??;
        first.push(t.elapsed().as_secs_f64() * 1e3);
        let mut last_ms = head.start_ms + head.performance.timeline.duration_ms;
        for s in stream {
            let s = s?;
            last_ms = s.start_ms + s.performance.timeline.duration_ms;
        }
        all.push(t.elapsed().as_secs_f64() * 1e3);
        speech_s = last_ms / 1000.0;
        let t = Instant::now();
        let p = Performance::speak(text, &settings, &face.geometry)?;
        whole.push(t.elapsed().as_secs_f64() * 1e3);
        anyhow::ensure!(!p.stream.frames.is_empty(), "no frames");
    }
    let r = Report {
        characters: text.chars().count(),
        sentences,
        speech_s,
        runs: a.runs,
        first_segment_ms: crate::median(first),
        all_segments_ms: crate::median(all),
        whole_text_ms: crate::median(whole),
        first_over_whole: 0.0,
    };
    let r = Report {
        first_over_whole: r.first_segment_ms / r.whole_text_ms,
        ..r
    };
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{} characters, {} sentences, {:.1} s of speech: first sentence ready in {:.1} ms (all in {:.1} ms); the whole text at once {:.1} ms ({:.3}x); medians of {} runs",
            r.characters,
            r.sentences,
            r.speech_s,
            r.first_segment_ms,
            r.all_segments_ms,
            r.whole_text_ms,
            r.first_over_whole,
            r.runs
        );
    }
    Ok(ExitCode::SUCCESS)
}
