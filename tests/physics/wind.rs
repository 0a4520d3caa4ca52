//! Wind: the TurbSim full-field reader and writer, the field's DAG operation (interpolation,
//! Taylor's frozen turbulence, derivatives, the three back ends) and the IEC 61400-1 events
//! of `std::wind`.

use crate::common;
use mbdc::backend::tape::{Layout, Tape};
use mbdc::backend::{cranelift, jit, Backend, Compiled, Interpreted, Kernel};
use mbdc::eqn::{deriv, Dag, NodeId, Var};
use mbdc::wind::{self, turbsim, TurbSimError, TurbSimField};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::common::Rng;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc_wind_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A field of `ny` × `nz` points over `nt` steps with the samples `f(it, iz, iy, k)`.
fn field(ny: usize, nz: usize, nt: usize, periodic: bool, f: impl Fn(usize, usize, usize, usize) -> f64) -> TurbSimField {
    let (dt, dy, dz) = (0.05, 4.0, 3.0);
    let mut velocity = Vec::with_capacity(nt * nz * ny * 3);
    for it in 0..nt {
        for iz in 0..nz {
            for iy in 0..ny {
                for k in 0..3 {
                    velocity.push(f(it, iz, iy, k) as f32);
                }
            }
        }
    }
    let f = TurbSimField {
        dt,
        dy,
        dz,
        y0: -0.5 * (ny - 1) as f64 * dy,
        z0: 90.0 - 0.5 * (nz - 1) as f64 * dz,
        ny,
        nz,
        nt,
        mean_speed: 11.4,
        hub_height: 90.0,
        periodic,
        velocity,
        n_tower: 2,
        tower: (0..nt * 6).map(|i| (i % 7) as f32 * 0.5).collect(),
        description: "synthetic field of mbdc's tests".into(),
    };
    f.check().unwrap();
    f
}

/// A synthetic turbulent field: u = U + σ_u n, v = σ_v n, w = σ_w n with independent normal
/// samples n (seeded), U = 11.4 m/s, turbulence intensity σ_u / U = 0.16 and the IEC Kaimal
/// ratios σ_v = 0.8 σ_u, σ_w = 0.5 σ_u (IEC 61400-1 ed. 3, annex B, table B.1).
fn turbulent(nt: usize) -> TurbSimField {
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let n: Vec<f64> = (0..nt * 5 * 7 * 3).map(|_| rng.normal()).collect();
    let su = 0.16 * 11.4;
    field(7, 5, nt, true, |it, iz, iy, k| {
        let x = n[((it * 5 + iz) * 7 + iy) * 3 + k];
        [11.4 + su * x, 0.8 * su * x, 0.5 * su * x][k]
    })
}

/// Mean and standard deviation of component k over all samples.
fn stats(f: &TurbSimField, k: usize) -> (f64, f64) {
    let v: Vec<f64> = f.velocity.iter().skip(k).step_by(3).map(|x| *x as f64).collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
    (mean, var.sqrt())
}

/// The 16-bit step of component k, (max − min) / 65535 over the grid and the tower (the
/// writer scales each component over both), with 0.1 % for the single-precision scale.
fn step(f: &TurbSimField, k: usize) -> f64 {
    let all = f.velocity.iter().skip(k).step_by(3).chain(f.tower.iter().skip(k).step_by(3));
    let (lo, hi) = all.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
    (hi - lo) as f64 / 65535.0 * 1.001
}

/// Writing and reading back keeps the header and every sample within half a 16-bit step of
/// its component (rounding to the nearest integer); the synthetic field's mean speed and
/// turbulence intensity come back as made: the mean within 4 standard errors (σ/√N, N =
/// 7000 samples a component), σ_u/U and the σ ratios within 5 % (the sampling error of σ
/// is 1/√(2N) = 0.85 %).
#[test]
fn a_turbulent_field_round_trips_with_its_mean_and_intensity() {
    let f = turbulent(200);
    let path = temp("turbulent.bts");
    wind::write(&f, &path).unwrap();
    let g = wind::read(&path).unwrap();
    assert_eq!((g.nt, g.nz, g.ny, g.n_tower, g.periodic), (f.nt, f.nz, f.ny, f.n_tower, true));
    // The header's reals come back as the decimals they were written from.
    assert_eq!((g.dt, g.dy, g.dz, g.z0, g.y0, g.mean_speed, g.hub_height), (0.05, 4.0, 3.0, 84.0, -12.0, 11.4, 90.0));
    assert_eq!(g.description, f.description);
    for k in 0..3 {
        // Half a step, and 2 % of one for the single-precision offset and division.
        let half = 0.52 * step(&f, k);
        for (a, b) in f.velocity.iter().skip(k).step_by(3).zip(g.velocity.iter().skip(k).step_by(3)) {
            assert!(((a - b) as f64).abs() <= half, "component {k}: {a} vs {b}");
        }
        for (a, b) in f.tower.iter().skip(k).step_by(3).zip(g.tower.iter().skip(k).step_by(3)) {
            assert!(((a - b) as f64).abs() <= half, "tower component {k}: {a} vs {b}");
        }
    }
    let (u, su) = stats(&g, 0);
    let (_, sv) = stats(&g, 1);
    let (w, sw) = stats(&g, 2);
    let su0 = 0.16 * 11.4;
    assert!((u - 11.4).abs() < 4.0 * su0 / (7000.0f64).sqrt(), "mean u {u}");
    assert!(w.abs() < 4.0 * 0.5 * su0 / (7000.0f64).sqrt(), "mean w {w}");
    assert!((su / u - 0.16).abs() < 0.16 * 0.05, "turbulence intensity {}", su / u);
    assert!((sv / su - 0.8).abs() < 0.8 * 0.05 && (sw / su - 0.5).abs() < 0.5 * 0.05, "σv/σu {} σw/σu {}", sv / su, sw / su);
}

