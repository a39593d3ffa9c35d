//! Provenance: face tags and source faces carried through, caps labelled.

use tessera_cut::{cut, engine::CAP_TAG, CutOptions, CutSet, FaceOrigin, Side};
use tessera_mesh::demo;

#[test]
fn tags_and_sources_follow_faces() {
    let mut m = demo::sphere(10.0, 32);
    m.face_tags = Some((0..m.triangles.len() as u32).map(|t| t * 3).collect());
    let sets = vec![
        CutSet::parse("slabs", "z:3").unwrap(),
        CutSet::parse("plane", "y=1").unwrap(),
    ];
    let r = cut(&m, &sets, &CutOptions::default()).unwrap();
    for p in &r.pieces {
        let tags = p.mesh.face_tags.as_ref().unwrap();
        for (f, &tag) in tags.iter().enumerate() {
            match p.origin(f) {
                FaceOrigin::Surface { source_face } => {
                    assert_eq!(tag, source_face * 3);
                    // the face lies in its source triangle's plane
                    let n = m.triangle_normal(source_face as usize);
                    let c = m.corners(source_face as usize)[0];
                    for &v in &p.mesh.triangles[f] {
                        let q = p.mesh.positions[v as usize];
                        let d = (0..3).map(|k| (q[k] - c[k]) * n[k]).sum::<f64>();
                        assert!(d.abs() < 1e-9, "{d}");
                    }
                }
                FaceOrigin::Cap { set, plane, side } => {
                    assert_eq!(tag, CAP_TAG);
                    assert!(set < 2);
                    if set == 0 {
                        assert!(plane < 2);
                        let expect = if side == Side::Negative {
                            plane
                        } else {
                            plane + 1
                        };
                        assert_eq!(p.cell[0], expect);
                    } else {
                        assert_eq!(plane, 0);
                        assert_eq!(p.cell[1], if side == Side::Negative { 0 } else { 1 });
                    }
                }
                FaceOrigin::Connector { .. } => panic!("a cut alone makes no connector faces"),
            }
        }
    }
}
