use boolmesh::prelude::*;
use shellprint::mesh::io::read::load_mesh;
fn to_mesh(u: &Manifold) -> shellprint::mesh::Mesh {
    let pos: Vec<glam::DVec3> =
        u.ps.iter()
            .map(|p| glam::DVec3::new(p.x, p.y, p.z))
            .collect();
    let tri: Vec<[u32; 3]> =
        u.hs.chunks_exact(3)
            .map(|h| [h[0].tail as u32, h[1].tail as u32, h[2].tail as u32])
            .collect();
    shellprint::mesh::Mesh::new(pos, tri)
}
fn comps(m: &shellprint::mesh::Mesh) -> Vec<(usize, f64, [f64; 3])> {
    let n = m.positions.len();
    let mut p: Vec<usize> = (0..n).collect();
    fn f(p: &mut Vec<usize>, mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for t in &m.triangles {
        let a = f(&mut p, t[0] as usize);
        for &v in &t[1..] {
            let b = f(&mut p, v as usize);
            p[b] = a;
        }
    }
    let mut map = std::collections::HashMap::new();
    for t in &m.triangles {
        let r = f(&mut p, t[0] as usize);
        let e = map.entry(r).or_insert((0usize, 0.0f64, [0.0; 3]));
        let [a, b, c] = t.map(|v| m.positions[v as usize]);
        e.0 += 1;
        e.1 += a.dot(b.cross(c)) / 6.0;
        e.2 = a.to_array();
    }
    let mut v: Vec<_> = map.into_values().collect();
    v.sort_by_key(|x| std::cmp::Reverse(x.0));
    v
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut level: Vec<(String, Manifold)> = args[1..]
        .iter()
        .map(|p| {
            let m = load_mesh(std::path::Path::new(p)).unwrap();
            let pos: Vec<f64> = m.positions.iter().flat_map(|q| q.to_array()).collect();
            let idx: Vec<usize> = m
                .triangles
                .iter()
                .flat_map(|t| t.map(|v| v as usize))
                .collect();
            (p[6..8].to_string(), Manifold::new(&pos, &idx).unwrap())
        })
        .collect();
    while level.len() > 1 {
        let mut next = vec![];
        let mut it = level.into_iter();
        while let Some(a) = it.next() {
            match it.next() {
                None => next.push(a),
                Some(b) => {
                    let u = compute_boolean(&a.1, &b.1, OpType::Add).unwrap();
                    let m = to_mesh(&u);
                    let t = m.topology();
                    let (va, vb) = (to_mesh(&a.1).signed_volume(), to_mesh(&b.1).signed_volume());
                    println!(
                        "{}+{}: va {va:.2} vb {vb:.2} u {:.2} comps {} closed {}",
                        a.0,
                        b.0,
                        m.signed_volume(),
                        t.components,
                        t.is_closed_oriented()
                    );
                    if t.components > 1 {
                        for c in comps(&m) {
                            println!("   comp {} tris vol {:.5} at {:?}", c.0, c.1, c.2);
                        }
                    }
                    next.push((format!("({}+{})", a.0, b.0), u));
                }
            }
        }
        level = next;
    }
    let m = to_mesh(&level[0].1);
    shellprint::mesh::io::stl::write_stl(&m, std::path::Path::new("/tmp/union.stl")).unwrap();
}