/// The header's layout per the TurbSim user's guide (Jonkman 2009, NREL/TP-500-46198,
/// appendix on full-field binary files), checked byte by byte on a written file.
#[test]
fn the_written_header_follows_the_manual() {
    let f = field(3, 2, 4, false, |it, iz, iy, k| (it + iz + iy + k) as f64);
    let b = turbsim::to_bytes(&f).unwrap();
    let i32_at = |o: usize| i32::from_le_bytes(b[o..o + 4].try_into().unwrap());
    let f32_at = |o: usize| f32::from_le_bytes(b[o..o + 4].try_into().unwrap());
    assert_eq!(i16::from_le_bytes([b[0], b[1]]), 8, "ID 8: not periodic");
    assert_eq!([i32_at(2), i32_at(6), i32_at(10), i32_at(14)], [2, 3, 2, 4], "nz, ny, n_tower, nt");
    assert_eq!([f32_at(18), f32_at(22), f32_at(26), f32_at(30), f32_at(34), f32_at(38)], [3.0, 4.0, 0.05, 11.4, 90.0, 88.5]);
    let n = i32_at(66) as usize;
    assert_eq!(&b[70..70 + n], f.description.as_bytes());
    assert_eq!(b.len(), 70 + n + 2 * 4 * (2 * 3 + 2) * 3);
    // The first sample (it, iz, iy) = (0, 0, 0), u = 0: the minimum of u maps to −32768.
    assert_eq!(i16::from_le_bytes([b[70 + n], b[71 + n]]), -32768);
}

/// Every truncation of a valid file, random bytes and random corruptions: an error or a
/// field, never a panic; truncations name the header or the samples with byte offsets.
#[test]
fn no_bytes_make_the_reader_panic() {
    let f = field(3, 2, 5, true, |it, iz, iy, k| (it * 7 + iz * 3 + iy + k) as f64 * 0.25);
    let b = turbsim::to_bytes(&f).unwrap();
    let p = Path::new("cut.bts");
    let data = 70 + f.description.len();
    for n in 0..b.len() {
        match turbsim::parse(&b[..n], p) {
            Err(TurbSimError::TooShort { needed, found, .. }) => assert!(n < data && found == n && needed > n, "{n}"),
            Err(TurbSimError::InconsistentSizes { offset, expected, found, .. }) => {
                assert!(n >= data && offset == data && expected == (b.len() - data) as u128 && found == n - data, "{n}")
            }
            other => panic!("{n} bytes: {other:?}"),
        }
    }
    let mut longer = b.clone();
    longer.push(0);
    let e = turbsim::parse(&longer, p).unwrap_err();
    assert!(
        e.to_string().contains(&format!("need {} bytes of samples from byte {data}, the file has {}", b.len() - data, b.len() - data + 1)),
        "{e}"
    );
    let mut rng = Rng(42);
    for _ in 0..3000 {
        let n = (rng.next() * 400.0) as usize;
        let bytes: Vec<u8> = (0..n).map(|_| (rng.next() * 256.0) as u8).collect();
        let _ = turbsim::parse(&bytes, p);
        let mut c = b.clone();
        for _ in 0..1 + (rng.next() * 4.0) as usize {
            let i = (rng.next() * c.len() as f64) as usize;
            c[i] = (rng.next() * 256.0) as u8;
        }
        if let Ok(g) = turbsim::parse(&c, p) {
            g.check().unwrap();
        }
    }
}

