//! Built-in measures of orientation, angular acceleration, specific force, energy by body and
//! height above a runway (the measurement placeholders of `hir::Measure`; their values on
//! the tree are in `formulate::measures`).

use super::eval::{Args, CallArg, Cx, Elaborator, R};
use super::hir::{BodyRef, Measure, Space};
use super::units::Dim;
use super::value::{Entity, Value};
use crate::diag::{Code, Diagnostic};
use crate::eqn::{BinOp, Dag, NodeId};
use crate::source::Span;

/// Standard gravity g₀ \[m/s²\] (3rd CGPM, 1901), the unit of a load factor.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The Tait–Bryan sequences `euler_angles` accepts (intrinsic: about the body's turning axes).
pub const EULER_SEQUENCES: &[&str] = &["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"];

/// Below this cos β of the middle angle (β within about 1e-10 rad of ±90°) the first and
/// third Euler angles are not separately defined: the third is reported as 0.
const GIMBAL_LOCK_COS: f64 = 1e-10;

impl Elaborator<'_> {
    /// `planar_angle`, `rotation_matrix`, `quaternion`, `euler_angles`,
    /// `angular_acceleration`, `specific_force`, `load_factor`, `runway_height`,
    /// `runway_height_rate`, and `kinetic_energy`/`potential_energy` of one body.
    pub(super) fn output_measure(&mut self, name: &'static str, a: &mut Args, cx: &Cx, span: Span) -> R<Value> {
        let m = self.measure_model(cx, name, span)?;
        match name {
            "planar_angle" => {
                let b = self.need(a, "body", 0)?;
                let body = self.body_arg(&b, name)?;
                let rel = self.relative_to(a, name)?;
                if self.models[m].space != Space::Planar {
                    return Err(self.error(
                        Diagnostic::error(Code::BadFunctionArgument, "`planar_angle` measures bodies of planar models")
                            .at(span, "in a spatial model")
                            .hint("in space use `euler_angles(body, \"zyx\")`, `quaternion(body)` or `rotation_matrix(body)`"),
                    ));
                }
                let ab = self.measure_var(m, Measure::PlanarAngle { body });
                let ar = self.measure_var(m, Measure::PlanarAngle { body: rel });
                Ok(Value::Num(self.dag.sub(ab, ar), Dim::ANGLE))
            }
            "rotation_matrix" | "quaternion" | "euler_angles" => {
                let b = self.need(a, "body", 0)?;
                let body = self.body_arg(&b, name)?;
                let seq = if name == "euler_angles" { Some(self.euler_sequence(a)?) } else { None };
                let rel = self.relative_to(a, name)?;
                let r: [[NodeId; 3]; 3] = std::array::from_fn(|row| {
                    std::array::from_fn(|col| {
                        self.measure_var(m, Measure::Rotation { body, relative_to: rel, row: row as u8, col: col as u8 })
                    })
                });
                Ok(match seq {
                    None if name == "rotation_matrix" => Value::Matrix(r.iter().map(|x| x.to_vec()).collect(), Dim::NONE),
                    None => Value::Vector(quaternion_of(&mut self.dag, &r).to_vec(), Dim::NONE),
                    Some(s) => Value::Vector(euler_of(&mut self.dag, &r, s).to_vec(), Dim::ANGLE),
                })
            }
            "angular_acceleration" => {
                let b = self.need(a, "body", 0)?;
                let body = self.body_arg(&b, name)?;
                let rel = self.relative_to(a, name)?;
                let frame = self.frame_arg(a, name, rel)?;
                self.measure_vector(cx, span, Dim::ANGULAR_ACCELERATION, true, |comp| Measure::AngularAcceleration {
                    body,
                    relative_to: rel,
                    frame,
                    comp,
                })
            }
            "specific_force" | "load_factor" => {
                let p = self.need(a, "point", 0)?;
                let point = self.point_arg(&p, name)?;
                let frame = self.frame_arg(a, name, point.body)?;
                let v = self.measure_vector(cx, span, Dim::ACCELERATION, false, |comp| Measure::SpecificForce { point, frame, comp })?;
                if name == "specific_force" {
                    return Ok(v);
                }
                let Value::Vector(e, _) = v else { unreachable!("a vector measure") };
                let g0 = self.dag.constant(STANDARD_GRAVITY);
                Ok(Value::Vector(e.into_iter().map(|x| self.dag.div(x, g0)).collect(), Dim::NONE))
            }
            "runway_height" | "runway_height_rate" => {
                let p = self.need(a, "point", 0)?;
                let point = self.point_arg(&p, name)?;
                let r = self.need(a, "runway", 1)?;
                let Value::Entity(Entity::Runway(runway)) = r.value else {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, format!("`{name}` takes a runway, found {}", r.value.describe()))
                            .at(r.span, "not a runway")
                            .hint("name a `runway` of the model"),
                    ));
                };
                self.runway(m, runway)?;
                let rate = name == "runway_height_rate";
                let dim = if rate { Dim::VELOCITY } else { Dim::LENGTH };
                Ok(Value::Num(self.measure_var(m, Measure::RunwayHeight { point, runway, rate }), dim))
            }
            _ => self.body_energy(name, a, m),
        }
    }

    /// `kinetic_energy(body)`, `potential_energy(body)`: the energies of one rigid body.
    fn body_energy(&mut self, name: &'static str, a: &mut Args, m: usize) -> R<Value> {
        let x = self.need(a, "body", 0)?;
        let b = self.body_arg(&x, name)?;
        let BodyRef::Body(bi) = b else {
            return Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("`{name}` of the ground"))
                    .at(x.span, "the ground has no energy")
                    .hint(format!("name a body, or write `{name}()` for the whole model")),
            ));
        };
        if self.body(m, bi)?.flexible.is_some() {
            return Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("`{name}` of one body measures a rigid body"))
                    .at(x.span, "a flexible body")
                    .hint(format!("the energy of a flexible body is shared with its modes; use `{name}()` for the whole model")),
            ));
        }
        let kinetic = name == "kinetic_energy";
        Ok(Value::Num(self.measure_var(m, Measure::BodyEnergy { body: bi, kinetic }), Dim::ENERGY))
    }

    fn measure_model(&mut self, cx: &Cx, name: &str, span: Span) -> R<usize> {
        match cx.measure_model {
            Some(m) => Ok(m),
            None => Err(self.error(
                Diagnostic::error(Code::StateDependent, format!("`{name}` is only available in outputs"))
                    .at(span, "measures the motion")
                    .hint("use it in `output NAME = …`"),
            )),
        }
    }

    /// The optional `frame = BODY` of a measure (default `default`).
    pub(super) fn frame_arg(&mut self, a: &mut Args, name: &str, default: BodyRef) -> R<BodyRef> {
        match a.take("frame", usize::MAX) {
            Some(x) => self.body_arg(&x, name),
            None => Ok(default),
        }
    }

    /// The axes of `euler_angles`: a string naming one of [`EULER_SEQUENCES`], as axis indices.
    fn euler_sequence(&mut self, a: &mut Args) -> R<[usize; 3]> {
        let x = self.need(a, "sequence", 1)?;
        let s = match &x.value {
            Value::Str(s) => s.clone(),
            other => return Err(self.bad_sequence(&x, format!("the sequence is a string, found {}", other.describe()))),
        };
        if !EULER_SEQUENCES.contains(&s.as_str()) {
            return Err(self.bad_sequence(&x, format!("`{s}` is not a Tait–Bryan sequence")));
        }
        Ok(std::array::from_fn(|i| (s.as_bytes()[i] - b'x') as usize))
    }

    fn bad_sequence(&mut self, x: &CallArg, label: String) -> super::eval::Reported {
        self.error(
            Diagnostic::error(Code::BadFunctionArgument, "`euler_angles` needs a sequence of three different axes")
                .at(x.span, label)
                .note(format!("sequences: {}", EULER_SEQUENCES.iter().map(|s| format!("\"{s}\"")).collect::<Vec<_>>().join(", ")))
                .hint("\"zyx\" is yaw, pitch, roll; proper Euler sequences (\"zxz\", …) are not supported"),
        )
    }
}

