use tessera_mesh::demo;
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (n, dx, dy) = (args[0] as usize, args[1], args[2]);
    let mut a = demo::cube_grid(10.0, n);
    tessera_mesh::weld::weld(&mut a, None);
    let mut b = a.clone();
    b.translate([dx, dy, 0.0]);
    let mut m = a.clone();
    m.append(&b);
    tessera_mesh::weld::weld(&mut m, None);
    match tessera_union::union(&m, &Default::default()) {
        Ok((u, r)) => println!(
            "ok vol {} tris {} touching {}",
            u.volume(),
            u.triangles.len(),
            r.touching_edges
        ),
        Err(e) => println!("err {e}"),
    }
}
