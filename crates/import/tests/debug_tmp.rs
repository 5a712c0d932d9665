mod support;
use support::*;
#[test]
fn dbg() {
    let head = mediapipe_face();
    let imp = hypoface_import::import_head(&head.file, &Default::default()).unwrap();
    let f = imp.feature_points_in_file();
    for n in [
        "2.1", "2.2", "2.3", "2.4", "2.5", "8.1", "8.2", "8.3", "8.4", "9.3", "9.15", "3.7", "3.8", "3.11", "3.12",
        "3.1", "3.3",
    ] {
        let id = n.parse().unwrap();
        println!("{n} truth {:.2} found {:.2}", head.truth[&id] * 10.0, f[&id] * 10.0);
    }
}
