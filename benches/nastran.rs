//! NASTRAN import speed: a 40 320-DOF deck (a 12 × 8 × 70 grid frame of CBARs: 6720 GRIDs,
//! 18 664 CBARs along the three grid directions, PBAR, MAT1, SPC1 at the base) written to a
//! temporary file, then read (fields, cards) and converted to a mesh. Target: ≤ 0.2 s for
//! both together.
//!
//! Run: `cargo bench --bench nastran` (a few seconds).

use mbdc::fem::nastran::{self, Units};
use std::fmt::Write as _;
use std::hint::black_box;
use std::time::Instant;

const NX: usize = 12;
const NY: usize = 8;
const NZ: usize = 70;

/// The frame deck in small-field format.
fn frame_deck() -> String {
    let id = |i: usize, j: usize, k: usize| 1 + i + NX * (j + NY * k);
    let mut s = String::from("$ 12 x 8 x 70 frame of CBARs\nBEGIN BULK\n");
    for k in 0..NZ {
        for j in 0..NY {
            for i in 0..NX {
                let (x, y, z) = (0.5 * i as f64, 0.5 * j as f64, 0.25 * k as f64);
                writeln!(s, "GRID    {:<8}        {:<8}{:<8}{:<8}", id(i, j, k), fmt(x), fmt(y), fmt(z)).unwrap();
            }
        }
    }
    let mut eid = 0;
    let mut bar = |s: &mut String, a: usize, b: usize, v: &str| {
        eid += 1;
        writeln!(s, "CBAR    {eid:<8}1       {a:<8}{b:<8}{v}").unwrap();
    };
    for k in 0..NZ {
        for j in 0..NY {
            for i in 0..NX {
                let a = id(i, j, k);
                if i + 1 < NX {
                    bar(&mut s, a, id(i + 1, j, k), "0.      0.      1.");
                }
                if j + 1 < NY {
                    bar(&mut s, a, id(i, j + 1, k), "0.      0.      1.");
                }
                if k + 1 < NZ {
                    bar(&mut s, a, id(i, j, k + 1), "1.      0.      0.");
                }
            }
        }
    }
    assert_eq!(eid, 18_664);
    s.push_str("PBAR    1       1       1.-3    2.-7    3.-7    4.-7\nMAT1    1       2.1+11          .3      7850.\n");
    s.push_str(&format!("SPC1    1       123456  1       THRU    {}\nENDDATA\n", NX * NY));
    s
}

fn fmt(v: f64) -> String {
    format!("{v:.3}")
}

fn main() {
    let path = std::env::temp_dir().join(format!("mbdc-bench-frame-{}.bdf", std::process::id()));
    std::fs::write(&path, frame_deck()).expect("write the deck");
    let run = || {
        let bulk = nastran::read(&path).expect("the frame deck reads");
        nastran::to_mesh(&bulk, &Units::SI, None).expect("the frame deck converts")
    };
    let mesh = run();
    assert_eq!((mesh.nodes.len(), mesh.elements.len(), mesh.ndof()), (6720, 18_664, 40_320));
    let mut t: Vec<f64> = (0..15)
        .map(|_| {
            let s = Instant::now();
            black_box(run());
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    let bytes = std::fs::metadata(&path).map_or(0, |m| m.len());
    std::fs::remove_file(&path).ok();
    println!("| deck | size | read + convert (median of 15) | target |");
    println!("|---|---|---|---|");
    println!(
        "| 12×8×70 CBAR frame, 6720 GRIDs, 18 664 CBARs, 40 320 DOFs | {:.1} MB | {:.1} ms | ≤ 200 ms |",
        bytes as f64 / 1e6,
        t[7] * 1e3
    );
}