#[test]
fn bad_files_say_what_and_where() {
    let e = wind::read(Path::new("no/such/wind.bts")).unwrap_err();
    assert_eq!(e.to_string(), "wind file `no/such/wind.bts` not found");
    let f = field(3, 2, 2, false, |_, _, _, _| 1.0);
    let b = turbsim::to_bytes(&f).unwrap();
    let p = Path::new("w.bts");
    let with = |o: usize, v: &[u8]| {
        let mut c = b.clone();
        c[o..o + v.len()].copy_from_slice(v);
        turbsim::parse(&c, p).unwrap_err().to_string()
    };
    assert_eq!(
        with(0, &9i16.to_le_bytes()),
        "wind file `w.bts` is not a TurbSim full-field file: at byte 0, the ID is 9, expected 7 (periodic) or 8 (not periodic)"
    );
    assert!(with(6, &0i32.to_le_bytes()).contains("at byte 6, ny (grid columns) is 0, expected at least 1"));
    assert!(with(26, &(-0.1f32).to_le_bytes()).contains("at byte 26, dt is -0.1, expected a positive number"));
    assert!(with(50, &0f32.to_le_bytes()).contains("at byte 50, the scale (Vslope) of component v is 0"));
    assert!(with(66, &(-3i32).to_le_bytes()).contains("at byte 66, the description's length is -3"));
    // A description longer than the file.
    let e = with(66, &1000i32.to_le_bytes());
    assert!(e.contains("too short") && e.contains("it needs 1070 bytes"), "{e}");
    // Sizes that overflow 32 bits multiplied: an error, no allocation.
    let e = with(14, &i32::MAX.to_le_bytes());
    assert!(e.contains("a grid of 3 × 2 points and 2 tower points over 2147483647 time steps"), "{e}");
    assert!(turbsim::parse(&b[..10], p).unwrap_err().to_string().ends_with("it needs 70 bytes, the file has 10"));
}

/// Variables as the tapes see them: t, and the point (x, y, z) as q₀, q₁, q₂.
fn point_nodes(dag: &mut Dag) -> (NodeId, [NodeId; 3]) {
    (dag.var(Var::Time), [dag.var(Var::Q(0)), dag.var(Var::Q(1)), dag.var(Var::Q(2))])
}

fn at(dag: &Dag, roots: &[NodeId], t: f64, p: [f64; 3]) -> Vec<f64> {
    dag.eval(roots, |v| match v {
        Var::Time => t,
        Var::Q(i) => p[i as usize],
        _ => 0.0,
    })
}

/// A field linear in t, y and z in each component (coefficients and samples exact in f32):
/// the interpolant reproduces it at any point inside the grid, and its derivatives are the
/// coefficients, to round-off (1e-12 relative).
#[test]
fn interpolation_is_exact_on_linear_fields() {
    // A dyadic time step, so that every sample is exact in f32.
    let (dt, dy, dz) = (0.0625, 4.0, 3.0);
    let c = [[10.0, 0.5, 0.25, 0.125], [-1.0, -0.25, 0.5, 0.0625], [0.5, 1.0, -0.125, 0.25]];
    let mut g = field(6, 5, 40, false, |it, iz, iy, k| {
        c[k][0] + c[k][1] * (it as f64 * dt) + c[k][2] * (iy as f64 * dy) + c[k][3] * (iz as f64 * dz)
    });
    g.dt = dt;
    let f = Arc::new(g);
    let mut dag = Dag::new();
    let (t, p) = point_nodes(&mut dag);
    let v = wind::velocity_nodes(&mut dag, &f, t, p);
    let dvdt = deriv::partial(&mut dag, &v, Var::Time);
    let dvdy = deriv::partial(&mut dag, &v, Var::Q(1));
    let dvdz = deriv::partial(&mut dag, &v, Var::Q(2));
    let dvdx = deriv::partial(&mut dag, &v, Var::Q(0));
    let mut rng = Rng(7);
    for _ in 0..500 {
        // Inside the grid, after Taylor's delay x/U.
        let x = (rng.next() - 0.5) * 4.0;
        let tf = 0.01 + rng.next() * 2.4;
        let time = tf + x / f.mean_speed;
        let (yg, zg) = (rng.next() * 20.0, rng.next() * 12.0);
        let pt = [x, f.y0 + yg, f.z0 + zg];
        let got = at(&dag, &v, time, pt);
        let (gt, gy, gz, gx) = (at(&dag, &dvdt, time, pt), at(&dag, &dvdy, time, pt), at(&dag, &dvdz, time, pt), at(&dag, &dvdx, time, pt));
        for k in 0..3 {
            let want = c[k][0] + c[k][1] * tf + c[k][2] * yg + c[k][3] * zg;
            assert!((got[k] - want).abs() < 1e-12 * want.abs().max(1.0), "{k}: {} vs {want}", got[k]);
            assert!((gt[k] - c[k][1]).abs() < 1e-11, "∂t {k}: {}", gt[k]);
            assert!((gy[k] - c[k][2]).abs() < 1e-11 && (gz[k] - c[k][3]).abs() < 1e-11, "∂y, ∂z {k}");
            // Taylor: ∂/∂x = −(1/U) ∂/∂t.
            assert!((gx[k] + c[k][1] / f.mean_speed).abs() < 1e-11, "∂x {k}: {}", gx[k]);
        }
    }
}

