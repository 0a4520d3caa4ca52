//! PBARL cross sections: area A, area moments I1 (about the element z axis, ∫y² dA), I2
//! (about y, ∫z² dA), product I12 (∫yz dA), all about the centroid, and the torsion constant
//! J, from the dimensions DIM1… of the MSC Nastran Quick Reference Guide's PBARL figures
//! (element y "up" in the figures, z across; widths along z, heights along y).
//!
//! A, I1, I2 and I12 are exact for the figures' shapes (sums of rectangles). J: exact for ROD
//! and TUBE (πr⁴/2); the solid rectangle after Roark (Young & Budynas, *Roark's Formulas for
//! Stress and Strain*, 7th ed., Table 10.7 case 4): J = a b³ [1/3 − 0.21 (b/a)(1 − b⁴/(12a⁴))],
//! a ≥ b; the thin-walled closed BOX by Bredt's formula (Table 10.7 case 16):
//! J = 2 t₁ t₂ (b − t₂)² (h − t₁)² / (b t₂ + h t₁ − t₂² − t₁²); the open thin-walled I, CHAN,
//! T and L as Σ l t³/3 over their walls' mid-line lengths (Table 10.7 case 26).

use std::f64::consts::PI;

/// The supported section types.
pub const TYPES: [&str; 8] = ["ROD", "TUBE", "BAR", "BOX", "I", "CHAN", "T", "L"];

/// Section properties in the deck's length units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    pub a: f64,
    pub i1: f64,
    pub i2: f64,
    pub i12: f64,
    pub j: f64,
}

/// How many DIMs a type takes (None: not supported).
pub fn dimension_count(kind: &str) -> Option<usize> {
    Some(match kind {
        "ROD" => 1,
        "TUBE" | "BAR" => 2,
        "BOX" | "CHAN" | "T" | "L" => 4,
        "I" => 6,
        _ => return None,
    })
}

/// A rectangle z0..z1 × y0..y1.
type Rect = [f64; 4];

/// A, I1, I2, I12 about the centroid of a union of disjoint rectangles.
fn rectangles(rects: &[Rect]) -> (f64, f64, f64, f64) {
    let area = |r: &Rect| (r[1] - r[0]) * (r[3] - r[2]);
    let a: f64 = rects.iter().map(area).sum();
    let zc = rects.iter().map(|r| area(r) * 0.5 * (r[0] + r[1])).sum::<f64>() / a;
    let yc = rects.iter().map(|r| area(r) * 0.5 * (r[2] + r[3])).sum::<f64>() / a;
    let (mut i1, mut i2, mut i12) = (0.0, 0.0, 0.0);
    for r in rects {
        let (w, h, ar) = (r[1] - r[0], r[3] - r[2], area(r));
        let (dz, dy) = (0.5 * (r[0] + r[1]) - zc, 0.5 * (r[2] + r[3]) - yc);
        i1 += w * h * h * h / 12.0 + ar * dy * dy;
        i2 += h * w * w * w / 12.0 + ar * dz * dz;
        i12 += ar * dy * dz;
    }
    (a, i1, i2, i12)
}

fn from_rects(rects: &[Rect], j: f64) -> Section {
    let (a, i1, i2, i12) = rectangles(rects);
    Section { a, i1, i2, i12, j }
}

