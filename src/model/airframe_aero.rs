//! Airframe aerodynamics on the tree: each `aerodynamics` element's reference point on its
//! (rigid) body and its laws in the model's DAG, joint states written in q and u.

use super::{Body, Importer, Joint, TreePoint};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::Dag;
use crate::sema::hir::{self, BodyRef};

/// An `aerodynamics` element of the model: the program's element with its reference point
/// on a tree body; `cl`, `cd`, `cm` are over the angle-of-attack placeholder
/// (`Var::Measure` of `TreeMeasure::Airframe { field: Alpha }`), q, u, z, t and p.
pub type Airframe = hir::Airframe<TreePoint>;

#[allow(clippy::too_many_arguments)]
pub(super) fn lower(
    h: &hir::Model,
    imp: &mut Importer,
    dag: &mut Dag,
    joint_of_hir: &[usize],
    body_of_hir: &[usize],
    joints: &[Joint],
    bodies: &[Body],
    diags: &mut Diagnostics,
) -> Vec<Airframe> {
    let mut out = Vec::new();
    for a in &h.airframes {
        let BodyRef::Body(hb) = a.at.body else { continue };
        let b = body_of_hir[hb];
        // The angle of attack is the rigid frame's; on a flexible body the loads would also
        // have to follow the section's elastic rotation and load the modes.
        if bodies[b].flex.is_some() {
            diags.push(
                Diagnostic::error(
                    Code::AirframeBody,
                    format!("aerodynamics element `{}` is on flexible body `{}`", a.name, bodies[b].name),
                )
                .at(a.span, "this element")
                .also(bodies[b].span, "a flexible body")
                .hint("put the reference point on a rigid body of the airframe (the centre section): its frame sets the angle of attack"),
            );
            continue;
        }
        let mut law = |dag: &mut Dag, n| {
            let n = imp.node(dag, n);
            super::joint_state_law(dag, n, h, joint_of_hir, joints).map_err(|j| {
                diags.push(
                    Diagnostic::error(
                        Code::UnsupportedJointForce,
                        format!(
                            "a coefficient of aerodynamics element `{}` uses joint `{}`, which closes a kinematic loop",
                            a.name, h.joints[j].name
                        ),
                    )
                    .at(a.span, "this element")
                    .hint("write it with coordinates of tree joints"),
                )
            })
        };
        let (Ok(cl), Ok(cd), Ok(cm)) = (law(dag, a.cl), law(dag, a.cd), law(dag, a.cm)) else { continue };
        out.push(Airframe {
            name: a.name.clone(),
            span: a.span,
            at: TreePoint { body: Some(b), offset: imp.vec(dag, &a.at.offset), node: None },
            area: imp.node(dag, a.area),
            chord: imp.node(dag, a.chord),
            density: imp.node(dag, a.density),
            cl,
            cd,
            cm,
            wind: imp.vec(dag, &a.wind),
            runway: a.runway,
            forward: a.forward,
            up: a.up,
        });
    }
    out
}
