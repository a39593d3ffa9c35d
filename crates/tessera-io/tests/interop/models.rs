//! Closed test meshes and the multi-part coloured models the interop tests write.

use tessera_io::colored::ColoredPart;
use tessera_mesh::Mesh;

/// Folder for test outputs (inside the target directory), created on demand.
pub fn out_dir(sub: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("interop")
        .join(sub);
    std::fs::create_dir_all(&d).expect("create the test output folder");
    d
}

/// `shared/corpus/3mf/...`.
pub fn corpus(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/corpus/3mf"
    ))
    .join(rel)
}

/// `shared/tools/...`.
pub fn tool(name: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/tools"
    ))
    .join(name)
}

/// A closed axis-aligned box from `lo` to `hi` (8 vertices, 12 outward triangles).
pub fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
    let p = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    Mesh::new(
        (0..8).map(p).collect(),
        vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ],
    )
}

/// A closed UV sphere: `seg` meridians, `rings` latitude bands (2·seg·(rings−1) triangles).
pub fn sphere(center: [f64; 3], r: f64, seg: u32, rings: u32) -> Mesh {
    let mut pos = vec![[center[0], center[1], center[2] + r]];
    for i in 1..rings {
        let th = std::f64::consts::PI * f64::from(i) / f64::from(rings);
        for j in 0..seg {
            let ph = 2.0 * std::f64::consts::PI * f64::from(j) / f64::from(seg);
            pos.push([
                center[0] + r * th.sin() * ph.cos(),
                center[1] + r * th.sin() * ph.sin(),
                center[2] + r * th.cos(),
            ]);
        }
    }
    pos.push([center[0], center[1], center[2] - r]);
    let south = pos.len() as u32 - 1;
    let ring = |i: u32, j: u32| 1 + (i - 1) * seg + (j % seg);
    let mut tri = Vec::new();
    for j in 0..seg {
        tri.push([0, ring(1, j), ring(1, j + 1)]);
        for i in 1..rings - 1 {
            let (a, b) = (ring(i, j), ring(i, j + 1));
            let (c, d) = (ring(i + 1, j), ring(i + 1, j + 1));
            tri.push([a, c, d]);
            tri.push([a, d, b]);
        }
        tri.push([south, ring(rings - 1, j + 1), ring(rings - 1, j)]);
    }
    Mesh::new(pos, tri)
}

fn part(name: &str, mesh: Mesh, color: [u8; 3], color_name: &str, slot: u32) -> ColoredPart {
    ColoredPart {
        name: name.into(),
        mesh,
        color,
        color_name: color_name.into(),
        slot,
    }
}

pub const RED: ([u8; 3], &str) = ([200, 16, 46], "Red PLA");
pub const WHITE: ([u8; 3], &str) = ([242, 242, 242], "White PLA");
pub const BLUE: ([u8; 3], &str) = ([0, 51, 160], "Blue PLA");

/// Three parts in three colours, stacked and touching: box, sphere, box. Deliberately off
/// the origin with negative coordinates, so the writer has to place it.
pub fn three_parts() -> Vec<ColoredPart> {
    let off = [-60.0, -5.5, -12.25];
    let mut a = cuboid([-10.0, -10.0, 0.0], [10.0, 10.0, 10.0]);
    let mut b = sphere([0.0, 0.0, 18.0], 8.0, 24, 12);
    let mut c = cuboid([-7.0, -7.0, 26.0], [7.0, 7.0, 36.0]);
    for m in [&mut a, &mut b, &mut c] {
        m.translate(off);
    }
    vec![
        part("base", a, RED.0, RED.1, 1),
        part("ball", b, WHITE.0, WHITE.1, 2),
        part("cap", c, BLUE.0, BLUE.1, 3),
    ]
}

/// Lead's demo models as parts: a torus (genus 1) around a sphere, a grid cube on top.
pub fn demo_parts() -> Vec<ColoredPart> {
    use tessera_mesh::demo;
    let torus = demo::torus(20.0, 6.0, 48);
    let mut ball = demo::sphere(8.0, 32);
    ball.translate([0.0, 0.0, -2.0]);
    let mut cube = demo::cube_grid(10.0, 3);
    let c = cube.bbox().center();
    cube.translate([-c[0], -c[1], 14.0]);
    vec![
        part("ring", torus, RED.0, RED.1, 1),
        part("core", ball, WHITE.0, WHITE.1, 2),
        part("block", cube, BLUE.0, BLUE.1, 3),
    ]
}

/// Four slabs with colours red, white, red, blue (slots 1, 2, 1, 3), in the positive octant.
pub fn four_slabs() -> Vec<ColoredPart> {
    let cols = [(RED, 1), (WHITE, 2), (RED, 1), (BLUE, 3)];
    cols.iter()
        .enumerate()
        .map(|(i, &((rgb, name), slot))| {
            let z = 7.5 * i as f64;
            part(
                &format!("slab_{i}"),
                cuboid([100.0, 100.0, z], [120.0, 120.0, z + 7.5]),
                rgb,
                name,
                slot,
            )
        })
        .collect()
}

/// The translation the 3MF writer is documented to put on the build item.
pub fn expected_placement(parts: &[ColoredPart]) -> [f64; 3] {
    let mut min = [f64::INFINITY; 3];
    for p in parts {
        for q in &p.mesh.positions {
            for k in 0..3 {
                min[k] = min[k].min(f64::from(q[k] as f32));
            }
        }
    }
    [(-min[0]).max(0.0), (-min[1]).max(0.0), -min[2]]
}

/// Every triangle as its three corners rounded to f32, in order.
pub fn corners(m: &Mesh) -> Vec<[[f32; 3]; 3]> {
    (0..m.triangles.len())
        .map(|t| m.corners(t).map(|p| p.map(|c| c as f32)))
        .collect()
}
