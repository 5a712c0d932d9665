//! The standard hypothetical-face net (the paper's Fig. 2 over MPEG-4 feature-point ids): 9 regions, 50 four-sided subregions (some with a side shrunk to a
//! point, the paper's n = 0 curve) spanned over MPEG-4 feature points. Data, not geometry: any face that has these
//! feature points (the default head, an imported mesh) loads it with [`crate::FaceNet::standard`]. Authored for the face's left half and the
//! midline; the right half is its mirror image. The lip line is a region boundary (upper and lower lips are
//! separate surfaces meeting at the corners 2.4/2.5 and 8.3/8.4) and each eye opening sits in its own ring.

use std::collections::BTreeMap;

use crate::{CoreError, FeaturePointId};
use crate::{CurveDef, FaceNet, NET_FORMAT, NetFile, PartLabel, PatchDef, RegionDef};

/// A patch as four point lists: b1 P10→P20 (v = 0), b2 P10→P40 (u = 0), b3 P40→P30 (v = 1), b4 P20→P30 (u = 1).
struct P {
    id: &'static str,
    region: &'static str,
    sides: [&'static [&'static str]; 4],
    parts: &'static [PartLabel],
    /// Left half (mirrored to the right) or spanning the midline (once).
    mirrored: bool,
}

use PartLabel::{LowerEyelid as LE, LowerLip as LL, MouthCavity as MC, Skin as S, UpperEyelid as UE, UpperLip as UL};

