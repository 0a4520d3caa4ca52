//! The NREL 5-MW reference turbine (`models/nrel5mw/nrel5mw.mbd`) parked, generator locked,
//! against the full-system natural frequencies of Jonkman, Butterfield, Musial & Scott (2009),
//! *Definition of a 5-MW Reference Wind Turbine for Offshore System Development*,
//! NREL/TP-500-38060, Table 9-1 (FAST and ADAMS columns; a stationary rotor with a locked
//! generator, RotSpeed = 0, GenDOF = False, as J. Jonkman states in forums.nrel.gov topic 1462).
//!
//! Each mode is picked by what moves in it, not by its index: the share of its kinetic energy
//! (φᴴ M φ, per coordinate group) in the tower, the drivetrain twist and the blades; the
//! tower-top displacement (fore-aft x or side-to-side y, from the linear model's output
//! matrix); and for blade modes the tip deflection, flapwise (blade z) or edgewise (blade y),
//! split into multiblade components: collective, cosine (blade 1, at the top, against the
//! other two: the rotor pitches for flap, its centre moves sideways for edge, "yaw") and sine
//! (blades 2 and 3 against each other: rotor yaw for flap, vertical motion for edge, "pitch").
//!
//! Tolerance: 3 % of the ADAMS value and 5 % of the FAST value. ADAMS models the tower as a
//! beam with torsion and the blades as beams, as this model does; FAST has rigid-torsion
//! towers and two flap and one edge shape function per blade, and the two codes differ by up
//! to 6 % on these modes (1st asymmetric flap yaw 0.6664 vs 0.6296 Hz). Measured: at most
//! 2.0 % from ADAMS (1st asymmetric flap yaw) and 3.6 % from FAST (same mode).

// Index loops follow the matrices' indices.
#![allow(clippy::needless_range_loop)]

use crate::common;

/// Table 9-1 of NREL/TP-500-38060: (mode, FAST, ADAMS) in Hz, first modes.
const TABLE_9_1: [(&str, f64, f64); 8] = [
    ("tower fore-aft", 0.3240, 0.3195),
    ("tower side-to-side", 0.3120, 0.3164),
    ("drivetrain torsion", 0.6205, 0.6094),
    ("blade asymmetric flapwise yaw", 0.6664, 0.6296),
    ("blade asymmetric flapwise pitch", 0.6675, 0.6686),
    ("blade collective flap", 0.6993, 0.7019),
    ("blade asymmetric edgewise pitch", 1.0793, 1.0740),
    ("blade asymmetric edgewise yaw", 1.0898, 1.0877),
];

#[derive(Debug)]
struct Mode {
    f: f64,
    /// Kinetic-energy shares: tower, drivetrain twist, blades.
    tower: f64,
    drivetrain: f64,
    blades: f64,
    /// Tower-top fore-aft and side-to-side amplitudes.
    fa: f64,
    ss: f64,
    /// Tip amplitudes summed over the blades, flapwise and edgewise (squared).
    flap: f64,
    edge: f64,
    /// Multiblade components of the dominant (flap or edge) tip deflection: collective,
    /// cosine, sine (magnitudes).
    mbc: [f64; 3],
}

