use mbdc::fem::modal::{self, ModalSpec};
use mbdc::fem::{Mesh, SectionProps};
use std::time::Instant;
fn main() {
    let s = SectionProps { ea: 70e9 * 4e-4, ei_y: 70e9 * 2e-7, ei_z: 70e9 * 2e-7, gj: 1.0, ga: None, mass: 2700.0 * 4e-4, inertia: [0.0; 3] };
    let mesh = Mesh::straight(true, [0.0; 3], [10.0, 0.0, 0.0], 1000, s, [0.0, 0.0, 1.0]);
    let t = Instant::now();
    let (kt, mt) = mesh.assemble();
    println!("assemble {:?}", t.elapsed());
    let t = Instant::now();
    let map: Vec<Option<usize>> = (0..mesh.ndof()).map(|g| g.checked_sub(3)).collect();
    let k = mbdc::fem::restrict(&kt, &map, 3000);
    let m = mbdc::fem::restrict(&mt, &map, 3000);
    println!("restrict {:?}", t.elapsed());
    let t = Instant::now();
    let e = mbdc::fem::eigen::lowest(&k, &m, 6, 0.0, &[], 1e-10).unwrap();
    println!("eigen {:?} its {}", t.elapsed(), e.iterations);
    let t = Instant::now();
    let spec = ModalSpec { count: Some(6), cutoff: None, clamped: vec![0], interface: vec![] };
    let b = modal::reduce(&mesh, &spec).unwrap();
    println!("its {}", b.iterations);
    println!("total {:?}", t.elapsed());
}
#[allow(dead_code)]
fn unused() {}
