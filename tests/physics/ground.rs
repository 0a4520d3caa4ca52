//! Ground operations against exact results: touch-down time and impulse of a dropped
//! aircraft-like pair of bodies (seed 000, section 6.2), a bouncing ball (rebound heights
//! e²ʰh), an impact on a welded pair of bodies (the closed-form impulse of a rigid body struck
//! at a point), a quarter-car over a sinusoidal runway (the linear transfer function), and
//! static tire and gear deflections.

use crate::common;
use mbdc::backend::Backend;

const G: f64 = 9.81;

fn run(text: &str) -> mbdc::solve::Trajectory {
    let s = common::compile_text(text);
    let tr = common::run_session(&s, Backend::Interp);
    assert!(tr.error.is_none(), "{:?}", tr.error);
    tr
}

fn col(tr: &mbdc::solve::Trajectory, name: &str) -> Vec<f64> {
    tr.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// Seed 000 drops the aircraft so that the gear touches at t = 0.5087 s. In free fall nothing
/// deflects, so the tire meets the runway when g t²/2 equals the gap h: with h = g·0.5087²/2
/// the event located on the dense output must be 0.5087 s to 1e-9 (bisection on the
/// 7th-order dense output, exact for the quadratic fall). With a spring strut only the gear
/// is stopped: the impulse is m_gear·g·t·(1 + e) (seed 000 eqs. 34–40 with the strut force
/// finite at the instant), to round-off.
#[test]
fn drop_touches_down_at_the_seed_time_with_the_gear_impulse() {
    let t_c: f64 = 0.5087;
    let h = 0.5 * G * t_c * t_c;
    let e = 0.3;
    let text = format!(
        r#"
        model Drop {{
            space = planar
            gravity = [0, -9.81] m/s^2
            body fuselage: rigid {{ mass = 1.135e5 kg, inertia = 4.35e6 kg*m^2, at = [0, 3.6 m + {h:.15} m] }}
            body gear: rigid {{ mass = 1.9e4 kg, inertia = 1.11e4 kg*m^2, at = [0, 0.6 m + {h:.15} m] }}
            joint heave: prismatic(ground, fuselage, axis = y)
            joint strut: prismatic(fuselage, gear, axis = y) {{ spring = 1.5e7 N/m, damper = 3.2e5 N*s/m }}
            runway strip {{ }}
            contact tire: wheel(gear, strip) {{ radius = 0.6 m, stiffness = 2.0e7 N/m, restitution = {e} }}
            output gear_v = velocity(gear).y
            output tire_force = tire.force
        }}
        simulate drop on Drop {{ duration = 0.8 s, record every 1 ms }}"#
    );
    let tr = run(&text);
    let first = &tr.stats.impacts[0];
    assert_eq!(first.element, "tire");
    assert!((first.time - t_c).abs() < 1e-9, "impact at {} s", first.time);
    let v = G * t_c;
    let p = 1.9e4 * v * (1.0 + e);
    assert!((first.impulse - p).abs() < 1e-9 * p, "impulse {} vs {p}", first.impulse);
    assert!((first.approach - v).abs() < 1e-9 * v && (first.rebound + e * v).abs() < 1e-9 * v);
    // The wheel leaves at e·v (the strut spring and gravity change that by (k_s δ/m + g)·0.3 ms
    // ≈ 3 mm/s by the next sample); it comes down again on its compliant tire.
    // Right after the impact the damper (c = 3.2e5 N·s/m at the relative speed (1 + e) v) and
    // gravity decelerate the gear: over dt = 0.3 ms, Δv ≈ −(c (1 + e) v / m_gear + g) dt.
    let gv = col(&tr, "gear_v");
    let dt = 0.509 - t_c;
    let want = e * v - (3.2e5 * (1.0 + e) * v / 1.9e4 + G) * dt;
    assert!((gv[509] - want).abs() < 2e-3, "gear rebounds at {} (expected {want})", gv[509]);
    assert!(tr.stats.impacts.len() >= 2, "the wheel touches down again");
    let f = col(&tr, "tire_force");
    assert!(f.iter().any(|x| *x > 1e5), "the tire carries the landing");
}

/// A ball dropped from h on a rigid runway (no stiffness: a rigid contact) with restitution
/// e rebounds to e²h, e⁴h, …: the flight times between impacts are 2eᵏv₁/g with v₁ = √(2gh),
/// to 1e-9 relative (events), and the sampled apex heights match e^{2k} h to the sampling
/// (0.1 ms: g·dt²/8 ≈ 1e-8 m).
#[test]
fn bouncing_ball_rebounds_to_e_squared_h() {
    let (h, e, r): (f64, f64, f64) = (0.9, 0.8, 0.1);
    let text = format!(
        r#"
        model Ball {{
            space = planar
            gravity = [0, -9.81] m/s^2
            body ball: rigid {{ mass = 2 kg, inertia = 0.01 kg*m^2, at = [0, {top} m] }}
            joint drop: prismatic(ground, ball, axis = y)
            runway floor {{ }}
            contact hit: wheel(ball, floor) {{ radius = {r} m, restitution = {e} }}
            output height = position(ball).y
        }}
        simulate bounce on Ball {{ duration = 2.4 s, record every 0.1 ms }}"#,
        top = h + r
    );
    let tr = run(&text);
    let imp = &tr.stats.impacts;
    assert!(imp.len() >= 4, "{} impacts", imp.len());
    let v1 = (2.0 * G * h).sqrt();
    assert!((imp[0].time - v1 / G).abs() < 1e-9);
    for k in 1..4 {
        let flight = imp[k].time - imp[k - 1].time;
        let want = 2.0 * e.powi(k as i32) * v1 / G;
        assert!((flight - want).abs() < 1e-9 * want, "flight {k}: {flight} vs {want}");
        assert!((imp[k].rebound + e * imp[k].approach).abs() < 1e-9 * imp[k].approach);
    }
    let y = col(&tr, "height");
    for k in 1..4 {
        let apex = 0.5 * (imp[k - 1].time + imp[k].time);
        let i = (apex / 1e-4).round() as usize;
        let top = y[i - 50..i + 50].iter().cloned().fold(f64::MIN, f64::max) - r;
        let want = e.powi(2 * k as i32) * h;
        assert!((top - want).abs() < 1e-7, "bounce {k}: {top} vs {want}");
    }
}

/// Two bodies welded by a loop-closing fixed joint (three constraint rows), floating without
/// gravity at speed v towards the runway, struck at a point of one of them at horizontal
/// distance ρ from the pair's centre of mass C. The impact with restitution e on a rigid body
/// of mass M and inertia I_C about C: P = (1 + e) v / (1/M + ρ²/I_C); linear momentum gains P,
/// angular momentum about the world origin gains x_P·P, and the kinetic energy falls by
/// ½ (1 − e²) v² / (1/M + ρ²/I_C) (e.g. Brach, *Mechanical Impact Dynamics*, ch. 3). To 1e-9.
#[test]
fn impact_on_welded_bodies_matches_the_rigid_body_impulse() {
    let (m1, i1, m2, i2) = (3.0, 0.2, 1.0, 0.05);
    let (v, e) = (2.0, 0.5);
    // a at (0, 1), b at (1.2, 1): the contact on b's point at (1.5, 0.8), radius 0.3.
    let text = format!(
        r#"
        model Pair {{
            space = planar
            gravity = [0, 0] m/s^2
            body a: rigid {{ mass = {m1} kg, inertia = {i1} kg*m^2, at = [0, 1] m }}
            body b: rigid {{ mass = {m2} kg, inertia = {i2} kg*m^2, at = [1.2, 1] m
                            point tip = [0.3, -0.2] m }}
            joint fa: free(ground, a) {{ velocity = [0, -{v}] m/s }}
            joint fb: free(ground, b) {{ velocity = [0, -{v}] m/s }}
            joint weld: fixed(a, b, at = [0.6, 1] m)
            runway floor {{ }}
            contact hit: wheel(b.tip, floor) {{ radius = 0.3 m, restitution = {e} }}
            output p = linear_momentum()
            output l = angular_momentum()
            output ke = kinetic_energy()
        }}
        simulate strike on Pair {{ duration = 0.5 s, record every 1 ms }}"#
    );
    let tr = run(&text);
    let imp = &tr.stats.impacts[0];
    // The tip starts 0.8 − 0.3 = 0.5 m above the runway.
    assert!((imp.time - 0.5 / v).abs() < 1e-9, "{}", imp.time);
    let m = m1 + m2;
    let xc = m2 * 1.2 / m;
    let ic = i1 + i2 + m1 * xc * xc + m2 * (1.2 - xc) * (1.2 - xc);
    let rho = 1.5 - xc;
    let meff = 1.0 / (1.0 / m + rho * rho / ic);
    let p = (1.0 + e) * v * meff;
    assert!((imp.impulse - p).abs() < 1e-9 * p, "impulse {} vs {p}", imp.impulse);
    let (py, l, ke) = (col(&tr, "p.y"), col(&tr, "l"), col(&tr, "ke"));
    let (before, after) = (200, 300); // t = 0.2 s and 0.3 s, either side of the impact at 0.25 s
    assert!((py[after] - py[before] - p).abs() < 1e-9 * p);
    assert!((l[after] - l[before] - 1.5 * p).abs() < 1e-9 * p, "{} {}", l[after] - l[before], 1.5 * p);
    let loss = 0.5 * (1.0 - e * e) * v * v * meff;
    assert!((ke[before] - ke[after] - loss).abs() < 1e-9 * ke[before], "{} vs {loss}", ke[before] - ke[after]);
    // The weld's impulse: what stops body a, which the runway does not touch. Its vertical
    // row carries m₁ Δv_a with Δv_a = P/M − ρ P x_C / I_C (a at x = 0, the pair turning at
    // ω⁺ = ρ P / I_C about C).
    let weld_y = imp.constraint_impulses.iter().find(|(el, what, _)| el == "weld" && what == "y position").expect("the weld's y row");
    let dva = p / m - rho * p * xc / ic;
    assert!((weld_y.2.abs() - m1 * dva.abs()).abs() < 1e-9 * p, "weld impulse {} vs {}", weld_y.2, m1 * dva);
}

/// The steady-state amplitude of a sprung mass on a strut over a tire rolling at speed V over
/// a runway z = A sin(2πs/λ) is |X_s/A| of the linear two-mass model at ω = 2πV/λ:
/// [k_s + iωc_s − ω²m_s, −(k_s + iωc_s); −(k_s + iωc_s), k_s + iωc_s + k_t − ω²m_u] X = [0; k_t A].
/// The runway is a periodic table of 201 points; the tire stays compressed (linear). The
/// response is read over the last 3 s of 12 s (transients decay as e^{−ζωt}, ζ ≈ 0.3):
/// tolerance 0.2 %, for the 1 ms sampling of the peaks and the slope terms (h'² ≈ 1e-5).
#[test]
fn quarter_car_follows_the_linear_transfer_function() {
    let (ms, mu, ks, cs, kt) = (400.0_f64, 40.0_f64, 2.0e4_f64, 1.5e3_f64, 2.0e5_f64);
    let (amp, lambda, speed) = (0.005_f64, 10.0_f64, 15.0_f64);
    let n = 200;
    let xs: Vec<String> = (0..=n).map(|i| format!("{}", i as f64 * lambda / n as f64)).collect();
    let zs: Vec<String> = (0..=n)
        .map(|i| format!("{:.17}", if i == n { 0.0 } else { amp * (2.0 * std::f64::consts::PI * i as f64 / n as f64).sin() }))
        .collect();
    let text = format!(
        r#"
        model QuarterCar {{
            space = planar
            gravity = [0, -9.81] m/s^2
            body sprung: rigid {{ mass = {ms} kg, inertia = 1 kg*m^2, at = [0, 0.8] m }}
            body wheel: rigid {{ mass = {mu} kg, inertia = 1 kg*m^2, at = [0, 0.3] m }}
            joint heave: prismatic(ground, sprung, axis = y)
            joint strut: prismatic(sprung, wheel, axis = y) {{ spring = {ks} N/m, damper = {cs} N*s/m }}
            runway road {{
                profile = table([{x}] m, [{z}] m, periodic = true)
                speed = {speed} m/s
            }}
            contact tire: wheel(wheel, road) {{ radius = 0.3 m, stiffness = {kt} N/m }}
            output ys = position(sprung).y
        }}
        simulate ride on QuarterCar {{ duration = 12 s, start = equilibrium, record every 1 ms }}"#,
        x = xs.join(", "),
        z = zs.join(", ")
    );
    let tr = run(&text);
    let y = col(&tr, "ys");
    let tail = &y[9000..];
    let got = (tail.iter().cloned().fold(f64::MIN, f64::max) - tail.iter().cloned().fold(f64::MAX, f64::min)) / 2.0;
    // |X_s| from the 2×2 complex system, by Cramer's rule.
    let w = 2.0 * std::f64::consts::PI * speed / lambda;
    type C = (f64, f64);
    let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let sub = |a: C, b: C| (a.0 - b.0, a.1 - b.1);
    let s: C = (ks, w * cs);
    let a11 = (ks - w * w * ms, w * cs);
    let a22 = (ks + kt - w * w * mu, w * cs);
    let det = sub(mul(a11, a22), mul(s, s));
    let num = mul(s, (kt * amp, 0.0));
    let want = (num.0.hypot(num.1)) / det.0.hypot(det.1);
    assert!((got - want).abs() < 2e-3 * want, "amplitude {got} vs {want}");
}

/// Static deflections by the equilibrium analysis: a tire of stiffness k under weight W
/// deflects W/k; a gear whose air spring is a table F(stroke) comes to rest at the stroke
/// where the table gives the weight it carries (linear interpolation within a segment:
/// exact), with the tire deflection (W_s + W_u)/k_t beneath it.
#[test]
fn static_tire_and_gear_deflections() {
    let text = r#"
        model Gear {
            space = planar
            gravity = [0, -9.81] m/s^2
            body sprung: rigid { mass = 1000 kg, inertia = 1 kg*m^2, at = [0, 1.5] m }
            body wheel: rigid { mass = 100 kg, inertia = 1 kg*m^2, at = [0, 0.5] m }
            joint heave: prismatic(ground, sprung, axis = y)
            // The strut compresses as the wheel moves up relative to the body (stroke = q); its
            // load resists compression (positive against positive q, like a spring).
            joint strut: prismatic(sprung, wheel, axis = y) {
                force = interpolate(coordinate(strut), [0, 0.1, 0.2, 0.3] m, [0, 4000, 12000, 40000] N)
                      + 2000 N*s/m * rate(strut)
            }
            runway floor { }
            contact tire: wheel(wheel, floor) { radius = 0.5 m, stiffness = 1e6 N/m }
            output stroke = coordinate(strut)
            output deflection = tire.deflection
            output load = tire.force
        }
        equilibrium rest on Gear { }"#;
    let s = common::compile_text(text);
    let r = mbdc::analysis::equilibrium(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    let out = |n: &str| r.outputs.iter().find(|q| q.name == n).unwrap_or_else(|| panic!("{n}")).value;
    let ws = 1000.0 * G;
    let wt = 1100.0 * G;
    // 9810 N lies in the 0.1–0.2 m segment (4000 → 12000 N).
    let stroke = 0.1 + (ws - 4000.0) / 8000.0 * 0.1;
    assert!((out("stroke") - stroke).abs() < 1e-9, "stroke {}", out("stroke"));
    assert!((out("deflection") - wt / 1e6).abs() < 1e-12, "deflection {}", out("deflection"));
    assert!((out("load") - wt).abs() < 1e-6, "load {}", out("load"));
}

/// A planar `free` chassis on two frictionless tires (language reference §18.3): its
/// fore-aft translation meets no load and is neutral, not "nothing holds joint `ride`"
/// (E0607). The equilibrium leaves x where it was drawn and compresses each tire by
/// W/(2k) (symmetric, exact to the solver's tolerance); a simulation started there stays.
#[test]
fn free_chassis_on_frictionless_tires_has_an_equilibrium() {
    let text = r#"
        model Cart {
            space = planar
            gravity = [0, -9.81] m/s^2
            body chassis: rigid { mass = 1000 kg, inertia = 800 kg*m^2, at = [0.3, 0.5] m }
            joint ride: free(ground, chassis)
            runway road { }
            contact front: wheel(chassis @ [1.2, 0] m, road) { radius = 0.5 m, stiffness = 2e5 N/m }
            contact rear: wheel(chassis @ [-1.2, 0] m, road) { radius = 0.5 m, stiffness = 2e5 N/m }
            output x = position(chassis).x
            output deflection = front.deflection
        }
        equilibrium rest on Cart { }
        simulate settle on Cart { duration = 1 s, start = equilibrium }"#;
    let s = common::compile_text(text);
    let r = mbdc::analysis::equilibrium(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    let out = |n: &str| r.outputs.iter().find(|q| q.name == n).unwrap_or_else(|| panic!("{n}")).value;
    assert!((out("x") - 0.3).abs() < 1e-12, "x {}", out("x"));
    assert!((out("deflection") - 1000.0 * G / 4e5).abs() < 1e-9, "deflection {}", out("deflection"));
    let tr = run_session_text(&s, 1);
    let x = col(&tr, "x");
    assert!(x.iter().all(|v| (v - 0.3).abs() < 1e-9), "x moves");
}

fn run_session_text(s: &mbdc::analysis::Compiled, analysis: usize) -> mbdc::solve::Trajectory {
    let (tr, _) = mbdc::analysis::simulate(s, analysis, mbdc::backend::Backend::Interp).unwrap();
    assert!(tr.error.is_none());
    tr
}

/// The runway moves under the wheel at the ground speed of the analysis (which replaces the
/// runway's own `speed`): 0 → 10 m/s in 5 s, then constant, gives S(t) = t² up to 5 s and
/// 25 + 10 (t − 5) m after; the wheel 2 m ahead of the origin sees station S + 2. Its
/// elevation over a cycloidal bump of height H and length L starting at 30 m is
/// H (η − sin 2πη / 2π), η = 1 − |2ξ − 1|, ξ = (s − 30)/L (seed 000's cycloid). Exact to
/// round-off.
#[test]
fn ground_speed_profile_and_bump_shape() {
    let text = r#"
        model Roll {
            space = planar
            gravity = [0, -9.81] m/s^2
            body wheel: rigid { mass = 50 kg, inertia = 1 kg*m^2, at = [2, 0.5] m }
            joint hop: prismatic(ground, wheel, axis = y) { spring = 1e4 N/m }
            runway strip {
                features = [cycloid_bump(start = 30 m, length = 4 m, height = 5 cm)]
                speed = 1 m/s
            }
            contact tire: wheel(wheel, strip) { radius = 0.5 m, stiffness = 1e5 N/m }
            output s = tire.station
            output h = tire.elevation
        }
        simulate go on Roll {
            duration = 8 s
            record every 10 ms
            ground_speed = profile([0, 5, 10] s, [0, 10, 10] m/s)
        }"#;
    let tr = run(text);
    let (s, h) = (col(&tr, "s"), col(&tr, "h"));
    for (i, t) in tr.times.iter().enumerate() {
        let want = 2.0 + if *t <= 5.0 { t * t } else { 25.0 + 10.0 * (t - 5.0) };
        assert!((s[i] - want).abs() < 1e-9, "t = {t}: station {} vs {want}", s[i]);
        let xi = (s[i] - 30.0) / 4.0;
        let eta = (1.0 - (2.0 * xi - 1.0).abs()).max(0.0);
        let tau = std::f64::consts::TAU;
        let hw = 0.05 * (eta - (tau * eta).sin() / tau);
        assert!((h[i] - hw).abs() < 1e-12, "t = {t}: elevation {} vs {hw}", h[i]);
    }
    assert!(h.iter().cloned().fold(0.0, f64::max) > 0.049, "the wheel crosses the bump top");
}

/// Random roughness from a power-law PSD (ISO 8608 form S(n) = S₀ (n/n₀)^(−w)), as the
/// rolling wheel sees it at V = 20 m/s: the temporal PSD is S(f/V)/V. Welch estimates with 10 s
/// segments (19 averaged, 50 % overlap) integrated over octave bands of 1.6–25.6 Hz hold each
/// ≥ 16 bins: their relative standard error is below 1/√(19·16/2) ≈ 8 %; the tolerance 30 %
/// is four of those. The variance of the recorded elevation matches Σ S(n_k) Δn of the
/// synthesized harmonics within 5 % (the record covers the synthesized 2000 m once), and the
/// octave bands' mean squares add up to that variance (Parseval).
#[test]
fn runway_roughness_has_its_target_psd() {
    let text = r#"
        model Rough {
            space = planar
            gravity = [0, -9.81] m/s^2
            body wheel: rigid { mass = 50 kg, inertia = 1 kg*m^2, at = [0, 1] m }
            joint hop: prismatic(ground, wheel, axis = y) { spring = 1e4 N/m }
            runway strip {
                roughness = psd(s0 = 4e-6 m^3, length = 2000 m, n_min = 0.05 m^-1, n_max = 2 m^-1, waviness = 2, seed = 3)
                speed = 20 m/s
            }
            contact tire: wheel(wheel, strip) { radius = 0.2 m, stiffness = 1e5 N/m }
            output h = tire.elevation
        }
        simulate go on Rough { duration = 100 s, record every 2.5 ms, max_step = 2.5 ms }"#;
    let tr = run(text);
    let h = col(&tr, "h");
    let (v, s0, n0) = (20.0, 4e-6, 0.1);
    let psd = mbdc::post::spectra::welch(&h, 2.5e-3, 4000, 0.5, mbdc::post::spectra::Window::Hann).unwrap();
    let mut f = 1.6;
    while f < 25.0 {
        let got = psd.integrate(f, 2.0 * f).unwrap();
        // ∫ S(f/V)/V df over [f, 2f] = ∫ S(n) dn over [f/V, 2f/V] with S = s0 (n/n0)^-2.
        let (a, b) = (f / v, 2.0 * f / v);
        let want = s0 * n0 * n0 * (1.0 / a - 1.0 / b);
        assert!((got / want - 1.0).abs() < 0.3, "band {f}–{} Hz: {got} vs {want}", 2.0 * f);
        f *= 2.0;
    }
    let mean = h.iter().sum::<f64>() / h.len() as f64;
    let var = h.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / h.len() as f64;
    let want = s0 * n0 * n0 * (1.0 / 0.05 - 1.0 / 2.0);
    assert!((var / want - 1.0).abs() < 0.05, "variance {var} vs {want}");
    // Parseval: the octave bands' mean squares (the PSD integrated band by band, from the
    // lowest bin to Nyquist) add up to the record's variance. Welch removes each segment's mean
    // and the Hann window leaks a little of the 100 m waves below the first bin: 5 %.
    let mut f = 0.0_f64;
    let mut sum = 0.0_f64;
    let mut hi = 0.1_f64;
    while f < 200.0 {
        sum += psd.integrate(f, hi.min(200.0)).unwrap();
        f = hi;
        hi *= 2.0;
    }
    assert!((sum / var - 1.0).abs() < 0.05, "bands {sum} vs variance {var}");
}

/// The oleo of `std::gear` at rest under a load W: A (p₀ (V₀/(V₀ − A s))ⁿ − p_atm) = W gives
/// s = V₀/A · (1 − (p₀/(W/A + p_atm))^{1/n}) (the damping term vanishes at rest). Here W is the
/// sprung weight the strut carries. To 1e-9 m (Newton's tolerance on the equilibrium).
#[test]
fn oleo_static_stroke() {
    let (m, area, p0, v0, n, patm) = (5000.0_f64, 0.01_f64, 1.5e6_f64, 0.004_f64, 1.1_f64, 101325.0_f64);
    let text = format!(
        r#"
        use std::gear::{{oleo, orifice}}
        model Oleo {{
            space = planar
            gravity = [0, -9.81] m/s^2
            body airframe: rigid {{ mass = {m} kg, inertia = 1 kg*m^2, at = [0, 1.5] m }}
            body axle: rigid {{ mass = 200 kg, inertia = 1 kg*m^2, at = [0, 0.5] m }}
            joint heave: prismatic(ground, airframe, axis = y)
            joint strut: prismatic(airframe, axle, axis = y) {{
                force = oleo(coordinate(strut), rate(strut), area = {area} m^2, p0 = {p0} Pa, v0 = {v0} m^3, n = {n},
                             damping = orifice(area = {area} m^2, orifice = 1e-4 m^2))
                limits = [0, 0.35] m
                stop_stiffness = 1e8 N/m
            }}
            runway floor {{ }}
            contact tire: wheel(axle, floor) {{ radius = 0.5 m, stiffness = 2e6 N/m }}
            output stroke = coordinate(strut)
        }}
        equilibrium rest on Oleo {{ }}"#
    );
    let s = common::compile_text(&text);
    let r = mbdc::analysis::equilibrium(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    let stroke = r.outputs.iter().find(|q| q.name == "stroke").unwrap().value;
    let w = m * G;
    let want = v0 / area * (1.0 - (p0 / (w / area + patm)).powf(1.0 / n));
    assert!((stroke - want).abs() < 1e-9, "stroke {stroke} vs {want}");
}

/// A bar falling flat onto two rigid contacts, one at each end, touches down with both at the
/// same instant: one simultaneous impact, in which both ends rebound at e·v and the bar does
/// not turn (one end after the other would set it spinning: after the first impact alone the
/// bar would rotate at ω = (1 + e) v ρ m/(I + m ρ²)). To 1e-9.
#[test]
fn simultaneous_impacts_are_one_impact() {
    let (v, e) = (3.0, 0.5);
    let text = format!(
        r#"
        model Bar {{
            space = planar
            gravity = [0, 0] m/s^2
            body bar: rigid {{ mass = 10 kg, inertia = 2 kg*m^2, at = [0, 1] m
                              point left = [-1, 0] m
                              point right = [1, 0] m }}
            joint fly: free(ground, bar) {{ velocity = [0, -{v}] m/s }}
            runway floor {{ }}
            contact l: wheel(bar.left, floor) {{ radius = 0.1 m, restitution = {e} }}
            contact r: wheel(bar.right, floor) {{ radius = 0.1 m, restitution = {e} }}
            output w = angular_velocity(bar)
            output vy = velocity(bar).y
        }}
        simulate land on Bar {{ duration = 0.5 s, record every 1 ms }}"#
    );
    let tr = run(&text);
    let imp = &tr.stats.impacts;
    assert_eq!(imp.len(), 2, "{imp:?}");
    assert_eq!(imp[0].time, imp[1].time);
    assert!((imp[0].time - 0.9 / v).abs() < 1e-9);
    let (w, vy) = (col(&tr, "w"), col(&tr, "vy"));
    assert!(w[400].abs() < 1e-9, "the bar turns at {}", w[400]);
    assert!((vy[400] - e * v).abs() < 1e-9, "rebound {}", vy[400]);
    for i in imp {
        assert!((i.impulse - 0.5 * 10.0 * (1.0 + e) * v).abs() < 1e-9, "{i:?}");
    }
}

/// The seed-000 aircraft (`models/changizi1986/aircraft2d.mbd`) against the seed's text
/// (section 7; docs/ground-operations-data.md §1.8): the tapered wing's cantilever frequencies
/// 19.45, 78, 190, 356, 382.29 (axial), 579.29 rad/s within 0.5 % (the seed prints 2–5
/// digits; the taper was fitted to ω₁ and the ratios, §1.4); both gears touch together at
/// 0.5087 s (the seed's four digits: ±5e-5 s) in one impact; the wing tips peak near −35 cm
/// and are "reduced to −6.5 cm" at 0.85 s — values read off the seed's lost figures through
/// its text, with a damper and a restitution the seed does not give, so the tolerance is the
/// dossier's 20 %; the drop is symmetric (tips A and B agree to 1e-6 cm). At rest the strut
/// strokes and tire deflections are W/k to 1e-9 m.
#[test]
fn seed_000_aircraft_drop_and_wing_modes() {
    let path = common::model("changizi1986/aircraft2d.mbd");
    let s = common::compile(&path, &[]);
    let program = &s.program;
    let idx = |name: &str| program.analyses.iter().position(|a| a.name == name).unwrap();
    let modes = mbdc::analysis::modes(&s, idx("wing_modes")).unwrap();
    let seed = [19.45, 78.0, 190.0, 356.0, 382.29, 579.29];
    for (m, w) in modes.modes.iter().zip(seed) {
        assert!((m.omega_rad_s / w - 1.0).abs() < 5e-3, "ω = {} vs {w}", m.omega_rad_s);
    }
    let (tr, _) = mbdc::analysis::simulate(&s, idx("drop"), Backend::Interp).unwrap();
    assert!(tr.error.is_none());
    let imp = &tr.stats.impacts;
    assert_eq!(imp.len(), 2, "{imp:?}");
    assert!(imp.iter().all(|i| (i.time - 0.5087).abs() < 5e-5 && i.time == imp[0].time));
    let (a, b) = (col(&tr, "tip_l_dy"), col(&tr, "tip_r_dy"));
    let peak = a.iter().cloned().fold(f64::MAX, f64::min);
    assert!((peak / -35.0 - 1.0).abs() < 0.2, "tip peak {peak} cm");
    assert!((a[850] / -6.5 - 1.0).abs() < 0.2, "tip at 0.85 s {} cm", a[850]);
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6));
    // At rest on the gear (seed §4 constants; docs/ground-operations-data.md §3): each strut
    // carries half the fuselage and one wing, (84 000 + 29 500) kg · 9.81 m/s² over
    // k_s = 1.5e7 N/m is 0.074229 m, and each tire that plus the gear, W/k_t = 0.064991 m.
    // (The wings' weight reaches the struts through the fuselage whatever they bend.) The
    // wing's mesh mass is the sum of its ten elements' midpoint masses, 29 500.97 kg (the
    // file's ρA values are rounded), not Table 1's 29 500 kg.
    let eq = mbdc::analysis::equilibrium(&s, idx("rest")).unwrap();
    let out = |n: &str| eq.outputs.iter().find(|q| q.name == n).unwrap().value;
    let rho_a = [1716.04, 1589.72, 1463.39, 1337.07, 1210.75, 1084.42, 958.10, 831.78, 705.45, 579.13];
    let wing = rho_a.iter().sum::<f64>() * 25.707 / 10.0;
    let strut = (84_000.0 + wing) * G / 1.5e7;
    let tire = (84_000.0 + wing + 19_000.0) * G / 2.0e7;
    assert!((strut - 0.074229).abs() < 1e-6 && (tire - 0.064991).abs() < 1e-6);
    assert!((out("gear_l.stroke") - strut).abs() < 1e-9 && (out("gear_r.stroke") - strut).abs() < 1e-9, "stroke {}", out("gear_l.stroke"));
    assert!((out("gear_l.tire_force") / 2.0e7 - tire).abs() < 1e-9, "tire deflection {}", out("gear_l.tire_force") / 2.0e7);
}

/// The seed-001 style transport (`models/transport/transport.mbd`): the static trim carries
/// the M05 weight 293 227 kg · g on the three tires (to 1e-9: an equilibrium), with the nose
/// share in the 6–10 % usual for transports (docs/ground-operations-data.md §2.4); the first
/// flexible symmetric mode (forward and aft fuselage bending on the gear) lies within 3 % of
/// the seed's 1.308 Hz (the stick model was tuned to it: this guards the tuning). The 80 s
/// taxi at 30 kn gives a cockpit peak within ±50 % of the seed's 0.38 g (the dossier's honest
/// band for a synthetic airframe, gear and runway) and an ISO 2631-1 verdict.
#[test]
fn seed_001_transport_trim_mode_and_taxi() {
    let path = common::model("transport/transport.mbd");
    let s = common::compile(&path, &[]);
    let program = &s.program;
    let idx = |name: &str| program.analyses.iter().position(|a| a.name == name).unwrap();
    let eq = mbdc::analysis::equilibrium(&s, idx("parked")).unwrap();
    let out = |n: &str| eq.outputs.iter().find(|q| q.name == n).unwrap().value;
    let w = 293227.0 * G;
    let total = out("nose.load") + 2.0 * out("main_l.load");
    assert!((total / w - 1.0).abs() < 1e-9, "tire loads {total} vs weight {w}");
    let share = out("nose.load") / w;
    assert!((0.06..0.10).contains(&share), "nose share {share}");
    let lin = mbdc::analysis::linearize(&s, idx("on_gear")).unwrap();
    let bending =
        lin.modes.iter().find(|m| m.natural_frequency_hz > 1.0 && m.natural_frequency_hz < 2.0).expect("a mode between 1 and 2 Hz");
    assert!((bending.natural_frequency_hz / 1.308 - 1.0).abs() < 0.03, "first bending {} Hz", bending.natural_frequency_hz);
    let (tr, _) = mbdc::analysis::simulate(&s, idx("taxi"), Backend::Interp).unwrap();
    assert!(tr.error.is_none());
    let az = col(&tr, "cockpit_az");
    let peak = az.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!((peak / 0.38 - 1.0).abs() < 0.5, "cockpit peak {peak} g");
    let r = mbdc::analysis::sim_report(&s, idx("taxi"), &tr).unwrap().unwrap();
    assert!(r.comfort_reaction.is_some() && r.vibration_total.is_some_and(|a| a > 0.1 && a < 3.0));
}

/// A measured profile from a CSV file in feet and inches equals the same profile written
/// inline in metres (the table is the same spline), and the features have their closed forms:
/// a step of H at its station, a ramp H·ξ, a 1-cosine H(1 − cos 2πξ)/2 and a cycloidal ramp
/// H(ξ − sin 2πξ/2π), ξ the fraction of the feature's length covered. To round-off.
#[test]
fn csv_profile_and_feature_shapes() {
    let dir = std::env::temp_dir().join(format!("mbdc-csv-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("strip.csv"), "# station [ft], elevation [in]\nstation,elevation\n0,0\n100,1.2\n200,-0.6\n300,0.3\n400,0\n")
        .unwrap();
    let model = |profile: &str| {
        format!(
            r#"
            model Roll {{
                space = planar
                gravity = [0, -9.81] m/s^2
                body wheel: rigid {{ mass = 50 kg, inertia = 1 kg*m^2, at = [0, 0.5] m }}
                joint hop: prismatic(ground, wheel, axis = y) {{ spring = 1e4 N/m }}
                runway strip {{
                    profile = {profile}
                    features = [step(at = 150 m, height = 1 cm), ramp(start = 160 m, length = 4 m, height = 2 cm),
                                one_cosine(start = 170 m, length = 5 m, height = 3 cm), cycloid_ramp(start = 180 m, length = 6 m, height = 4 cm)]
                    speed = 10 m/s
                }}
                contact tire: wheel(wheel, strip) {{ radius = 0.5 m, stiffness = 1e5 N/m }}
                output h = tire.elevation
                output s = tire.station
            }}
            simulate go on Roll {{ duration = 12.1 s, record every 10 ms }}"#
        )
    };
    let file = dir.join("roll.mbd");
    std::fs::write(&file, model(r#"table(csv_column("strip.csv", "station") * 1 ft, csv_column("strip.csv", "elevation") * 1 in)"#))
        .unwrap();
    let a = common::run(&file, &[], Backend::Interp);
    let inline = model("table([0, 30.48, 60.96, 91.44, 121.92] m, [0, 30.48, -15.24, 7.62, 0] mm)");
    let b = run(&inline);
    let (ha, hb, s) = (col(&a, "h"), col(&b, "h"), col(&b, "s"));
    for i in 0..ha.len() {
        assert!((ha[i] - hb[i]).abs() < 1e-12, "sample {i}: {} vs {}", ha[i], hb[i]);
    }
    // Beyond the table (121.92 m) the profile is level at 0: the features alone remain.
    let tau = std::f64::consts::TAU;
    for (i, &st) in s.iter().enumerate().filter(|(_, st)| **st > 125.0) {
        let xi = |a: f64, l: f64| ((st - a) / l).clamp(0.0, 1.0);
        let mut want = if st >= 150.0 { 0.01 } else { 0.0 };
        want += 0.02 * xi(160.0, 4.0);
        want += 0.03 * 0.5 * (1.0 - (tau * xi(170.0, 5.0)).cos());
        let x = xi(180.0, 6.0);
        want += 0.04 * (x - (tau * x).sin() / tau);
        assert!((hb[i] - want).abs() < 1e-12, "station {st}: {} vs {want}", hb[i]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
