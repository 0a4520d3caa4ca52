//! Elaboration of half models: `symmetry = plane(y = 0 m)` in a flexible body, the half's
//! symmetric and antisymmetric mode sets (`component(symmetric = …, antisymmetric = …)`), the
//! full structure that becomes the body, and points on the other side (`mirror(node(k))`).
//! The mechanics are in `fem::symmetry`.

use super::eval::{Cx, Elaborator, R};
use super::flexible::{field, modal_error, record_kind};
use super::hir;
use super::model::Props;
use crate::diag::{Code, Diagnostic};
use crate::fem::modal::{ModalBasis, ModalSpec};
use crate::fem::symmetry::{self, Half, Plane, Selection, Symmetric, SymmetryError};
use crate::fem::Mesh;
use crate::source::Span;

impl<'a> Elaborator<'a> {
    /// The body's plane of symmetry, if it has one, and the half it makes of the mesh.
    pub(super) fn symmetry_plane(
        &mut self,
        props: &Props<'a>,
        mesh: &Mesh,
        mesh_span: Span,
        planar: bool,
        cx: &Cx,
    ) -> R<Option<(Half, Span)>> {
        let Some((_, e)) = props.get("symmetry") else { return Ok(None) };
        let v = self.eval(e, cx)?;
        let Some(("plane", f)) = record_kind(&v) else {
            return Err(self.structure_error(e.span, "`symmetry` is a plane of symmetry", "expected `plane(y = 0 m)`"));
        };
        let f = f.to_vec();
        let axis = field(&f, "axis").and_then(|x| self.consts(x)).map_or(1, |c| c[0] as usize);
        let offset = field(&f, "offset").and_then(|x| self.consts(x)).map_or(0.0, |c| c[0]);
        if planar && axis == 2 {
            return Err(self.error(
                Diagnostic::error(Code::NotPlanar, "a planar model's plane of symmetry is normal to x or y")
                    .at(e.span, "the model's own plane")
                    .hint("write `plane(x = …)` or `plane(y = …)`: in a planar model the plane of symmetry is a line of the model's plane"),
            ));
        }
        let plane = Plane { axis, offset };
        match Half::new(mesh, plane) {
            Ok(h) => Ok(Some((h, e.span))),
            Err(err) => Err(self.symmetry_error(mesh, &plane, err, e.span, mesh_span)),
        }
    }

    fn symmetry_error(&mut self, mesh: &Mesh, plane: &Plane, err: SymmetryError, at: Span, mesh_span: Span) -> super::eval::Reported {
        let number = |n: usize| mesh.node_number(n);
        let p = plane.describe();
        let d = match err {
            SymmetryError::NoNodeOnPlane { nearest, distance } => Diagnostic::error(
                Code::SymmetryPlaneEmpty,
                format!("no node of the mesh lies on the plane of symmetry {p}"),
            )
            .at(at, format!("the nearest, node {}, is {} m from it", number(nearest), crate::diag::num(distance)))
            .also(mesh_span, "the half")
            .note("the half and its mirror image are joined at the nodes on the plane, which both sides share")
            .hint("give the plane through the half's centreline nodes, or give the half its nodes on the plane"),
            SymmetryError::Across { this_side, other_side } => Diagnostic::error(
                Code::NotAHalf,
                format!("nodes {} and {} lie on opposite sides of the plane of symmetry {p}: the mesh is not a half", number(this_side), number(other_side)),
            )
            .at(mesh_span, "nodes on both sides")
            .also(at, "the plane")
            .hint("give one side of the structure with its parts on the plane, or remove `symmetry` to analyse the whole structure as it is"),
            SymmetryError::AsymmetricPart { what, node } => Diagnostic::error(
                Code::AsymmetricPlanePart,
                format!("{what} lies on the plane of symmetry {p} but is not its own mirror image"),
            )
            .at(mesh_span, format!("at node {}", number(node)))
            .also(at, "the plane")
            .note("a part on the plane is shared by both sides, so it must be symmetric about the plane")
            .hint("a beam on the plane needs a principal axis of its section along the plane's normal; a mass on it an offset in the plane and no products of inertia with the normal; or move the part off the plane"),
            SymmetryError::ObliqueAxes { node } => Diagnostic::error(
                Code::AsymmetricPlanePart,
                format!("node {} lies on the plane of symmetry {p} with displacement axes oblique to it", number(node)),
            )
            .at(mesh_span, "its coordinate system (CD)")
            .also(at, "the plane")
            .hint("give the nodes on the plane displacement axes along and across its normal (or the basic system)"),
            SymmetryError::PlaneDependent { what, node } => Diagnostic::error(
                Code::AsymmetricPlanePart,
                format!("{what} makes node {} on the plane of symmetry {p} follow nodes off it", number(node)),
            )
            .at(mesh_span, "in this mesh")
            .also(at, "the plane")
            .note("its mirror image would make the same components depend on the other side as well")
            .hint("make the node on the plane the element's independent (RBE2) node, or move the reference (RBE3) node off the plane"),
        };
        self.error(d)
    }

