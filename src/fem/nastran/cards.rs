//! Typed bulk-data cards (MSC Nastran Quick Reference Guide field layouts), collected by id
//! into [`BulkData`]. Values stay in the deck's units; references are checked by
//! [`super::convert::to_mesh`].

use super::fields::{is_real, parse_int, RawCard, RawDeck, R};
use super::sections;
use super::{ErrorKind, Loc, NastranError, SourceFile};
use crate::fem::Dofs;
use std::collections::{BTreeMap, HashMap};

#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub cp: u32,
    /// Coordinates in system CP.
    pub x: [f64; 3],
    pub cd: u32,
    /// Permanent single-point constraints.
    pub ps: Dofs,
    pub loc: Loc,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoordKind {
    Rectangular,
    Cylindrical,
    Spherical,
}

/// CORD2R/C/S: origin A, a point B on the z axis and C in the x–z plane, in system `rid`.
#[derive(Clone, Debug, PartialEq)]
pub struct Coord {
    pub kind: CoordKind,
    pub rid: u32,
    pub a: [f64; 3],
    pub b: [f64; 3],
    pub c: [f64; 3],
    pub loc: Loc,
}

/// The orientation of a bar's plane 1: a vector (components in GA's displacement system, or
/// in the basic system when `basic`) or a grid G0 (v = G0 − GA).
#[derive(Clone, Debug, PartialEq)]
pub enum Orientation {
    Vector { v: [f64; 3], basic: bool },
    Grid(u32),
}

/// CBAR or CBEAM.
#[derive(Clone, Debug, PartialEq)]
pub struct Bar {
    pub beam: bool,
    pub pid: u32,
    pub ga: u32,
    pub gb: u32,
    pub orientation: Orientation,
    pub loc: Loc,
}

/// A bar or beam section (PBAR, PBARL, PBEAM end A): area, area moments about element z (I1,
/// plane 1) and y (I2), product I12, torsion constant J, non-structural mass per length.
#[derive(Clone, Debug, PartialEq)]
pub struct BarProperty {
    pub card: &'static str,
    pub mid: u32,
    pub a: f64,
    pub i1: f64,
    pub i2: f64,
    pub i12: f64,
    pub j: f64,
    pub nsm: f64,
    /// Non-structural mass moment of inertia per length about the axis (PBEAM NSI).
    pub nsi: f64,
    /// Shear area factors (K1 plane 1, K2 plane 2); None: no shear flexibility.
    pub k: Option<[f64; 2]>,
    pub loc: Loc,
}