/// The unit quaternion (w, x, y, z) of a rotation matrix, scalar first and w ≥ 0, by
/// Shepperd's method (J. Guidance Control 1 (3), 1978, 223–224): the largest of 4w², 4x²,
/// 4y², 4z² is taken from the diagonal, the others from the off-diagonal sums, so no division
/// is by less than ½.
fn quaternion_of(dag: &mut Dag, r: &[[NodeId; 3]; 3]) -> [NodeId; 4] {
    let tr = dag.sum(vec![r[0][0], r[1][1], r[2][2]]);
    let diff = |dag: &mut Dag, i: usize, j: usize| dag.sub(r[i][j], r[j][i]);
    let sum = |dag: &mut Dag, i: usize, j: usize| dag.add(r[i][j], r[j][i]);
    // Component k of the four candidates (k = 0: w; 1..3: x, y, z), each from its own
    // largest square: 4 c² = 1 + (signed diagonal sum).
    let half = dag.constant(0.5);
    let quarter = dag.constant(0.25);
    let big = |dag: &mut Dag, signs: [f64; 3]| {
        let t: Vec<NodeId> = (0..3).map(|i| if signs[i] > 0.0 { r[i][i] } else { dag.neg(r[i][i]) }).collect();
        let s = dag.sum(t);
        let s1 = dag.add(Dag::ONE, s);
        let root = dag.sqrt(s1);
        dag.mul(half, root)
    };
    let over = |dag: &mut Dag, n: NodeId, c: NodeId| {
        let q = dag.div(n, c);
        dag.mul(quarter, q)
    };
    let w0 = big(dag, [1.0, 1.0, 1.0]);
    let (a, b, c) = (diff(dag, 2, 1), diff(dag, 0, 2), diff(dag, 1, 0));
    let cand_w = [w0, over(dag, a, w0), over(dag, b, w0), over(dag, c, w0)];
    let x0 = big(dag, [1.0, -1.0, -1.0]);
    let (a, b, c) = (diff(dag, 2, 1), sum(dag, 0, 1), sum(dag, 0, 2));
    let cand_x = [over(dag, a, x0), x0, over(dag, b, x0), over(dag, c, x0)];
    let y0 = big(dag, [-1.0, 1.0, -1.0]);
    let (a, b, c) = (diff(dag, 0, 2), sum(dag, 0, 1), sum(dag, 1, 2));
    let cand_y = [over(dag, a, y0), over(dag, b, y0), y0, over(dag, c, y0)];
    let z0 = big(dag, [-1.0, -1.0, 1.0]);
    let (a, b, c) = (diff(dag, 1, 0), sum(dag, 0, 2), sum(dag, 1, 2));
    let cand_z = [over(dag, a, z0), over(dag, b, z0), over(dag, c, z0), z0];
    // Which square is largest: tr vs each diagonal entry, then the diagonal among itself.
    let d_max = {
        let m = dag.bin(BinOp::Max, r[1][1], r[2][2]);
        dag.bin(BinOp::Max, r[0][0], m)
    };
    let use_w = dag.bin(BinOp::Le, d_max, tr);
    let yz_max = dag.bin(BinOp::Max, r[1][1], r[2][2]);
    let use_x = dag.bin(BinOp::Le, yz_max, r[0][0]);
    let use_y = dag.bin(BinOp::Le, r[2][2], r[1][1]);
    let picked: [NodeId; 4] = std::array::from_fn(|k| {
        let yz = dag.select(use_y, cand_y[k], cand_z[k]);
        let xyz = dag.select(use_x, cand_x[k], yz);
        dag.select(use_w, cand_w[k], xyz)
    });
    // q and −q are the same rotation: the one with w ≥ 0.
    let negative = dag.bin(BinOp::Lt, picked[0], Dag::ZERO);
    picked.map(|q| {
        let n = dag.neg(q);
        dag.select(negative, n, q)
    })
}