    /// Moves the points written `mirror(node(k))` to the mirror of node k.
    pub(super) fn place_mirrored_points(
        &mut self,
        points: &mut [hir::NamedPoint],
        mirrored: &[(usize, Span)],
        half: Option<&Half>,
    ) -> R<()> {
        let Some(&(_, first)) = mirrored.first() else { return Ok(()) };
        let Some(half) = half else {
            return Err(self.error(
                Diagnostic::error(Code::NoSymmetryPlane, "a mirror node of a body without a plane of symmetry")
                    .at(first, "`mirror` needs a half model")
                    .hint("give the body its plane (`symmetry = plane(y = 0 m)`) or name the node itself"),
            ));
        };
        for &(i, span) in mirrored {
            let Some(n) = points[i].node else { continue };
            if half.on_plane[n] {
                self.diagnose(
                    Diagnostic::warning(
                        Code::MirrorOnPlane,
                        format!("node {} lies on the plane of symmetry: its mirror is itself", half.mesh.node_number(n)),
                    )
                    .at(span, "on the plane")
                    .hint("write `node(k)` for a node both sides share"),
                );
            }
            let m = half.mirror[n];
            points[i].node = Some(m);
            points[i].offset = half.full.nodes[m].map(|c| self.dag.constant(c));
        }
        Ok(())
    }

    /// The modes of a half model: the mode set (on the half's nodes), the modes of the full
    /// structure, and what the body keeps of the half.
    pub(super) fn half_modes(
        &mut self,
        mesh: &Mesh,
        half: Option<(Half, Span)>,
        spec: ModalSpec,
        per_set: [Option<usize>; 2],
        modes_span: Span,
        mesh_span: Span,
    ) -> R<(ModalSpec, ModalBasis, Box<Symmetric>)> {
        let Some((half, _)) = half else {
            return Err(self.error(
                Diagnostic::error(Code::NoSymmetryPlane, "symmetric or antisymmetric modes of a body without a plane of symmetry")
                    .at(modes_span, "modes of a half model")
                    .hint("give the body its plane of symmetry (`symmetry = plane(y = 0 m)`), or ask for `component(count, …)`"),
            ));
        };
        let selection = match per_set {
            [None, None] => Selection::Both,
            [s, a] => {
                if spec.count.is_some() || spec.cutoff.is_some() {
                    return Err(self.error(
                        Diagnostic::error(Code::BadArguments, "a half model's modes are counted per set or in all, not both")
                            .at(modes_span, "a count and counts per set")
                            .hint("write `component(10, …)` for the 10 lowest of both sets, or `component(symmetric = 6, antisymmetric = 4, …)`"),
                    ));
                }
                Selection::Each { symmetric: s.unwrap_or(0), antisymmetric: a.unwrap_or(0) }
            }
        };
        if selection == Selection::Both && spec.count.is_some() && !spec.interface.is_empty() {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "a half model with interface nodes takes its counts per set")
                    .at(modes_span, "a count of both sets together")
                    .note("each set's interface modes come with its normal modes, so the lowest modes of both together are not a Craig–Bampton basis of the full structure")
                    .hint("write `component(symmetric = 4, antisymmetric = 4, interface = …)`"),
            ));
        }
        match symmetry::reduce(&half, &spec, selection) {
            Ok(modes) => {
                let full_spec = half.full_spec(&spec);
                let sym = Symmetric { half, spec, selection, sets: modes.sets, rigid: modes.rigid };
                Ok((full_spec, modes.basis, Box::new(sym)))
            }
            Err(e) => {
                let too_many = matches!(e, crate::fem::modal::ModalError::TooManyModes { .. });
                let (d, label) = modal_error(mesh, e);
                Err(self.error(d.at(if too_many { modes_span } else { mesh_span }, label)))
            }
        }
    }
}
