//! Seeded scene generators shared by the tests, the bench and the gallery example.
#![allow(dead_code)]

use tessera_mesh::Mesh;

/// An axis-aligned box from `min` with edge lengths `size`, outward counter-clockwise.
pub fn cuboid(min: [f64; 3], size: [f64; 3]) -> Mesh {
    let mut p = Vec::with_capacity(8);
    for i in 0..8 {
        p.push([
            min[0] + if i & 1 != 0 { size[0] } else { 0.0 },
            min[1] + if i & 2 != 0 { size[1] } else { 0.0 },
            min[2] + if i & 4 != 0 { size[2] } else { 0.0 },
        ]);
    }
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let mut t = Vec::new();
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    Mesh::new(p, t)
}

/// A closed UV sphere: `segments` around, `rings` from pole to pole; 2·segments·(rings − 1)
/// triangles.
pub fn uv_sphere(center: [f64; 3], radius: f64, segments: u32, rings: u32) -> Mesh {
    sphere_band(center, radius, segments, rings, 0, rings)
}

/// The closed piece of a UV sphere between latitude rings `i0 < i1` (0 = north pole,
/// `rings` = south pole), with flat caps where it is cut.
pub fn sphere_band(
    center: [f64; 3],
    radius: f64,
    segments: u32,
    rings: u32,
    i0: u32,
    i1: u32,
) -> Mesh {
    use std::f64::consts::PI;
    let mut p: Vec<[f64; 3]> = Vec::new();
    let mut t: Vec<[u32; 3]> = Vec::new();
    // Ring vertices (poles are single vertices).
    let mut ring_start = Vec::new();
    for i in i0..=i1 {
        let theta = PI * f64::from(i) / f64::from(rings);
        let (st, ct) = theta.sin_cos();
        ring_start.push(p.len() as u32);
        if i == 0 || i == rings {
            p.push([center[0], center[1], center[2] + radius * ct]);
            continue;
        }
        for j in 0..segments {
            let phi = 2.0 * PI * f64::from(j) / f64::from(segments);
            let (sp, cp) = phi.sin_cos();
            p.push([
                center[0] + radius * st * cp,
                center[1] + radius * st * sp,
                center[2] + radius * ct,
            ]);
        }
    }
    let idx = |ri: usize, j: u32, p: &Vec<[f64; 3]>, rs: &Vec<u32>| -> u32 {
        let start = rs[ri];
        let end = if ri + 1 < rs.len() {
            rs[ri + 1]
        } else {
            p.len() as u32
        };
        if end - start == 1 {
            start
        } else {
            start + j % segments
        }
    };
    for ri in 0..(i1 - i0) as usize {
        for j in 0..segments {
            let a = idx(ri, j, &p, &ring_start);
            let b = idx(ri, j + 1, &p, &ring_start);
            let c = idx(ri + 1, j, &p, &ring_start);
            let d = idx(ri + 1, j + 1, &p, &ring_start);
            // Outward: going down (c below a) then around (+phi).
            if a != b {
                t.push([a, c, b]);
            }
            if c != d {
                t.push([b, c, d]);
            }
        }
    }
    // Caps on cut rings.
    let mut cap = |ri: usize, z_index: u32, top: bool, p: &mut Vec<[f64; 3]>| {
        let theta = PI * f64::from(z_index) / f64::from(rings);
        let c = p.len() as u32;
        p.push([center[0], center[1], center[2] + radius * theta.cos()]);
        for j in 0..segments {
            let a = ring_start[ri] + j;
            let b = ring_start[ri] + (j + 1) % segments;
            if top {
                t.push([c, a, b]);
            } else {
                t.push([c, b, a]);
            }
        }
    };
    if i0 > 0 {
        cap(0, i0, true, &mut p);
    }
    if i1 < rings {
        cap((i1 - i0) as usize, i1, false, &mut p);
    }
    Mesh::new(p, t)
}

/// A small palette of print colours.
pub const PALETTE: [[u8; 3]; 6] = [
    [231, 76, 60],
    [241, 196, 15],
    [46, 204, 113],
    [52, 152, 219],
    [155, 89, 182],
    [230, 126, 34],
];