/// Rod section (PROD, or CONROD's own fields).
#[derive(Clone, Debug, PartialEq)]
pub struct RodSection {
    pub mid: u32,
    pub a: f64,
    pub j: f64,
    pub nsm: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RodProperty {
    /// CROD: a PROD id.
    Pid(u32),
    /// CONROD: the section on the element card.
    Inline(RodSection),
}

#[derive(Clone, Debug, PartialEq)]
pub struct RodElement {
    pub g: [u32; 2],
    pub property: RodProperty,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Stiffness {
    /// CELAS1: a PELAS id.
    Pid(u32),
    /// CELAS2: the value on the card.
    Value(f64),
}

/// CELAS1/CELAS2: (grid, component 1–6) pairs, the second absent when grounded.
#[derive(Clone, Debug, PartialEq)]
pub struct Elas {
    pub k: Stiffness,
    pub a: (u32, u8),
    pub b: Option<(u32, u8)>,
    pub loc: Loc,
}

/// CONM2: mass, offset X and inertia (I11, I21, I22, I31, I32, I33 as on the card) in system
/// `cid` (−1: X is the absolute position in the basic system).
#[derive(Clone, Debug, PartialEq)]
pub struct Conm2 {
    pub grid: u32,
    pub cid: i64,
    pub mass: f64,
    pub x: [f64; 3],
    pub i: [f64; 6],
    pub loc: Loc,
}

/// CQUAD4 (4 grids) or CTRIA3 (3).
#[derive(Clone, Debug, PartialEq)]
pub struct ShellElement {
    pub pid: u32,
    pub grids: Vec<u32>,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Pshell {
    pub mid: u32,
    pub t: f64,
    pub nsm: f64,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Pelas {
    pub k: f64,
    pub loc: Loc,
}

/// MAT1 after the two-of-E/G/ν rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Mat1 {
    pub e: f64,
    pub g: f64,
    pub nu: f64,
    pub rho: f64,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Rbe2 {
    pub gn: u32,
    pub cm: Dofs,
    pub gm: Vec<u32>,
    pub loc: Loc,
}

/// RBE3: reference grid and components, and groups (weight, components, grids).
#[derive(Clone, Debug, PartialEq)]
pub struct Rbe3 {
    pub refgrid: u32,
    pub refc: Dofs,
    pub groups: Vec<(f64, Dofs, Vec<u32>)>,
    pub loc: Loc,
}

/// A list of ids with `THRU` ranges (a range takes the grids that exist in it).
#[derive(Clone, Debug, PartialEq)]
pub enum IdItem {
    One(u32),
    Thru(u32, u32),
}

/// One SPC or SPC1 card's constraints in a set.
#[derive(Clone, Debug, PartialEq)]
pub struct SpcEntry {
    pub dofs: Dofs,
    pub grids: Vec<IdItem>,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Set1 {
    pub ids: Vec<IdItem>,
    pub loc: Loc,
}

/// A deck's cards by id, in the deck's units.
///
/// Invariants: ids are unique within each of NASTRAN's id spaces (grids; coordinate systems;
/// elements — bars, rods, springs, masses, shells, RBEs; properties; materials; sets);
/// every `loc` indexes `files`; numbers are finite. References between cards are not yet
/// checked. `unsupported` counts the cards the import does not read, by name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BulkData {
    pub files: Vec<SourceFile>,
    pub grids: BTreeMap<u32, Grid>,
    pub coords: BTreeMap<u32, Coord>,
    pub bars: BTreeMap<u32, Bar>,
    pub rods: BTreeMap<u32, RodElement>,
    pub springs: BTreeMap<u32, Elas>,
    pub masses: BTreeMap<u32, Conm2>,
    pub shells: BTreeMap<u32, ShellElement>,
    pub rbe2: BTreeMap<u32, Rbe2>,
    pub rbe3: BTreeMap<u32, Rbe3>,
    pub bar_properties: BTreeMap<u32, BarProperty>,
    pub rod_properties: BTreeMap<u32, (RodSection, Loc)>,
    pub spring_properties: BTreeMap<u32, Pelas>,
    pub shell_properties: BTreeMap<u32, Pshell>,
    pub materials: BTreeMap<u32, Mat1>,
    /// SPC/SPC1 by set id.
    pub spcs: BTreeMap<u32, Vec<SpcEntry>>,
    pub sets: BTreeMap<u32, Set1>,
    pub unsupported: BTreeMap<String, usize>,
}

impl BulkData {
    /// The same cards with every location reset and no file texts: for comparing the content
    /// of decks written differently.
    pub fn content(mut self) -> BulkData {
        fn clear<T>(m: &mut BTreeMap<u32, T>, loc: impl Fn(&mut T) -> &mut Loc) {
            m.values_mut().for_each(|v| *loc(v) = Loc::default());
        }
        self.files.clear();
        clear(&mut self.grids, |c| &mut c.loc);
        clear(&mut self.coords, |c| &mut c.loc);
        clear(&mut self.bars, |c| &mut c.loc);
        clear(&mut self.rods, |c| &mut c.loc);
        clear(&mut self.springs, |c| &mut c.loc);
        clear(&mut self.masses, |c| &mut c.loc);
        clear(&mut self.shells, |c| &mut c.loc);
        clear(&mut self.rbe2, |c| &mut c.loc);
        clear(&mut self.rbe3, |c| &mut c.loc);
        clear(&mut self.bar_properties, |c| &mut c.loc);
        clear(&mut self.rod_properties, |c| &mut c.1);
        clear(&mut self.spring_properties, |c| &mut c.loc);
        clear(&mut self.shell_properties, |c| &mut c.loc);
        clear(&mut self.materials, |c| &mut c.loc);
        clear(&mut self.sets, |c| &mut c.loc);
        self.spcs.values_mut().flatten().for_each(|s| s.loc = Loc::default());
        self
    }
}

/// The namespaces of ids.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
enum Space {
    Grid,
    Coord,
    Element,
    Property,
    Material,
    Set,
}

struct Builder {
    bulk: BulkData,
    seen: HashMap<(Space, u32), usize>,
    errors: Vec<NastranError>,
}

/// Typed cards from card images.
pub fn build(deck: RawDeck) -> Result<BulkData, Vec<NastranError>> {
    let mut b = Builder { bulk: BulkData { files: deck.files, ..BulkData::default() }, seen: HashMap::new(), errors: Vec::new() };
    for card in &deck.cards {
        if let Err(e) = b.card(card) {
            b.errors.push(e);
        }
    }
    if b.errors.is_empty() {
        Ok(b.bulk)
    } else {
        Err(b.errors)
    }
}

impl Builder {
    /// Claims an id in its namespace (an error if a card already has it).
    fn claim(&mut self, space: Space, id: u32, card: &RawCard) -> R<()> {
        if let Some(line) = self.seen.insert((space, id), card.loc.line) {
            let msg = format!("{} {id}: the id is already used (line {line})", card.name);
            return Err(card.err(ErrorKind::Duplicate, msg, format!("give every {space:?} a distinct id").to_lowercase()));
        }
        Ok(())
    }

    fn card(&mut self, c: &RawCard) -> R<()> {
        match c.name.as_str() {
            "GRID" => self.grid(c),
            "GRDSET" => Err(c.err(ErrorKind::Unsupported, "GRDSET is not supported", "write CP, CD and PS on each GRID")),
            "CORD2R" | "CORD2C" | "CORD2S" => self.cord2(c),
            "CBAR" | "CBEAM" => self.bar(c),
            "PBAR" => self.pbar(c),
            "PBARL" => self.pbarl(c),
            "PBEAM" => self.pbeam(c),
            "CROD" | "CONROD" => self.rod(c),
            "PROD" => self.prod(c),
            "CELAS1" | "CELAS2" => self.elas(c),
            "PELAS" => self.pelas(c),
            "CONM2" => self.conm2(c),
            "CQUAD4" | "CTRIA3" => self.shell(c),
            "PSHELL" => self.pshell(c),
            "MAT1" => self.mat1(c),
            "RBE2" => self.rbe2(c),
            "RBE3" => self.rbe3(c),
            "SPC" | "SPC1" => self.spc(c),
            "SET1" => self.set1(c),
            name => {
                *self.bulk.unsupported.entry(name.to_string()).or_insert(0) += 1;
                Ok(())
            }
        }
    }

    fn grid(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "ID")?;
        let cp = c.opt_id(1, "CP")?.unwrap_or(0);
        let x = c.reals::<3>(2, "X")?;
        let cd = c.opt_id(5, "CD")?.unwrap_or(0);
        let ps = c.dofs(6, "PS")?;
        if c.opt_id(7, "SEID")?.is_some() {
            return Err(c.err(ErrorKind::Unsupported, format!("GRID {id}: superelements (SEID) are not supported"), "leave SEID blank"));
        }
        self.claim(Space::Grid, id, c)?;
        self.bulk.grids.insert(id, Grid { cp, x, cd, ps, loc: c.loc.clone() });
        Ok(())
    }

    fn cord2(&mut self, c: &RawCard) -> R<()> {
        let kind = match c.name.as_str() {
            "CORD2R" => CoordKind::Rectangular,
            "CORD2C" => CoordKind::Cylindrical,
            _ => CoordKind::Spherical,
        };
        let id = c.id(0, "CID")?;
        let rid = c.opt_id(1, "RID")?.unwrap_or(0);
        let (a, b, cc) = (c.reals::<3>(2, "A")?, c.reals::<3>(5, "B")?, c.reals::<3>(8, "C")?);
        self.claim(Space::Coord, id, c)?;
        self.bulk.coords.insert(id, Coord { kind, rid, a, b, c: cc, loc: c.loc.clone() });
        Ok(())
    }

    fn bar(&mut self, c: &RawCard) -> R<()> {
        let beam = c.name == "CBEAM";
        let id = c.id(0, "EID")?;
        let pid = c.opt_id(1, "PID")?.unwrap_or(id);
        let (ga, gb) = (c.id(2, "GA")?, c.id(3, "GB")?);
        let offt = c.raw(7);
        let basic = match offt.as_bytes().first() {
            None | Some(b'G') => false,
            Some(b'B') => true,
            _ => return Err(c.bad_offt(id)),
        };
        let orientation = if c.raw(4).is_empty() {
            let hint = "give the orientation vector X1–X3 or a grid G0 (BAROR/BEAMOR defaults are not supported)";
            return Err(c.err(ErrorKind::Field, format!("{} {id}: no orientation vector", c.name), hint));
        } else if parse_int(c.raw(4)).is_some() {
            Orientation::Grid(c.id(4, "G0")?)
        } else {
            Orientation::Vector { v: c.reals::<3>(4, "X")?, basic }
        };
        // PA, PB (pin flags) and the offsets WA, WB.
        if c.dofs(8, "PA")?.0 != 0 || c.dofs(9, "PB")?.0 != 0 {
            let hint = "pin flags (releases) are not supported: leave PA and PB blank";
            return Err(c.err(ErrorKind::Unsupported, format!("{} {id}: pin flags PA/PB are not supported", c.name), hint));
        }
        if c.reals::<6>(10, "W")?.iter().any(|&w| w != 0.0) {
            let hint = "offsets are not supported: move the grids to the element's axis";
            return Err(c.err(ErrorKind::Unsupported, format!("{} {id}: offsets WA/WB are not supported", c.name), hint));
        }
        if beam && (c.opt_id(16, "SA")?.is_some() || c.opt_id(17, "SB")?.is_some()) {
            return Err(c.err(
                ErrorKind::Unsupported,
                format!("CBEAM {id}: warping points SA/SB are not supported"),
                "leave SA and SB blank",
            ));
        }
        self.claim(Space::Element, id, c)?;
        self.bulk.bars.insert(id, Bar { beam, pid, ga, gb, orientation, loc: c.loc.clone() });
        Ok(())
    }

    fn pbar(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "PID")?;
        let mid = c.id(1, "MID")?;
        let [a, i1, i2, j, nsm] = c.reals::<5>(2, "A, I1, I2, J, NSM")?;
        let (k1, k2) = (c.opt_real(16, "K1")?, c.opt_real(17, "K2")?);
        let i12 = c.real_or(18, "I12", 0.0)?;
        // Blank K1/K2: no shear flexibility; with I12 ≠ 0 NASTRAN ignores them.
        let k = match (k1, k2) {
            _ if i12 != 0.0 => None,
            (None, None) => None,
            (Some(k1), Some(k2)) if k1 > 0.0 && k2 > 0.0 => Some([k1, k2]),
            _ => {
                let hint = "give both K1 and K2 positive, or leave both blank";
                return Err(c.err(
                    ErrorKind::Unsupported,
                    format!("PBAR {id}: shear flexibility in one plane only is not supported"),
                    hint,
                ));
            }
        };
        self.bar_property(c, id, BarProperty { card: "PBAR", mid, a, i1, i2, i12, j, nsm, nsi: 0.0, k, loc: c.loc.clone() })
    }