const PATCHES: &[P] = &[
    // Forehead.
    P {
        id: "forehead_mid",
        region: "forehead",
        sides: [
            &["4.2", "4.1"],
            &["4.2", "11.2"],
            &["11.2", "11.1", "11.3"],
            &["4.1", "11.3"],
        ],
        parts: &[S],
        mirrored: false,
    },
    P {
        id: "forehead",
        region: "forehead",
        sides: [&["4.1", "4.3", "4.5"], &["4.1", "11.3"], &["11.3"], &["4.5", "11.3"]],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "glabella",
        region: "forehead",
        sides: [&["9.6", "9.7"], &["9.6", "4.2"], &["4.2", "4.1"], &["9.7", "4.1"]],
        parts: &[S],
        mirrored: false,
    },
    // Scalp.
    P {
        id: "scalp_top",
        region: "scalp",
        sides: [
            &["11.2", "11.1", "11.3"],
            &["11.2", "11.4"],
            &["11.4"],
            &["11.3", "11.4"],
        ],
        parts: &[S],
        mirrored: false,
    },
    P {
        id: "scalp",
        region: "scalp",
        sides: [
            &["10.1", "11.6"],
            &["10.1", "11.3"],
            &["11.3", "11.4"],
            &["11.6", "11.4"],
        ],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "temple",
        region: "scalp",
        sides: [&["4.5", "10.9"], &["4.5", "11.3"], &["11.3", "10.1"], &["10.9", "10.1"]],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "behind_ear",
        region: "scalp",
        sides: [
            &["10.5", "11.6"],
            &["10.5", "10.3", "10.1"],
            &["10.1", "11.6"],
            &["11.6"],
        ],
        parts: &[S],
        mirrored: true,
    },
    // Eye rings.
    P {
        id: "upper_eyelid",
        region: "eye",
        sides: [
            &["3.11", "3.1", "3.7"],
            &["3.11", "4.1"],
            &["4.1", "4.3", "4.5"],
            &["3.7", "4.5"],
        ],
        parts: &[S, UE],
        mirrored: true,
    },
    P {
        id: "lower_eyelid",
        region: "eye",
        sides: [
            &["9.13", "5.3"],
            &["9.13", "3.11"],
            &["3.11", "3.3", "3.7"],
            &["5.3", "3.7"],
        ],
        parts: &[S, LE],
        mirrored: true,
    },
    P {
        id: "eye_outer",
        region: "eye",
        sides: [&["3.7", "10.9"], &["3.7", "4.5"], &["4.5", "10.9"], &["10.9"]],
        parts: &[S, UE, LE],
        mirrored: true,
    },
    // Nose.
    P {
        id: "bridge_mid",
        region: "nose",
        sides: [&["9.12"], &["9.12", "9.6"], &["9.6", "9.7"], &["9.12", "9.7"]],
        parts: &[S],
        mirrored: false,
    },
    P {
        id: "bridge",
        region: "nose",
        sides: [&["9.12", "9.13"], &["9.12", "9.7"], &["9.7"], &["9.13", "9.7"]],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "nose_side",
        region: "nose",
        sides: [&["9.13", "3.11"], &["9.13", "9.7"], &["9.7", "4.1"], &["3.11", "4.1"]],
        parts: &[S, UE, LE],
        mirrored: true,
    },
    P {
        id: "nose_tip",
        region: "nose",
        sides: [&["9.3", "9.1"], &["9.3", "9.12"], &["9.12", "9.13"], &["9.1", "9.13"]],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "nose_under",
        region: "nose",
        sides: [&["9.15", "9.5"], &["9.15", "9.3"], &["9.3", "9.1"], &["9.5", "9.1"]],
        parts: &[S],
        mirrored: true,
    },
    // Cheeks.
    P {
        id: "cheek_upper",
        region: "cheek",
        sides: [&["9.1", "5.1"], &["9.1", "9.13"], &["9.13", "5.3"], &["5.1", "5.3"]],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "cheek_outer",
        region: "cheek",
        sides: [&["5.1", "2.13"], &["5.1", "5.3"], &["5.3"], &["2.13", "5.3"]],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "cheek_lower",
        region: "cheek",
        sides: [&["2.11", "2.13"], &["2.11", "8.3"], &["8.3", "5.1"], &["2.13", "5.1"]],
        parts: &[S, UL, LL],
        mirrored: true,
    },
    P {
        id: "nasolabial",
        region: "cheek",
        sides: [&["8.3", "5.1"], &["8.3", "9.5"], &["9.5", "9.1"], &["5.1", "9.1"]],
        parts: &[S, UL],
        mirrored: true,
    },
    P {
        id: "side_upper",
        region: "cheek",
        sides: [&["5.3", "10.7"], &["5.3", "3.7"], &["3.7", "10.9"], &["10.7", "10.9"]],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "side_lower",
        region: "cheek",
        sides: [&["2.13", "10.5"], &["2.13", "5.3"], &["5.3", "10.7"], &["10.5", "10.7"]],
        parts: &[S],
        mirrored: true,
    },
    // Upper lip: the red lip and the skin above it.
    P {
        id: "upper_lip",
        region: "upper_lip",
        sides: [
            &["2.2", "2.6", "2.4"],
            &["2.2", "8.1"],
            &["8.1", "8.10", "8.5", "8.3"],
            &["2.4", "8.3"],
        ],
        parts: &[UL, MC],
        mirrored: true,
    },
    P {
        id: "philtrum",
        region: "upper_lip",
        sides: [
            &["8.1", "8.10", "8.5", "8.3"],
            &["8.1", "9.15"],
            &["9.15", "9.5"],
            &["8.3", "9.5"],
        ],
        parts: &[S, UL],
        mirrored: true,
    },
    // Lower lip, chin and jaw.
    P {
        id: "lower_lip",
        region: "lower_lip",
        sides: [
            &["8.2", "8.7", "8.3"],
            &["8.2", "2.3"],
            &["2.3", "2.8", "2.4"],
            &["8.3", "2.4"],
        ],
        parts: &[LL, MC],
        mirrored: true,
    },
    P {
        id: "below_lip",
        region: "lower_lip",
        sides: [
            &["2.10", "2.11"],
            &["2.10", "8.2"],
            &["8.2", "8.7", "8.3"],
            &["2.11", "8.3"],
        ],
        parts: &[S, LL],
        mirrored: true,
    },
    P {
        id: "chin",
        region: "lower_lip",
        sides: [&["2.1", "2.11"], &["2.1", "2.10"], &["2.10", "2.11"], &["2.11"]],
        parts: &[S],
        mirrored: true,
    },
    P {
        id: "under_jaw",
        region: "lower_lip",
        sides: [&["2.1", "2.13"], &["2.1", "2.11"], &["2.11"], &["2.13", "2.11"]],
        parts: &[S],
        mirrored: true,
    },
];

