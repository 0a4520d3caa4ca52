//! The diagnostics of meshes that cannot be reduced to modes: a mechanism, contradicting
//! constraints, too many modes (shared by flexible bodies and `mbdc modes DECK`).

use crate::diag::{Code, Diagnostic};
use crate::fem::modal::ModalError;
use crate::fem::reduction::ReductionError;
use crate::fem::Mesh;

/// The diagnostic (without its place) of a mode set that cannot be computed, and the label
/// for the place: the mode set for too many modes, the mesh otherwise.
pub fn modal_error(mesh: &Mesh, e: ModalError) -> (Diagnostic, &'static str) {
    match e {
        ModalError::TooManyModes { requested, available } => (
            Diagnostic::error(
                Code::TooManyModes,
                format!("{requested} modes requested, but the held mesh has {available} degrees of freedom"),
            )
            .hint("ask for fewer modes or refine the mesh (more `elements`)"),
            "too many modes",
        ),
        ModalError::NotHeld { dof } => {
            let at = dof.map_or(String::new(), |(n, c)| format!(" (first at {}, {})", mesh.node_label(n), component_name(c)));
            (
                Diagnostic::error(Code::BadMesh, format!("the mesh's stiffness is singular on its free degrees of freedom{at}"))
                    .hint("check that the nodes form one connected structure and that the constraints hold every rigid-body motion"),
                "a mesh in pieces, or a mechanism",
            )
        }
        ModalError::NotConverged { iterations } => {
            (Diagnostic::error(Code::BadMesh, format!("the eigensolver did not converge in {iterations} iterations")), "this mesh")
        }
        ModalError::Unstable { mode } => {
            (Diagnostic::error(Code::BadMesh, format!("mode {} has no positive stiffness", mode + 1)), "this mesh")
        }
        ModalError::Constraints(e) => (constraint_error(mesh, &e), "in this mesh"),
    }
}

/// A DOF component as NASTRAN numbers it (1–6) with its meaning.
pub fn component_name(c: usize) -> &'static str {
    ["component 1 (x)", "component 2 (y)", "component 3 (z)", "component 4 (θx)", "component 5 (θy)", "component 6 (θz)"][c.min(5)]
}

/// The diagnostic of contradicting multi-point or single-point constraints.
pub fn constraint_error(mesh: &Mesh, e: &ReductionError) -> Diagnostic {
    match e {
        ReductionError::Overconstrained { node, component, what } => Diagnostic::error(
            Code::BadMesh,
            format!("{}, {} is constrained twice: by {what}", mesh.node_label(*node), component_name(*component)),
        )
        .hint("a dependent component of a rigid or interpolation element must not be dependent again or held by a single-point constraint"),
        ReductionError::Cycle { node } => {
            Diagnostic::error(Code::BadMesh, format!("rigid elements depend on each other in a cycle through {}", mesh.node_label(*node)))
                .hint("make every chain of rigid elements end at an independent node")
        }
        ReductionError::Undetermined { element } => Diagnostic::error(
            Code::BadMesh,
            format!("interpolation element {} cannot determine its reference node's rotations", element + 1),
        )
        .hint("give it at least three source nodes not on one line, or only translation components (123)"),
    }
}