    fn bar_property(&mut self, c: &RawCard, id: u32, p: BarProperty) -> R<()> {
        self.claim(Space::Property, id, c)?;
        self.bulk.bar_properties.insert(id, p);
        Ok(())
    }

    fn pbarl(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "PID")?;
        let mid = c.id(1, "MID")?;
        let kind = c.raw(3).to_string();
        let Some(n) = sections::dimension_count(&kind) else {
            let msg = format!("PBARL {id}: section type `{kind}` is not supported");
            return Err(c.err(ErrorKind::Unsupported, msg, format!("supported types: {}", sections::TYPES.join(", "))));
        };
        let mut dims = Vec::with_capacity(n);
        for k in 0..n {
            match c.opt_real(8 + k, "DIM")? {
                Some(d) if d > 0.0 => dims.push(d),
                _ => return Err(c.bad(8 + k, &format!("DIM{}", k + 1), "a positive dimension")),
            }
        }
        let nsm = c.real_or(8 + n, "NSM", 0.0)?;
        let s = sections::properties(&kind, &dims).map_err(|why| {
            c.err(ErrorKind::Value, format!("PBARL {id} {kind}: {why}"), "check the dimensions against the section's figure in the QRG")
        })?;
        let p =
            BarProperty { card: "PBARL", mid, a: s.a, i1: s.i1, i2: s.i2, i12: s.i12, j: s.j, nsm, nsi: 0.0, k: None, loc: c.loc.clone() };
        self.bar_property(c, id, p)
    }