/// Outside the grid the edge holds (value, and zero slope); a non-periodic series holds its
/// first and last samples; a periodic one repeats with period nt·dt; x delays by x/U.
#[test]
fn edges_time_wrap_and_frozen_advection() {
    let g = |it: usize, iz: usize, iy: usize, k: usize| ((it * 31 + iz * 7 + iy * 3 + k) % 11) as f64 - 5.0;
    for periodic in [false, true] {
        let f = Arc::new(field(4, 3, 10, periodic, g));
        let mut dag = Dag::new();
        let (t, p) = point_nodes(&mut dag);
        let v = wind::velocity_nodes(&mut dag, &f, t, p);
        let dv = deriv::partial(&mut dag, &v, Var::Q(1));
        let (ylo, yhi, zlo, zhi) = (f.y0, f.y0 + 3.0 * f.dy, f.z0, f.z0 + 2.0 * f.dz);
        for k in 0..3 {
            // Sample (it = 2, iz = 2, iy = 3) exactly, and beyond the top-left corner.
            let s = g(2, 2, 3, k);
            assert_eq!(at(&dag, &v, 0.1, [0.0, yhi, zhi])[k], s);
            assert_eq!(at(&dag, &v, 0.1, [0.0, yhi + 50.0, zhi + 9.0])[k], s);
            assert_eq!(at(&dag, &dv, 0.1, [0.0, yhi + 50.0, zhi + 9.0])[k], 0.0);
            assert_eq!(at(&dag, &v, 0.1, [0.0, ylo - 1.0, zlo - 80.0])[k], g(2, 0, 0, k));
            // Frozen turbulence: at x the grid's value of time t − x/U.
            let x = 0.15 * f.mean_speed;
            assert_eq!(at(&dag, &v, 0.25, [x, yhi, zhi])[k], g(2, 2, 3, k));
            let period = 10.0 * f.dt;
            if periodic {
                let (a, b) = (at(&dag, &v, 0.123, [0.0, 1.0, 88.0])[k], at(&dag, &v, 0.123 + 3.0 * period, [0.0, 1.0, 88.0])[k]);
                assert!((a - b).abs() < 1e-12, "periodic: {a} vs {b}");
                // Between the last sample and the period, towards the first sample.
                let mid = at(&dag, &v, 9.5 * f.dt, [0.0, ylo, zlo])[k];
                assert!((mid - 0.5 * (g(9, 0, 0, k) + g(0, 0, 0, k))).abs() < 1e-12);
                assert!((at(&dag, &v, -0.5 * f.dt, [0.0, ylo, zlo])[k] - mid).abs() < 1e-12);
            } else {
                assert_eq!(at(&dag, &v, 100.0, [0.0, ylo, zlo])[k], g(9, 0, 0, k));
                assert_eq!(at(&dag, &v, -3.0, [0.0, ylo, zlo])[k], g(0, 0, 0, k));
            }
        }
    }
}