/// The section of a type from its positive dimensions (`dims.len()` = its count).
pub fn properties(kind: &str, d: &[f64]) -> Result<Section, String> {
    let need = |ok: bool, what: &str| if ok { Ok(()) } else { Err(what.to_string()) };
    need(dimension_count(kind) == Some(d.len()), "wrong number of dimensions")?;
    need(d.iter().all(|&x| x > 0.0 && x.is_finite()), "dimensions must be positive")?;
    Ok(match kind {
        "ROD" => {
            let r = d[0];
            Section { a: PI * r * r, i1: PI * r.powi(4) / 4.0, i2: PI * r.powi(4) / 4.0, i12: 0.0, j: PI * r.powi(4) / 2.0 }
        }
        "TUBE" => {
            let (ro, ri) = (d[0], d[1]);
            need(ri < ro, "the inner radius DIM2 must be less than the outer DIM1")?;
            let i = PI * (ro.powi(4) - ri.powi(4)) / 4.0;
            Section { a: PI * (ro * ro - ri * ri), i1: i, i2: i, i12: 0.0, j: 2.0 * i }
        }
        "BAR" => {
            let (b, h) = (d[0], d[1]);
            let (long, short) = (b.max(h), b.min(h));
            let r = short / long;
            let j = long * short.powi(3) * (1.0 / 3.0 - 0.21 * r * (1.0 - r.powi(4) / 12.0));
            from_rects(&[[0.0, b, 0.0, h]], j)
        }
        "BOX" => {
            let (b, h, t1, t2) = (d[0], d[1], d[2], d[3]);
            need(2.0 * t2 < b && 2.0 * t1 < h, "the walls (2·DIM4 < DIM1, 2·DIM3 < DIM2) must leave a hole")?;
            let j = 2.0 * t1 * t2 * (b - t2).powi(2) * (h - t1).powi(2) / (b * t2 + h * t1 - t2 * t2 - t1 * t1);
            let rects = [[0.0, b, 0.0, t1], [0.0, b, h - t1, h], [0.0, t2, t1, h - t1], [b - t2, b, t1, h - t1]];
            from_rects(&rects, j)
        }
        "I" => {
            let (h, a, b, tw, ta, tb) = (d[0], d[1], d[2], d[3], d[4], d[5]);
            need(ta + tb < h, "the flanges (DIM5 + DIM6) must be thinner than the height DIM1")?;
            need(tw <= a && tw <= b, "the web DIM4 must not be wider than the flanges")?;
            let j = (a * ta.powi(3) + b * tb.powi(3) + (h - 0.5 * (ta + tb)) * tw.powi(3)) / 3.0;
            let rects = [[-0.5 * a, 0.5 * a, 0.0, ta], [-0.5 * tw, 0.5 * tw, ta, h - tb], [-0.5 * b, 0.5 * b, h - tb, h]];
            from_rects(&rects, j)
        }
        "CHAN" => {
            let (b, h, tw, tf) = (d[0], d[1], d[2], d[3]);
            need(tw < b && 2.0 * tf < h, "the web DIM3 must be thinner than DIM1 and the flanges (2·DIM4) than DIM2")?;
            let j = (2.0 * (b - 0.5 * tw) * tf.powi(3) + (h - tf) * tw.powi(3)) / 3.0;
            let rects = [[0.0, tw, 0.0, h], [tw, b, 0.0, tf], [tw, b, h - tf, h]];
            from_rects(&rects, j)
        }
        "T" => {
            let (b, h, tf, tw) = (d[0], d[1], d[2], d[3]);
            need(tf < h && tw <= b, "the flange DIM3 must be thinner than DIM2 and the web DIM4 not wider than DIM1")?;
            let j = (b * tf.powi(3) + (h - 0.5 * tf) * tw.powi(3)) / 3.0;
            let rects = [[-0.5 * b, 0.5 * b, h - tf, h], [-0.5 * tw, 0.5 * tw, 0.0, h - tf]];
            from_rects(&rects, j)
        }
        "L" => {
            let (b, h, t1, t2) = (d[0], d[1], d[2], d[3]);
            need(t1 < h && t2 < b, "the legs' thicknesses DIM3, DIM4 must be less than DIM2, DIM1")?;
            let j = ((b - 0.5 * t2) * t1.powi(3) + (h - 0.5 * t1) * t2.powi(3)) / 3.0;
            from_rects(&[[0.0, b, 0.0, t1], [0.0, t2, t1, h]], j)
        }
        _ => return Err(format!("section type `{kind}` is not supported")),
    })
}