    fn prod(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "PID")?;
        let mid = c.id(1, "MID")?;
        let (a, j, nsm) = (c.real_or(2, "A", 0.0)?, c.real_or(3, "J", 0.0)?, c.real_or(5, "NSM", 0.0)?);
        self.claim(Space::Property, id, c)?;
        self.bulk.rod_properties.insert(id, (RodSection { mid, a, j, nsm }, c.loc.clone()));
        Ok(())
    }

    fn rod(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "EID")?;
        let (g, property) = if c.name == "CROD" {
            ([c.id(2, "G1")?, c.id(3, "G2")?], RodProperty::Pid(c.opt_id(1, "PID")?.unwrap_or(id)))
        } else {
            let s =
                RodSection { mid: c.id(3, "MID")?, a: c.real_or(4, "A", 0.0)?, j: c.real_or(5, "J", 0.0)?, nsm: c.real_or(7, "NSM", 0.0)? };
            ([c.id(1, "G1")?, c.id(2, "G2")?], RodProperty::Inline(s))
        };
        self.claim(Space::Element, id, c)?;
        self.bulk.rods.insert(id, RodElement { g, property, loc: c.loc.clone() });
        Ok(())
    }

    fn elas(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "EID")?;
        let k = if c.name == "CELAS1" {
            Stiffness::Pid(c.opt_id(1, "PID")?.unwrap_or(id))
        } else {
            match c.opt_real(1, "K")? {
                Some(k) => Stiffness::Value(k),
                None => return Err(c.bad(1, "K", "a stiffness")),
            }
        };
        let a = (c.id(2, "G1")?, c.component(3, "C1")?);
        let b = match c.opt_id(4, "G2")? {
            Some(g) => Some((g, c.component(5, "C2")?)),
            None => None,
        };
        self.claim(Space::Element, id, c)?;
        self.bulk.springs.insert(id, Elas { k, a, b, loc: c.loc.clone() });
        Ok(())
    }

    fn pelas(&mut self, c: &RawCard) -> R<()> {
        // Two properties per card: fields 2–5 and 6–9.
        for o in [0, 4] {
            if o > 0 && c.raw(o).is_empty() {
                break;
            }
            let id = c.id(o, "PID")?;
            let k = c.real_or(o + 1, "K", 0.0)?;
            self.claim(Space::Property, id, c)?;
            self.bulk.spring_properties.insert(id, Pelas { k, loc: c.loc.clone() });
        }
        Ok(())
    }

    fn conm2(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "EID")?;
        let grid = c.id(1, "G")?;
        let cid = c.int_or(2, "CID", 0)?;
        if cid < -1 {
            return Err(c.bad(2, "CID", "a coordinate system id or −1"));
        }
        let mass = c.real_or(3, "M", 0.0)?;
        let x = c.reals::<3>(4, "X")?;
        let i = c.reals::<6>(8, "I")?;
        self.claim(Space::Element, id, c)?;
        self.bulk.masses.insert(id, Conm2 { grid, cid, mass, x, i, loc: c.loc.clone() });
        Ok(())
    }

    fn shell(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "EID")?;
        let pid = c.opt_id(1, "PID")?.unwrap_or(id);
        let n = if c.name == "CQUAD4" { 4 } else { 3 };
        let grids = (0..n).map(|k| c.id(2 + k, "G")).collect::<R<Vec<u32>>>()?;
        let zoffs = c.real_or(3 + n, "ZOFFS", 0.0)?;
        // Corner thicknesses T1–Tn (continuation fields 4–7, CTRIA3 4–6).
        let corner = (0..n).any(|k| !c.raw(10 + k + usize::from(n == 3)).is_empty());
        if zoffs != 0.0 || corner {
            let hint = "offsets (ZOFFS) and corner thicknesses are not supported: use the PSHELL thickness";
            return Err(c.err(ErrorKind::Unsupported, format!("{} {id}: offset or corner thicknesses", c.name), hint));
        }
        self.claim(Space::Element, id, c)?;
        self.bulk.shells.insert(id, ShellElement { pid, grids, loc: c.loc.clone() });
        Ok(())
    }

    fn pshell(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "PID")?;
        let mid = c.id(1, "MID1")?;
        let t = c.real_or(2, "T", 0.0)?;
        let mid2 = c.opt_id(3, "MID2")?;
        let bending = c.real_or(4, "12I/T**3", 1.0)?;
        let mid3 = c.opt_id(5, "MID3")?;
        let nsm = c.real_or(7, "NSM", 0.0)?;
        let mid4 = c.opt_id(10, "MID4")?;
        if mid2 != Some(mid) || bending != 1.0 || mid3.is_some_and(|m| m != mid) || mid4.is_some() {
            let hint = "only isotropic plates are supported: MID2 = MID1, 12I/T³ blank or 1.0, MID3 blank or MID1, MID4 blank";
            return Err(c.err(ErrorKind::Unsupported, format!("PSHELL {id}: this combination of materials is not supported"), hint));
        }
        self.claim(Space::Property, id, c)?;
        self.bulk.shell_properties.insert(id, Pshell { mid, t, nsm, loc: c.loc.clone() });
        Ok(())
    }

    fn mat1(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "MID")?;
        let (e, g, nu) = (c.opt_real(1, "E")?, c.opt_real(2, "G")?, c.opt_real(3, "NU")?);
        let rho = c.real_or(4, "RHO", 0.0)?;
        // The QRG's MAT1 remark: any two of E, G, ν give the third.
        let (e, g, nu) = match (e, g, nu) {
            (Some(e), Some(g), Some(nu)) => (e, g, nu),
            (Some(e), Some(g), None) => (e, g, e / (2.0 * g) - 1.0),
            (Some(e), None, Some(nu)) => (e, e / (2.0 * (1.0 + nu)), nu),
            (None, Some(g), Some(nu)) => (2.0 * (1.0 + nu) * g, g, nu),
            _ => {
                let hint = "give two of E, G and NU (the third follows from G = E/(2(1+ν)))";
                return Err(c.err(ErrorKind::Field, format!("MAT1 {id}: two of E, G and NU are needed"), hint));
            }
        };
        if !(e.is_finite() && g.is_finite() && nu.is_finite()) {
            return Err(c.err(ErrorKind::Value, format!("MAT1 {id}: E, G and NU are inconsistent"), "check E, G and NU"));
        }
        self.claim(Space::Material, id, c)?;
        self.bulk.materials.insert(id, Mat1 { e, g, nu, rho, loc: c.loc.clone() });
        Ok(())
    }

    fn rbe2(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "EID")?;
        let gn = c.id(1, "GN")?;
        let cm = c.dofs(2, "CM")?;
        let mut gm = Vec::new();
        for i in 3..c.fields.len() {
            match c.raw(i) {
                "" => {}
                s if is_real(s) && i + 1 == c.fields.len() => {} // ALPHA (thermal expansion)
                _ => gm.push(c.id(i, "GM")?),
            }
        }
        self.claim(Space::Element, id, c)?;
        self.bulk.rbe2.insert(id, Rbe2 { gn, cm, gm, loc: c.loc.clone() });
        Ok(())
    }

    fn rbe3(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "EID")?;
        let refgrid = c.id(2, "REFGRID")?;
        let refc = c.dofs(3, "REFC")?;
        let mut groups: Vec<(f64, Dofs, Vec<u32>)> = Vec::new();
        let mut i = 4;
        while i < c.fields.len() {
            let s = c.raw(i);
            if s.is_empty() {
                i += 1;
            } else if s == "UM" {
                return Err(c.err(
                    ErrorKind::Unsupported,
                    format!("RBE3 {id}: UM (dependent components) is not supported"),
                    "remove the UM fields",
                ));
            } else if s == "ALPHA" {
                break;
            } else if is_real(s) {
                let w = c.real_or(i, "WT", 0.0)?;
                groups.push((w, c.dofs(i + 1, "C")?, Vec::new()));
                i += 2;
            } else {
                let g = c.id(i, "G")?;
                match groups.last_mut() {
                    Some(last) => last.2.push(g),
                    None => return Err(c.bad(i, "WT1", "a real weight")),
                }
                i += 1;
            }
        }
        self.claim(Space::Element, id, c)?;
        self.bulk.rbe3.insert(id, Rbe3 { refgrid, refc, groups, loc: c.loc.clone() });
        Ok(())
    }

    fn spc(&mut self, c: &RawCard) -> R<()> {
        let sid = c.id(0, "SID")?;
        let mut entries = Vec::new();
        if c.name == "SPC1" {
            entries.push(SpcEntry { dofs: c.dofs(1, "C")?, grids: c.id_list(2, "G")?, loc: c.loc.clone() });
        } else {
            for o in [1, 4] {
                if o == 4 && c.raw(4).is_empty() {
                    break;
                }
                let g = c.id(o, "G")?;
                let dofs = c.dofs(o + 1, "C")?;
                if c.real_or(o + 2, "D", 0.0)? != 0.0 {
                    let hint = "enforced displacements are not supported: the value D must be 0 or blank";
                    return Err(c.err(ErrorKind::Unsupported, format!("SPC {sid}: enforced displacement at grid {g}"), hint));
                }
                entries.push(SpcEntry { dofs, grids: vec![IdItem::One(g)], loc: c.loc.clone() });
            }
        }
        self.bulk.spcs.entry(sid).or_default().extend(entries);
        Ok(())
    }

    fn set1(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "SID")?;
        let ids = c.id_list(1, "ID")?;
        self.claim(Space::Set, id, c)?;
        self.bulk.sets.insert(id, Set1 { ids, loc: c.loc.clone() });
        Ok(())
    }

    fn pbeam(&mut self, c: &RawCard) -> R<()> {
        let id = c.id(0, "PID")?;
        let mid = c.id(1, "MID")?;
        let end_a = c.reals::<6>(2, "A, I1, I2, I12, J, NSM")?;
        let lines = c.fields.len().div_ceil(8);
        let is_so = |l: usize| matches!(c.raw(8 * l), "YES" | "YESA" | "NO");
        let mut l = 1;
        if l < lines && !is_so(l) {
            l += 1; // stress recovery points of end A
        }
        while l < lines && is_so(l) {
            // A station (intermediate or end B): a tapered beam unless blank or equal to end A.
            for (k, &va) in end_a.iter().enumerate() {
                if c.opt_real(8 * l + 2 + k, "station value")?.is_some_and(|v| v != va) {
                    let hint = "tapered beams are not supported: give end A's values at every station (or leave them blank)";
                    return Err(c.err(ErrorKind::Unsupported, format!("PBEAM {id}: the section varies along the beam"), hint));
                }
            }
            l += if c.raw(8 * l) == "YES" { 2 } else { 1 };
        }
        let (mut k1, mut k2, mut nsi) = (1.0, 1.0, 0.0);
        if l < lines {
            k1 = c.real_or(8 * l, "K1", 1.0)?;
            k2 = c.real_or(8 * l + 1, "K2", 1.0)?;
            nsi = c.real_or(8 * l + 4, "NSI(A)", 0.0)?;
            l += 1;
        }
        if l < lines && c.reals::<8>(8 * l, "M, N")?.iter().any(|&v| v != 0.0) {
            let hint = "leave M1–M2 and N1–N2 blank";
            return Err(c.err(
                ErrorKind::Unsupported,
                format!("PBEAM {id}: centre-of-mass and neutral-axis offsets are not supported"),
                hint,
            ));
        }
        // K = 0: no shear flexibility in that plane (QRG PBEAM remark).
        let k = match (k1 > 0.0, k2 > 0.0) {
            (true, true) => Some([k1, k2]),
            (false, false) => None,
            _ => {
                let hint = "give K1 and K2 both positive or both 0";
                return Err(c.err(
                    ErrorKind::Unsupported,
                    format!("PBEAM {id}: shear flexibility in one plane only is not supported"),
                    hint,
                ));
            }
        };
        let [a, i1, i2, i12, j, nsm] = end_a;
        self.bar_property(c, id, BarProperty { card: "PBEAM", mid, a, i1, i2, i12, j, nsm, nsi, k, loc: c.loc.clone() })
    }
}