/// The symbolic derivatives, first and mixed second (∂²/∂t∂y, ∂²/∂y∂z), against central
/// differences on a turbulent field at points inside cells: the interpolant is multilinear
/// in a cell, so the differences with a step of 1e-7 of a cell agree to round-off (1e-6
/// relative to the slopes, which are up to 10² m/s per s).
#[test]
fn derivatives_match_finite_differences() {
    let f = Arc::new(turbulent(30));
    let mut dag = Dag::new();
    let (t, p) = point_nodes(&mut dag);
    let v = wind::velocity_nodes(&mut dag, &f, t, p);
    let vars = [Var::Time, Var::Q(0), Var::Q(1), Var::Q(2)];
    let first: Vec<Vec<NodeId>> = vars.iter().map(|w| deriv::partial(&mut dag, &v, *w)).collect();
    let d_ty = deriv::partial(&mut dag, &first[0], Var::Q(1));
    let d_yz = deriv::partial(&mut dag, &first[2], Var::Q(2));
    let d_tt = deriv::partial(&mut dag, &first[0], Var::Time);
    let mut rng = Rng(99);
    let h = 1e-7;
    for _ in 0..200 {
        // Cell-interior points: fractions in (0.1, 0.9) of a cell on every axis.
        let frac = |r: &mut Rng| 0.1 + 0.8 * r.next();
        let tf = ((rng.next() * 28.0).floor() + frac(&mut rng)) * f.dt;
        let y = f.y0 + ((rng.next() * 6.0).floor() + frac(&mut rng)) * f.dy;
        let z = f.z0 + ((rng.next() * 4.0).floor() + frac(&mut rng)) * f.dz;
        let x = 0.0;
        let base = [tf, x, y, z];
        let eval = |roots: &[NodeId], s: [f64; 4]| at(&dag, roots, s[0], [s[1], s[2], s[3]]);
        let shifted = |s: [f64; 4], i: usize, d: f64| {
            let mut s = s;
            s[i] += d;
            s
        };
        for (i, d) in first.iter().enumerate() {
            let exact = eval(d, base);
            let step = if i == 1 { h * f.mean_speed * f.dt } else { h * [f.dt, 0.0, f.dy, f.dz][i] };
            let (a, b) = (eval(&v, shifted(base, i, step)), eval(&v, shifted(base, i, -step)));
            for k in 0..3 {
                let fd = (a[k] - b[k]) / (2.0 * step);
                assert!((exact[k] - fd).abs() < 1e-6 * (1.0 + exact[k].abs()), "∂{i} of {k}: {} vs {fd}", exact[k]);
            }
        }
        let (ty, yz) = (eval(&d_ty, base), eval(&d_yz, base));
        let st = h * f.dt;
        let (a, b) = (eval(&first[2], shifted(base, 0, st)), eval(&first[2], shifted(base, 0, -st)));
        let sz = h * f.dz;
        let (c, e) = (eval(&first[2], shifted(base, 3, sz)), eval(&first[2], shifted(base, 3, -sz)));
        for k in 0..3 {
            let fd = (a[k] - b[k]) / (2.0 * st);
            assert!((ty[k] - fd).abs() < 1e-6 * (1.0 + ty[k].abs()), "∂t∂y {k}: {} vs {fd}", ty[k]);
            let fd = (c[k] - e[k]) / (2.0 * sz);
            assert!((yz[k] - fd).abs() < 1e-6 * (1.0 + yz[k].abs()), "∂y∂z {k}: {} vs {fd}", yz[k]);
        }
        assert_eq!(eval(&d_tt, base), [0.0; 3], "linear in time within a cell");
    }
}

/// The interpreter, Cranelift and the rustc build of the emitted code give the same bits on
/// field lookups and their derivatives, at points inside, on the edges of and outside the
/// grid, before, within and after the series, and at NaN and infinite inputs.
#[test]
fn the_back_ends_agree_bit_for_bit_on_field_lookups() {
    let fields = [
        Arc::new(turbulent(12)),
        Arc::new(field(4, 3, 9, false, |it, iz, iy, k| (it as f64 * 0.3 - iz as f64 + iy as f64 * 0.7) * (k + 1) as f64)),
    ];
    let mut dag = Dag::new();
    let (t, p) = point_nodes(&mut dag);
    let mut roots = Vec::new();
    for f in &fields {
        let v = wind::velocity_nodes(&mut dag, f, t, p);
        roots.extend(v);
        for w in [Var::Time, Var::Q(0), Var::Q(1), Var::Q(2)] {
            let d = deriv::partial(&mut dag, &v, w);
            roots.extend(deriv::partial(&mut dag, &d, Var::Q(1)));
            roots.extend(d);
        }
    }
    let tape = Tape::build("wind", &dag, Layout { nq: 3, nu: 0, np: 0, nl: 0, nz: 0 }, &roots);
    assert_eq!(tape.fields().len(), 2);
    let mut rng = Rng(5);
    let mut inputs: Vec<Vec<f64>> = (0..300)
        .map(|_| vec![rng.next() * 2.0 - 0.5, (rng.next() - 0.5) * 20.0, (rng.next() - 0.5) * 30.0, 75.0 + rng.next() * 30.0])
        .collect();
    let specials = [0.0, -0.0, 0.05, 1e300, -1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 84.0, -6.0, 6.0];
    for a in specials {
        for b in specials {
            inputs.push(vec![a, 0.5, b, 90.0]);
            inputs.push(vec![0.3, a, -2.0, b]);
        }
    }
    let interp = Interpreted(tape.clone());
    let check = |comp: &dyn Kernel, what: &str| {
        let (mut wi, mut wc) = (vec![0.0; interp.work_len()], vec![0.0; comp.work_len()]);
        interp.init_work(&mut wi);
        comp.init_work(&mut wc);
        let (mut oi, mut oc) = (vec![0.0; interp.n_outputs()], vec![0.0; comp.n_outputs()]);
        for x in &inputs {
            interp.eval(x, &mut wi, &mut oi);
            comp.eval(x, &mut wc, &mut oc);
            for (k, (a, c)) in oi.iter().zip(&oc).enumerate() {
                assert!(a.to_bits() == c.to_bits() || (a.is_nan() && c.is_nan()), "{what}, output {k} at {x:?}: {a:e} vs {c:e}");
            }
        }
    };
    let code = cranelift::compile(&[&tape]).unwrap();
    check(&Compiled::cranelift(code, &tape).unwrap(), "cranelift");
    let source = mbdc::backend::emit::emit("wind", &[&tape]);
    assert!(source.contains("fn field_eval(") && source.contains("static FV1: [f32; 324]"));
    let lib = jit::compile(&source).unwrap_or_else(|e| panic!("{e}"));
    check(&Compiled::new(lib, &tape).unwrap(), "rustc");
}