fn modes() -> Vec<Mode> {
    let s = common::compile(&common::model("nrel5mw/nrel5mw.mbd"), &[]);
    let program = &s.program;
    let parked = program.analyses.iter().position(|a| a.name == "parked").expect("analysis `parked`");
    let r = match mbdc::analysis::linearize(&s, parked) {
        Ok(r) => r,
        Err(d) => panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)),
    };
    let n = r.modes[0].shape.len();
    let group = |name: &str| name.split('.').next().unwrap().to_string();
    let groups: Vec<String> = r.states[..n].iter().map(|st| group(&st.name)).collect();
    let out = |name: &str| r.outputs.iter().position(|o| o.name == name).unwrap_or_else(|| panic!("no output {name}"));
    let (fa, ss) = (out("tower_top_disp.x"), out("tower_top_disp.y"));
    let tips: Vec<(usize, usize)> = (0..3).map(|b| (out(&format!("blade[{b}].tip.z")), out(&format!("blade[{b}].tip.y")))).collect();
    r.modes
        .iter()
        .map(|m| {
            let phi: Vec<(f64, f64)> = m.shape.clone();
            // Kinetic energy per coordinate: Re(conj(φ_i) (M φ)_i).
            let mut e = vec![0.0; n];
            for i in 0..n {
                let (mut re, mut im) = (0.0, 0.0);
                for j in 0..n {
                    re += r.mass[i][j] * phi[j].0;
                    im += r.mass[i][j] * phi[j].1;
                }
                e[i] = phi[i].0 * re + phi[i].1 * im;
            }
            let total: f64 = e.iter().sum();
            let share = |f: &dyn Fn(&str) -> bool| (0..n).filter(|&i| f(&groups[i])).map(|i| e[i]).sum::<f64>() / total;
            // Output amplitudes y = C[:, :n] φ (displacement outputs).
            let y = |row: usize| {
                let (mut re, mut im) = (0.0, 0.0);
                for j in 0..n {
                    re += r.c[row][j] * phi[j].0;
                    im += r.c[row][j] * phi[j].1;
                }
                (re, im)
            };
            let flap: Vec<(f64, f64)> = tips.iter().map(|t| y(t.0)).collect();
            let edge: Vec<(f64, f64)> = tips.iter().map(|t| y(t.1)).collect();
            let sq = |v: &[(f64, f64)]| v.iter().map(|(a, b)| a * a + b * b).sum::<f64>();
            let (fl, ed) = (sq(&flap), sq(&edge));
            let v = if fl > ed { &flap } else { &edge };
            let comp = |w: &dyn Fn(usize) -> f64| {
                let (re, im) = (0..3).fold((0.0, 0.0), |(a, b), k| (a + w(k) * v[k].0, b + w(k) * v[k].1));
                re.hypot(im)
            };
            let psi = |k: usize| 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            let mbc = [comp(&|_| 1.0 / 3.0), comp(&|k| 2.0 / 3.0 * psi(k).cos()), comp(&|k| -2.0 / 3.0 * psi(k).sin())];
            let (a, b) = y(fa);
            let (c, d) = y(ss);
            Mode {
                f: m.natural_frequency_hz,
                tower: share(&|g| g == "tower"),
                drivetrain: share(&|g| g == "shaft_twist"),
                blades: share(&|g| g.starts_with("blade")),
                fa: a.hypot(b),
                ss: c.hypot(d),
                flap: fl,
                edge: ed,
                mbc,
            }
        })
        .collect()
}

/// The lowest mode that satisfies `pick`.
fn lowest<'a>(modes: &'a [Mode], what: &str, pick: impl Fn(&Mode) -> bool) -> &'a Mode {
    modes.iter().find(|m| pick(m)).unwrap_or_else(|| panic!("no {what} mode among {modes:#?}"))
}

#[test]
fn parked_turbine_matches_table_9_1() {
    let modes = modes();
    let dominant = |m: &Mode, k: usize| (0..3).all(|j| j == k || m.mbc[k] > m.mbc[j]);
    let blade = |m: &Mode| m.blades > 0.5 && m.drivetrain < 0.25;
    let picked = [
        lowest(&modes, "tower fore-aft", |m| m.tower > 0.5 && m.fa > m.ss),
        lowest(&modes, "tower side-to-side", |m| m.tower > 0.5 && m.ss > m.fa),
        lowest(&modes, "drivetrain", |m| m.drivetrain > 0.25),
        lowest(&modes, "flap sine (rotor yaw)", |m| blade(m) && m.flap > m.edge && dominant(m, 2)),
        lowest(&modes, "flap cosine (rotor pitch)", |m| blade(m) && m.flap > m.edge && dominant(m, 1)),
        lowest(&modes, "flap collective", |m| blade(m) && m.flap > m.edge && dominant(m, 0)),
        lowest(&modes, "edge sine", |m| blade(m) && m.edge > m.flap && dominant(m, 2)),
        lowest(&modes, "edge cosine", |m| blade(m) && m.edge > m.flap && dominant(m, 1)),
    ];
    for ((name, fast, adams), m) in TABLE_9_1.iter().zip(picked) {
        let (ra, rf) = ((m.f - adams) / adams, (m.f - fast) / fast);
        eprintln!("{name:32} {:.4} Hz  (FAST {fast:.4}, ADAMS {adams:.4}: {:+.1} %, {:+.1} %)", m.f, 100.0 * rf, 100.0 * ra);
        assert!(ra.abs() < 0.03 && rf.abs() < 0.05, "{name}: {:.4} Hz vs FAST {fast}, ADAMS {adams} ({m:?})", m.f);
    }
}
