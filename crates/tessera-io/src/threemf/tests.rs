//! Unit tests of the 3MF writer and reader.

use super::*;
use crate::colored::ColoredPart;
use tessera_mesh::Mesh;

/// A closed axis-aligned box from `lo` to `hi` (12 triangles, outward).
pub(crate) fn boxed(lo: [f64; 3], hi: [f64; 3]) -> Mesh {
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
            [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
            [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5],
        ],
    )
}

/// Every triangle as its three corner positions rounded to f32 (what a 3MF stores), in order.
pub(crate) fn corners(m: &Mesh) -> Vec<[[f32; 3]; 3]> {
    (0..m.triangles.len())
        .map(|t| m.corners(t).map(|p| p.map(|c| c as f32)))
        .collect()
}

fn parts() -> Vec<ColoredPart> {
    let c = [([200, 16, 46], "Red PLA", 1), ([242, 242, 242], "White PLA", 2), ([0, 51, 160], "Blue PLA", 3)];
    (0..4)
        .map(|i| {
            let (color, name, slot) = c[[0, 1, 0, 2][i]];
            ColoredPart {
                name: format!("slab_{i}"),
                mesh: boxed([0.0, 0.0, 7.5 * i as f64], [20.0, 20.0, 7.5 * (i + 1) as f64]),
                color,
                color_name: name.into(),
                slot,
            }
        })
        .collect()
}

#[test]
fn both_flavours_round_trip_parts_colours_and_extruders() {
    for flavor in [Flavor::Standard, Flavor::Prusa] {
        let ps = parts();
        let bytes = write_3mf_to_vec(&ps, flavor, "assembly").unwrap();
        let back = read_3mf_parts(&bytes).unwrap();
        assert_eq!(back.len(), ps.len(), "{flavor:?}");
        for (a, b) in ps.iter().zip(&back) {
            assert_eq!(b.name, a.name);
            assert_eq!(corners(&b.mesh), corners(&a.mesh), "{flavor:?} {}", a.name);
            assert_eq!(b.color, Some(a.color));
            assert_eq!(b.color_name.as_deref(), Some(a.color_name.as_str()));
            assert_eq!(b.extruder, Some(a.slot));
        }
    }
}
