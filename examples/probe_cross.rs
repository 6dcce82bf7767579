use shellprint::mesh::bvh::Bvh;
use shellprint::mesh::intersect::mesh_triangles_intersect;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let spec = shellprint::shell::presets::shell_preset(&a[1]).unwrap();
    let profile = shellprint::printer::load(&a[2]).unwrap();
    let (spec, _) =
        shellprint::prepare::fit_to_profile(spec, &profile, Default::default()).unwrap();
    let solid = shellprint::prepare::build(&spec).unwrap();
    let m = &solid.mesh;
    let par = m.attributes.params.as_ref().unwrap();
    let pairs = Bvh::build(m).overlapping_pairs(&|i, j| {
        mesh_triangles_intersect(
            &m.positions,
            m.triangles[i as usize],
            m.triangles[j as usize],
        )
    });
    let mut n = 0;
    for (i, j) in pairs {
        let (ti, tj) = (m.triangles[i as usize], m.triangles[j as usize]);
        let th = |t: [u32; 3]| t.iter().map(|&v| par[v as usize].theta).sum::<f64>() / 3.0;
        if (th(ti) - th(tj)).abs() < 3.0 {
            n += 1;
            if n <= 30 {
                let d = |t: [u32; 3]| {
                    t.map(|v| {
                        let p = par[v as usize];
                        format!("{:?} s={:.3} th={:.3}", p.sheet, p.s, p.theta)
                    })
                };
                println!("{:?}\n   {:?}", d(ti), d(tj));
            }
        }
    }
    println!("within-whorl pairs: {n}");
}
