//! Plates are plates: with `--layout plates` and a 3MF output, pieces on different plates sit
//! apart in the file (never superimposed), each plate's pieces inside its bed, for both 3MF
//! flavours; the preview shows the plates side by side.

use super::common::*;
use serde_json::Value;

#[test]
fn plates_in_a_3mf_are_arranged_apart() {
    for slicer in ["prusa", "bambu"] {
        let dir = tempdir(&format!("plates-{slicer}"));
        let out = dir.join("pl.3mf");
        let o = tessera(&[
            "cut",
            "demo:vase",
            "--slabs",
            "z:4",
            "--palette",
            "bauhaus",
            "--layout",
            "plates",
            "--bed",
            "120,120,120",
            "--slicer",
            slicer,
            "--quiet",
            "-o",
            &out.display().to_string(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("pl.summary.json")).unwrap())
                .unwrap();
        let plate_of: Vec<u64> = s["pieces"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["plate"].as_u64().unwrap())
            .collect();
        let plates = s["layout"]["plates"].as_array().unwrap().len();
        assert!(
            plates > 1,
            "{slicer}: expected several plates: {plate_of:?}"
        );
        let parts = tessera_io::threemf::read_3mf_parts(&std::fs::read(&out).unwrap()).unwrap();
        assert_eq!(parts.len(), plate_of.len(), "{slicer}");
        let boxes: Vec<_> = parts.iter().map(|p| p.mesh.bbox()).collect();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                let (a, b) = (&boxes[i], &boxes[j]);
                let apart = (0..2).any(|k| a.max[k] <= b.min[k] || b.max[k] <= a.min[k]);
                assert!(
                    apart,
                    "{slicer}: pieces {} and {} overlap in the file",
                    i + 1,
                    j + 1
                );
            }
            let extent = [
                boxes[i].max[0] - boxes[i].min[0],
                boxes[i].max[1] - boxes[i].min[1],
            ];
            assert!(
                extent[0] <= 120.0 && extent[1] <= 120.0,
                "{slicer}: {extent:?}"
            );
            assert!(
                boxes[i].min[2].abs() < 1e-3,
                "{slicer}: piece {} not on the bed",
                i + 1
            );
        }
        assert!(dir.join("pl.preview.png").is_file());
    }
}