/// `std::wind` through a model's outputs against IEC 61400-1 ed. 3 (2005), §6.3, at
/// hand-computed points: a class I B turbine (V_ref = 50 m/s, I_ref = 0.14; §6.2 table 1) of
/// the NREL 5-MW's size (z_hub = 90 m, D = 126 m) at V_hub = 11.4 m/s. Then
/// σ1 = 0.14 (0.75 · 11.4 + 5.6) = 1.981 m/s (§6.3.1.3), Λ1 = 42 m (z_hub > 60 m), and
/// - EOG (§6.3.2.2): V_gust = min(1.35 (1.12 · 50 − 11.4), 3.3 · 1.981 / 1.3) = 5.028692 m/s;
///   at τ = T/6 = 1.75 s, V = 11.4 − 0.37 · 5.028692 · 1 · 0.5 = 10.469692 m/s; at T/2, 15.121232 m/s;
/// - EDC (§6.3.2.4): θ_e = 4 atan(1.981 / (11.4 · 1.3)) = 0.531532 rad; at τ = 2 s of 6,
///   0.5 θ_e (1 − cos(π/3)) = 0.132883 rad;
/// - ECD (§6.3.2.5): θ_cg = 720°/11.4 = 1.102313 rad; at τ = 3 s of 10, V = 11.4 + 7.5 (1 −
///   cos(0.3π)) = 14.491611 m/s and θ = 0.227195 rad;
/// - EWS (§6.3.2.6): amplitude 2.5 + 0.2 · 6.4 · 1.981 · 3^¼ = 5.837143 m/s; at the top tip
///   (z = 153 m) at τ = T/2 = 6 s, 11.4 · 1.7^0.2 + 0.5 · 5.837143 · 2 = 18.513505 m/s.
///
/// The outputs must match to 1e-9 relative (the numbers above are rounded to 1e-6: they are
/// checked to that, the formulas of the standard, written out below, to round-off).
#[test]
fn iec_extreme_events_match_the_standard() {
    let text = r#"
        use std::wind::{eog, edc, ecd, ews_vertical, ews_horizontal, power_law, log_law, sigma1, lambda1}
        model Probe {
            space = planar
            gravity = [0, 0] m/s^2
            body b: rigid { mass = 1 kg, inertia = 1 kg*m^2 }
            joint j: revolute(ground, b @ [0, 0] m)
            output eog_hub = eog(t, v_hub = 11.4 m/s, z = 90 m, z_hub = 90 m, diameter = 126 m, v_ref = 50 m/s, i_ref = 0.14)
            output eog_low = eog(t, 11.4 m/s, 40 m, 90 m, 126 m, 50 m/s, 0.14, start = 1 s)
            output edc_dir = edc(t, 11.4 m/s, 90 m, 126 m, 0.14)
            output edc_neg = edc(t, 11.4 m/s, 50 m, 126 m, 0.14, sign = -1, start = 0.5 s)
            output ecd_speed = ecd(t, 11.4 m/s, 90 m, 90 m).speed
            output ecd_dir = ecd(t, 11.4 m/s, 90 m, 90 m).direction
            output ecd_slow = ecd(t, 3 m/s, 90 m, 90 m).direction
            output ews_top = ews_vertical(t, 11.4 m/s, 153 m, 90 m, 126 m, 0.14)
            output ews_low = ews_vertical(t, 11.4 m/s, 60 m, 90 m, 126 m, 0.14)
            output ews_side = ews_horizontal(t, 11.4 m/s, 63 m, 90 m, 90 m, 126 m, 0.14)
            output shear = power_law(153 m, 11.4 m/s, 90 m, alpha = 0.14)
            output log_shear = log_law(40 m, 11.4 m/s, 90 m, 0.03 m)
            output sigma = sigma1(11.4 m/s, 0.14)
            output lambda_low = lambda1(50 m)
        }
        simulate events on Probe { duration = 14 s, record every 0.25 s }"#;
    let s = common::compile_text(text);
    let (tr, _) = mbdc::analysis::simulate(&s, 0, Backend::Interp).unwrap();
    assert!(tr.error.is_none(), "{:?}", tr.error);
    let value = |name: &str, time: f64| {
        let k = tr.times.iter().position(|x| (x - time).abs() < 1e-9).unwrap_or_else(|| panic!("no sample at {time} s"));
        common::col(&tr, name)[k]
    };
    let close = |name: &str, time: f64, want: f64, tol: f64| {
        let got = value(name, time);
        assert!((got - want).abs() <= tol * want.abs().max(1.0), "{name} at {time} s: {got} vs {want}");
    };
    // The hand-computed points, to their six decimals.
    close("eog_hub", 1.75, 10.469692, 1e-7);
    close("eog_hub", 5.25, 15.121232, 1e-7);
    close("edc_dir", 2.0, 0.132883, 1e-6);
    close("ecd_speed", 3.0, 14.491611, 1e-7);
    close("ecd_dir", 3.0, 0.227195, 1e-6);
    close("ews_top", 6.0, 18.513505, 1e-7);
    close("sigma", 0.0, 1.981, 1e-12);
    close("lambda_low", 0.0, 35.0, 1e-12);
    // The standard's formulas (IEC 61400-1 ed. 3, §6.3.1–6.3.2), written out here.
    use std::f64::consts::PI;
    let (v, zh, d, vref, iref) = (11.4, 90.0, 126.0, 50.0, 0.14);
    let s1 = iref * (0.75 * v + 5.6);
    let lam = |z: f64| if z <= 60.0 { 0.7 * z } else { 42.0 };
    let nwp = |z: f64, a: f64| v * (z / zh).powf(a);
    let vgust = (1.35 * (0.8 * 1.4 * vref - v)).min(3.3 * s1 / (1.0 + 0.1 * d / lam(zh)));
    let eog = |z: f64, tau: f64| {
        nwp(z, 0.2)
            - if (0.0..=10.5).contains(&tau) {
                0.37 * vgust * (3.0 * PI * tau / 10.5).sin() * (1.0 - (2.0 * PI * tau / 10.5).cos())
            } else {
                0.0
            }
    };
    let rise = |tau: f64, period: f64| {
        if tau < 0.0 {
            0.0
        } else if tau <= period {
            0.5 * (1.0 - (PI * tau / period).cos())
        } else {
            1.0
        }
    };
    let theta_e = |z: f64| (4.0 * (s1 / (v * (1.0 + 0.1 * d / lam(z)))).atan()).min(PI);
    let theta_cg = |vh: f64| if vh < 4.0 { PI } else { (720.0 / vh).to_radians() };
    let amp = 2.5 + 0.2 * 6.4 * s1 * (d / lam(zh)).powf(0.25);
    let pulse = |tau: f64| if (0.0..=12.0).contains(&tau) { 1.0 - (2.0 * PI * tau / 12.0).cos() } else { 0.0 };
    for (k, &t) in tr.times.iter().enumerate() {
        let want = [
            ("eog_hub", eog(90.0, t)),
            ("eog_low", eog(40.0, t - 1.0)),
            ("edc_dir", theta_e(90.0) * rise(t, 6.0)),
            ("edc_neg", -theta_e(50.0) * rise(t - 0.5, 6.0)),
            ("ecd_speed", v + 15.0 * rise(t, 10.0)),
            ("ecd_dir", theta_cg(v) * rise(t, 10.0)),
            ("ecd_slow", theta_cg(3.0) * rise(t, 10.0)),
            ("ews_top", nwp(153.0, 0.2) + (153.0 - zh) / d * amp * pulse(t)),
            ("ews_low", nwp(60.0, 0.2) + (60.0 - zh) / d * amp * pulse(t)),
            ("ews_side", nwp(90.0, 0.2) + 63.0 / d * amp * pulse(t)),
            ("shear", nwp(153.0, 0.14)),
            ("log_shear", v * (40.0f64 / 0.03).ln() / (90.0f64 / 0.03).ln()),
        ];
        for (name, w) in want {
            let got = common::col(&tr, name)[k];
            assert!((got - w).abs() <= 1e-9 * w.abs().max(1.0), "{name} at {t} s: {got} vs {w}");
        }
    }
    // After the events: the EDC holds θ_e, the ECD holds V_hub + 15 m/s; the EOG and the EWS
    // are back to the steady profile.
    close("edc_dir", 13.0, theta_e(90.0), 1e-12);
    close("ecd_speed", 13.0, v + 15.0, 1e-12);
    close("eog_hub", 13.0, v, 1e-12);
    close("ews_top", 13.0, nwp(153.0, 0.2), 1e-12);
}

