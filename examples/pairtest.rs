use boolmesh::prelude::*;
use shellprint::mesh::io::read::load_mesh;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let load = |p: &str| {
        let m = load_mesh(std::path::Path::new(p)).unwrap();
        let pos: Vec<f64> = m.positions.iter().flat_map(|q| q.to_array()).collect();
        let idx: Vec<usize> = m
            .triangles
            .iter()
            .flat_map(|t| t.map(|v| v as usize))
            .collect();
        (Manifold::new(&pos, &idx).unwrap(), m.signed_volume())
    };
    let (a, va) = load(&args[1]);
    let (b, vb) = load(&args[2]);
    let u = compute_boolean(&a, &b, OpType::Add).unwrap();
    let pos: Vec<glam::DVec3> =
        u.ps.iter()
            .map(|p| glam::DVec3::new(p.x, p.y, p.z))
            .collect();
    let tri: Vec<[u32; 3]> =
        u.hs.chunks_exact(3)
            .map(|h| [h[0].tail as u32, h[1].tail as u32, h[2].tail as u32])
            .collect();
    let m = shellprint::mesh::Mesh::new(pos, tri);
    let t = m.topology();
    println!(
        "va {va:.3} vb {vb:.3} sum {:.3} union {:.3} tris {} closed {:?} {:?}",
        va + vb,
        m.signed_volume(),
        m.triangles.len(),
        t.is_closed_oriented(),
        t
    );
}