/// Intrinsic Tait–Bryan angles (α, β, γ) about the axes `seq` = (i, j, k) of a rotation
/// matrix R = Rᵢ(α) Rⱼ(β) Rₖ(γ): with e = +1 for a cyclic sequence (xyz, yzx, zxy) and −1
/// otherwise, β = atan2(e Rᵢₖ, √(Rᵢᵢ² + Rᵢⱼ²)) ∈ [−π/2, π/2], α = atan2(−e Rⱼₖ, Rₖₖ),
/// γ = atan2(−e Rᵢⱼ, Rᵢᵢ) ∈ (−π, π]. At gimbal lock (cos β < 1e-10) γ = 0 and α =
/// atan2(e Rₖⱼ, Rⱼⱼ) carries the whole turn about the aligned axes.
fn euler_of(dag: &mut Dag, r: &[[NodeId; 3]; 3], seq: [usize; 3]) -> [NodeId; 3] {
    let [i, j, k] = seq;
    let cyclic = (j + 3 - i) % 3 == 1;
    let signed = |dag: &mut Dag, x: NodeId| if cyclic { x } else { dag.neg(x) };
    let neg_signed = |dag: &mut Dag, x: NodeId| if cyclic { dag.neg(x) } else { x };
    let sq = {
        let a = dag.square(r[i][i]);
        let b = dag.square(r[i][j]);
        dag.add(a, b)
    };
    let cos_b = dag.sqrt(sq);
    let sb = signed(dag, r[i][k]);
    let beta = dag.bin(BinOp::Atan2, sb, cos_b);
    let ya = neg_signed(dag, r[j][k]);
    let alpha = dag.bin(BinOp::Atan2, ya, r[k][k]);
    let yg = neg_signed(dag, r[i][j]);
    let gamma = dag.bin(BinOp::Atan2, yg, r[i][i]);
    let yl = signed(dag, r[k][j]);
    let alpha_lock = dag.bin(BinOp::Atan2, yl, r[j][j]);
    let limit = dag.constant(GIMBAL_LOCK_COS);
    let locked = dag.bin(BinOp::Lt, cos_b, limit);
    let alpha = dag.select(locked, alpha_lock, alpha);
    let gamma = dag.select(locked, Dag::ZERO, gamma);
    [alpha, beta, gamma]
}