/// The analytic field of tests/wind/test_turbsim.py (the fixtures' field): 5 × 4 points over
/// 16 steps of 0.1 s, dy = 5 m, dz = 4 m, the bottom row at 80 m, not periodic, 2 tower points.
fn analytic() -> TurbSimField {
    let (nt, ny, nz) = (16, 5, 4);
    let mut velocity = Vec::new();
    for it in 0..nt {
        for iz in 0..nz {
            for iy in 0..ny {
                let phase = 0.7 * it as f64 + 0.3 * iy as f64 - 0.2 * iz as f64;
                velocity
                    .extend([10.0 + 2.0 * phase.sin() + 0.1 * iz as f64, 1.5 * phase.cos(), 0.5 * (2.0 * phase).sin()].map(|x| x as f32));
            }
        }
    }
    let tower = (0..nt)
        .flat_map(|jt| (0..2).flat_map(move |jw| [6.0 + 0.25 * jt as f32 - jw as f32, 0.1 * jt as f32, -0.05 * jt as f32]))
        .collect();
    let f = TurbSimField {
        dt: 0.1,
        dy: 5.0,
        dz: 4.0,
        y0: -10.0,
        z0: 80.0,
        ny,
        nz,
        nt,
        mean_speed: 10.0,
        hub_height: 86.0,
        periodic: false,
        velocity,
        n_tower: 2,
        tower,
        description: "analytic field of tests/wind/test_turbsim.py".into(),
    };
    f.check().unwrap();
    f
}