/// The right-hand partner of a feature point given by name (itself on the midline; a name that is no feature point
/// comes back as it is): [`FeaturePointId::mirrored`].
pub fn mirror_point(name: &str) -> String {
    match name.parse::<FeaturePointId>() {
        Ok(p) => p.mirrored().to_string(),
        Err(_) => name.to_owned(),
    }
}

impl FaceNet {
    /// The standard net ([`standard_net_file`]), ready to evaluate.
    pub fn standard() -> Result<FaceNet, CoreError> {
        FaceNet::from_file(standard_net_file())
    }
}

/// The standard net as a file: 50 patches in 9 regions over the MPEG-4 feature points, authored for the face's left
/// half and the midline and mirrored to the right.
pub fn standard_net_file() -> NetFile {
    let mut curves: Vec<CurveDef> = Vec::new();
    let mut by_points: BTreeMap<Vec<String>, String> = BTreeMap::new();
    let mut curve_ref = |pts: Vec<String>| -> String {
        if let Some(id) = by_points.get(&pts) {
            return id.clone();
        }
        let rev: Vec<String> = pts.iter().rev().cloned().collect();
        if let Some(id) = by_points.get(&rev) {
            return format!("-{id}");
        }
        let id = format!("c{}_{}", curves.len(), pts.join("_"));
        by_points.insert(pts.clone(), id.clone());
        curves.push(CurveDef {
            id: id.clone(),
            points: pts,
        });
        id
    };
    let mut regions: Vec<RegionDef> = Vec::new();
    let names = ["forehead", "scalp", "eye", "nose", "cheek", "upper_lip", "lower_lip"];
    let mut region_patches: BTreeMap<String, Vec<PatchDef>> = BTreeMap::new();
    for p in PATCHES {
        let own = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        let mut variants = vec![(p.id.to_string(), p.region.to_string(), p.sides.map(own))];
        if p.mirrored {
            let m = |s: &[&str]| s.iter().map(|x| mirror_point(x)).collect::<Vec<_>>();
            let rev = |mut v: Vec<String>| {
                v.reverse();
                v
            };
            let [b1, b2, b3, b4] = p.sides;
            variants = vec![
                (format!("{}_l", p.id), region_name(p.region, "left"), p.sides.map(own)),
                (
                    format!("{}_r", p.id),
                    region_name(p.region, "right"),
                    [rev(m(b1)), m(b4), rev(m(b3)), m(b2)],
                ),
            ];
        }
        for (id, region, [b1, b2, b3, b4]) in variants {
            let patch = PatchDef {
                id,
                b1: curve_ref(b1),
                b2: curve_ref(b2),
                b3: curve_ref(b3),
                b4: curve_ref(b4),
                parts: p.parts.to_vec(),
            };
            region_patches.entry(region).or_default().push(patch);
        }
    }
    for base in names {
        for suffix in ["", "_left", "_right"] {
            let name = format!("{base}{suffix}");
            if let Some(patches) = region_patches.remove(&name) {
                regions.push(RegionDef { id: name, patches });
            }
        }
    }
    let mut points: Vec<String> = curves.iter().flat_map(|c| c.points.iter().cloned()).collect();
    points.sort_by_key(|p| p.parse::<FeaturePointId>().ok());
    points.dedup();
    NetFile {
        format: NET_FORMAT.into(),
        version: 1,
        tension: 1.0,
        points,
        curves,
        chains: Vec::new(),
        regions,
    }
}

fn region_name(region: &str, side: &str) -> String {
    // Forehead, scalp, nose and the lips span the midline: one region each. Eyes and cheeks have a left and a right.
    match region {
        "eye" | "cheek" => format!("{region}_{side}"),
        r => r.to_owned(),
    }
}
