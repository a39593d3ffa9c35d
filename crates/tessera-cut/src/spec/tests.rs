//! Tests of parsing and resolving cutting sets.

use super::*;
use crate::surface::unit;

#[test]
fn parse_forms() {
    assert_eq!(
        CutSet::parse("plane", "z=12.5").unwrap(),
        CutSet::Plane(Plane {
            normal: [0.0, 0.0, 1.0],
            offset: 12.5
        })
    );
    let CutSet::Plane(p) = CutSet::parse("plane", "0,0,10:0,0.3,1").unwrap() else {
        panic!()
    };
    assert_eq!(p.normal, [0.0, 0.3, 1.0]);
    assert_eq!(p.offset, 10.0);
    let CutSet::Plane(p) = CutSet::parse("plane", "0,0,10:0,0,-2").unwrap() else {
        panic!()
    };
    assert_eq!((p.normal, p.offset), ([0.0, 0.0, -1.0], -10.0));
    assert_eq!(
        CutSet::parse("spacing", "z:5@2.5").unwrap(),
        CutSet::Parallel {
            direction: [0.0, 0.0, 1.0],
            offsets: Offsets::Spacing {
                step: 5.0,
                offset: 2.5
            }
        }
    );
    assert!(matches!(
        CutSet::parse("slabs", "0,1,1:5").unwrap(),
        CutSet::Parallel {
            offsets: Offsets::Count(5),
            ..
        }
    ));
    assert_eq!(
        CutSet::parse("radial", "z:8@15").unwrap(),
        CutSet::Radial {
            point: None,
            axis: [0.0, 0.0, 1.0],
            count: 8,
            start_deg: 15.0
        }
    );
    assert!(matches!(
        CutSet::parse("radial", "1,2,3:x:4").unwrap(),
        CutSet::Radial {
            point: Some([1.0, 2.0, 3.0]),
            count: 4,
            ..
        }
    ));
    assert_eq!(
        CutSet::parse("grid", "x:3,y:2").unwrap(),
        CutSet::Grid(vec![([1.0, 0.0, 0.0], 3), ([0.0, 1.0, 0.0], 2)])
    );
    assert_eq!(
        CutSet::parse("fit-bed", "180,180,180").unwrap(),
        CutSet::FitBed { size: [180.0; 3] }
    );
    assert!(matches!(
        CutSet::parse("offsets", "z:1,2,3").unwrap(),
        CutSet::Parallel {
            offsets: Offsets::Explicit(_),
            ..
        }
    ));
}

#[test]
fn parse_errors_name_text_and_forms() {
    for (k, t) in [
        ("plane", "q=3"),
        ("plane", "z=abc"),
        ("plane", "1,2:0,0,1"),
        ("plane", "0,0,0:0,0,0"),
        ("slabs", "z7"),
        ("slabs", "z:0"),
        ("slabs", "w:3"),
        ("spacing", "z:-1"),
        ("radial", "z:1"),
        ("grid", "x:3,x:2"),
        ("fit-bed", "180,180"),
        ("bogus", "z:1"),
    ] {
        let e = CutSet::parse(k, t).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(t), "{msg}");
    }
    let msg = CutSet::parse("slabs", "w:3").unwrap_err().to_string();
    assert!(msg.contains("axis letter"), "{msg}");
}

#[test]
fn resolve_counts_and_spacing() {
    let m = tessera_mesh::demo::cube(10.0);
    let s = CutSet::parse("slabs", "z:4").unwrap();
    let r = s.resolve(&m, 0).unwrap();
    let ResolvedFamily::Parallel(f) = &r[0] else {
        panic!()
    };
    let offs: Vec<f64> = f.planes().iter().map(|p| p.offset).collect();
    assert_eq!(offs, vec![2.5, 5.0, 7.5]);
    let s = CutSet::parse("spacing", "z:3@1").unwrap();
    let ResolvedFamily::Parallel(f) = &s.resolve(&m, 0).unwrap()[0] else {
        panic!()
    };
    let offs: Vec<f64> = f.planes().iter().map(|p| p.offset).collect();
    assert_eq!(offs, vec![1.0, 4.0, 7.0]);
    let s = CutSet::parse("fit-bed", "6,10,4").unwrap();
    let r = s.resolve(&m, 0).unwrap();
    let lens: Vec<usize> = r
        .iter()
        .map(|f| match f {
            ResolvedFamily::Parallel(f) => f.planes().len(),
            ResolvedFamily::Radial(_) | ResolvedFamily::Curved(_) | ResolvedFamily::Voronoi(_) => {
                99
            }
        })
        .collect();
    assert_eq!(lens, vec![1, 0, 2]);
    assert!(CutSet::parse("spacing", "z:1e-9")
        .unwrap()
        .resolve(&m, 0)
        .is_err());
}

#[test]
fn curved_radii() {
    let m = tessera_mesh::demo::cube(10.0);
    let s = CutSet::parse("shells", "cylinder:z:4").unwrap();
    let ResolvedFamily::Curved(CurvedFamily::Cylinders(c)) = &s.resolve(&m, 0).unwrap()[0] else {
        panic!()
    };
    // r_max = 5√2 (the vertical edges), radii r_max·i/5
    let rs: Vec<f64> = c.iter().map(|c| c.radius).collect();
    let rmax = 50f64.sqrt();
    assert_eq!(rs.len(), 4);
    for (i, r) in rs.iter().enumerate() {
        assert!((r - rmax * (i + 1) as f64 / 5.0).abs() < 1e-12);
    }
    let s = CutSet::parse("sphere", "step=2@1").unwrap();
    let ResolvedFamily::Curved(CurvedFamily::Spheres(sp)) = &s.resolve(&m, 0).unwrap()[0] else {
        panic!()
    };
    let rs: Vec<f64> = sp.iter().map(|s| s.radius).collect();
    assert_eq!(rs, vec![1.0, 3.0, 5.0, 7.0]);
    assert_eq!(sp[0].center, [0.0, 0.0, 5.0]);
    let s = CutSet::parse("cylinder", "1,2,3:0,1,1:r=4").unwrap();
    assert_eq!(
        s,
        CutSet::Cylinder {
            point: Some([1.0, 2.0, 3.0]),
            axis: unit([0.0, 1.0, 1.0]).unwrap(),
            radii: Radii::Explicit(vec![4.0])
        }
    );
}

#[test]
fn radial_planes() {
    let m = tessera_mesh::demo::cube(10.0);
    let s = CutSet::parse("radial", "z:4").unwrap();
    let ResolvedFamily::Radial(f) = &s.resolve(&m, 0).unwrap()[0] else {
        panic!()
    };
    let p0 = f.plane(0);
    // plane at angle 0 contains the x axis direction, normal +y
    assert!((p0.normal[1] - 1.0).abs() < 1e-15);
    let p1 = f.plane(1);
    assert!((p1.normal[0] + 1.0).abs() < 1e-15);
}