fn fixture(name: &str) -> PathBuf {
    common::root().join("tests/wind/data").join(name)
}

/// A file written by an independent implementation, openfast_io's TurbSimFile (PyPI
/// `openfast-io`; tests/wind/test_turbsim.py checks that it still writes these bytes): mbdc
/// reads its header as that package does (y centred on 0, z from the bottom row, dt) and
/// every sample within one 16-bit step of the analytic field (openfast_io truncates the scaled
/// value where TurbSim rounds it: up to one step).
#[test]
fn a_file_written_by_openfast_io_reads_as_its_field() {
    let g = wind::read(&fixture("openfast_io.bts")).unwrap();
    let f = analytic();
    assert_eq!((g.nt, g.ny, g.nz, g.n_tower, g.periodic), (16, 5, 4, 2, false));
    assert_eq!((g.dt, g.dy, g.dz, g.y0, g.z0, g.mean_speed, g.hub_height), (0.1, 5.0, 4.0, -10.0, 80.0, 10.0, 86.0));
    assert!(g.description.starts_with("Generated by TurbSimFile"), "{}", g.description);
    for k in 0..3 {
        // One step of truncation, and 0.4 % of one for the rounding of openfast_io's offset
        // (−7.8e4 in single precision).
        let step = 1.01 * step(&f, k);
        for (a, b) in f.velocity.iter().skip(k).step_by(3).zip(g.velocity.iter().skip(k).step_by(3)) {
            assert!(((a - b) as f64).abs() <= step, "component {k}: {a} vs {b}");
        }
        for (a, b) in f.tower.iter().skip(k).step_by(3).zip(g.tower.iter().skip(k).step_by(3)) {
            assert!(((a - b) as f64).abs() <= step, "tower component {k}: {a} vs {b}");
        }
    }
}

/// mbdc's writer still writes `tests/wind/data/mbdc.bts`, the file tests/wind/test_turbsim.py
/// reads with openfast_io (the header byte for byte but for the scales; samples within one
/// integer, for a last bit of `sin` on another platform). `MBDC_WRITE_FIXTURES=1` rewrites it.
#[test]
fn the_writer_still_writes_the_fixture_openfast_io_reads() {
    let b = turbsim::to_bytes(&analytic()).unwrap();
    let path = fixture("mbdc.bts");
    if std::env::var_os("MBDC_WRITE_FIXTURES").is_some() {
        std::fs::write(&path, &b).unwrap();
    }
    let want = std::fs::read(&path).unwrap();
    assert_eq!(b.len(), want.len());
    let head = 70 + analytic().description.len();
    // The scales (bytes 42–65) follow the field's extremes, whose last bits are `sin`'s.
    assert_eq!((&b[..42], &b[66..head]), (&want[..42], &want[66..head]));
    for (x, y) in b[head..].chunks(2).zip(want[head..].chunks(2)) {
        let (x, y) = (i16::from_le_bytes([x[0], x[1]]), i16::from_le_bytes([y[0], y[1]]));
        assert!((x as i32 - y as i32).abs() <= 1, "{x} vs {y}");
    }
}
