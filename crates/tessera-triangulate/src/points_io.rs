//! Reading point sets from text, seeded random point sets, and JSON output.
//!
//! Text format: one point per line, `x y` or `x,y` (commas and/or whitespace separate the two
//! numbers), `#` starts a comment, blank lines are ignored. Errors name the 1-based line.
//! Random points: a deterministic SplitMix64 stream, uniform in `[0, w) x [0, h)`.
//! Complexity: linear in the input size.

use crate::delaunay::Triangulation;
use crate::error::{Result, TriangulateError};
use crate::voronoi::Voronoi;

/// Parses a points text (see the module documentation for the format).
///
/// ```
/// let p = tessera_triangulate::points_io::parse_points("# demo\n0 0\n1,0\n 0.5 , 2 # apex\n").unwrap();
/// assert_eq!(p, vec![[0.0, 0.0], [1.0, 0.0], [0.5, 2.0]]);
/// ```
pub fn parse_points(text: &str) -> Result<Vec<[f64; 2]>> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        if fields.len() != 2 {
            return Err(TriangulateError::Parse {
                line: i + 1,
                message: format!("expected two numbers `x y`, found {} fields", fields.len()),
            });
        }
        let mut xy = [0.0; 2];
        for (k, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| TriangulateError::Parse {
                line: i + 1,
                message: format!("`{f}` is not a number"),
            })?;
            if !v.is_finite() {
                return Err(TriangulateError::Parse {
                    line: i + 1,
                    message: format!("`{f}` is not a finite number"),
                });
            }
            xy[k] = v;
        }
        out.push(xy);
    }
    Ok(out)
}

/// Named limit of `tessera delaunay --random N` / `voronoi --random N`: ten million points
/// (about 1.5 GB while triangulating). Beyond it the command would exhaust memory.
pub const MAX_RANDOM_POINTS: usize = 10_000_000;

/// `n` deterministic pseudo-random points, uniform in `[0, w) x [0, h)`.
pub fn random_points(n: usize, seed: u64, w: f64, h: f64) -> Vec<[f64; 2]> {
    let mut s = seed;
    let mut next = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n).map(|_| [next() * w, next() * h]).collect()
}

/// JSON of a triangulation: `points`, `triangles` (CCW), `neighbors` (`null` on the hull,
/// neighbour k opposite vertex k), `vertex_triangles` (per point), `merged`, and `steps`
/// when recorded.
pub fn delaunay_json(t: &Triangulation) -> String {
    let nb: Vec<[Option<u32>; 3]> = t
        .neighbors
        .iter()
        .map(|n| n.map(|x| (x != u32::MAX).then_some(x)))
        .collect();
    let vt: Vec<&[u32]> = (0..t.points.len() as u32)
        .map(|i| t.triangles_around(i))
        .collect();
    let v = serde_json::json!({
        "points": t.points,
        "triangles": t.triangles,
        "neighbors": nb,
        "neighbor_convention": "neighbors[t][k] is across the edge opposite triangles[t][k]; null on the hull",
        "vertex_triangles": vt,
        "merged": t.merged,
        "steps": t.steps,
    });
    serde_json::to_string_pretty(&v).unwrap_or_default()
}

/// JSON of a Voronoi diagram: `sites`, `vertices`, `edges`, `cells`, `clip`, `merged`.
pub fn voronoi_json(v: &Voronoi) -> String {
    serde_json::to_string_pretty(v).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_errors_name_the_line() {
        assert_eq!(
            parse_points("0 0\n1 x\n"),
            Err(TriangulateError::Parse {
                line: 2,
                message: "`x` is not a number".into()
            })
        );
        assert!(matches!(
            parse_points("0 0 0\n"),
            Err(TriangulateError::Parse { line: 1, .. })
        ));
        assert!(matches!(
            parse_points("\n\n1 nan\n"),
            Err(TriangulateError::Parse { line: 3, .. })
        ));
        assert_eq!(
            parse_points("1e3\t-2.5\n\n# x\n").unwrap(),
            vec![[1000.0, -2.5]]
        );
    }

    #[test]
    fn random_is_deterministic_and_in_box() {
        let a = random_points(100, 7, 10.0, 5.0);
        assert_eq!(a, random_points(100, 7, 10.0, 5.0));
        assert_ne!(a, random_points(100, 8, 10.0, 5.0));
        assert!(a
            .iter()
            .all(|p| (0.0..10.0).contains(&p[0]) && (0.0..5.0).contains(&p[1])));
    }

    #[test]
    fn json_roundtrip_fields() {
        let t = crate::delaunay(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]).unwrap();
        let j: serde_json::Value = serde_json::from_str(&delaunay_json(&t)).unwrap();
        assert_eq!(j["triangles"].as_array().map(|a| a.len()), Some(2));
        let nulls = j["neighbors"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|n| n.as_array().unwrap().clone())
            .filter(|x| x.is_null())
            .count();
        assert_eq!(nulls, 4);
    }
}
