//! Label placement for the assembly sheet: labels only for pieces that can be seen, boxes
//! that never overlap, leader lines where a label had to move.
//!
//! Each labelled object is anchored at the centre of its *visible* samples (an object with no
//! visible sample gets no label). Labels are placed largest visible area first: at the anchor
//! when that box is free, else at the first free spot on rings around the anchor (8 rings of
//! 16 directions, one box size apart, inside the image), with a leader line back to the
//! anchor. A label that finds no free spot is dropped rather than drawn over another. Work is
//! O(L² · 128) for L labels; deterministic.

use crate::font;
use crate::image::Image;

/// Where one label went.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedLabel {
    /// Index of the object in the scene.
    pub object: usize,
    /// The text.
    pub text: String,
    /// The anchor (centre of the object's visible pixels), in output pixels.
    pub anchor: [f64; 2],
    /// The label box's centre, in output pixels.
    pub at: [f64; 2],
    /// Half width and half height of the label box, in output pixels.
    pub half: [f64; 2],
    /// A leader line joins the box to the anchor (the label was moved off its piece).
    pub leader: bool,
}

impl PlacedLabel {
    /// Whether two label boxes overlap (touching counts as overlapping within `pad` pixels).
    pub fn overlaps(&self, o: &PlacedLabel, pad: f64) -> bool {
        (self.at[0] - o.at[0]).abs() < self.half[0] + o.half[0] + pad
            && (self.at[1] - o.at[1]).abs() < self.half[1] + o.half[1] + pad
    }
}

/// A label to place: object index, text, anchor (output pixels) and visible area (samples).
#[derive(Clone, Debug)]
pub struct LabelRequest {
    /// Index of the object in the scene.
    pub object: usize,
    /// The text.
    pub text: String,
    /// Centre of the object's visible pixels.
    pub anchor: [f64; 2],
    /// How many samples of the object are visible (larger ones are placed first).
    pub visible: u64,
}

/// Half extents of the box [`font::draw_label`] draws for `text` in a `width × height` image
/// (plus its 2-pixel border).
pub fn label_half_size(text: &str, width: u32, height: u32) -> [f64; 2] {
    let s = font::label_scale(width, height);
    let (tw, th) = font::text_size(text.trim(), s);
    let half_h = f64::from(th) / 2.0 + f64::from(3 * s);
    let half_w = (f64::from(tw) / 2.0 + f64::from(4 * s)).max(half_h);
    [half_w + 2.0, half_h + 2.0]
}

/// Places the labels (see the module docs).
pub fn place(mut requests: Vec<LabelRequest>, width: u32, height: u32) -> Vec<PlacedLabel> {
    requests.sort_by(|a, b| b.visible.cmp(&a.visible).then(a.object.cmp(&b.object)));
    let (w, h) = (f64::from(width), f64::from(height));
    let pad = 2.0;
    let mut placed: Vec<PlacedLabel> = Vec::with_capacity(requests.len());
    for r in requests {
        let half = label_half_size(&r.text, width, height);
        let inside = |c: [f64; 2]| {
            c[0] - half[0] >= 0.0
                && c[0] + half[0] <= w
                && c[1] - half[1] >= 0.0
                && c[1] + half[1] <= h
        };
        let mut cand = PlacedLabel {
            object: r.object,
            text: r.text.clone(),
            anchor: r.anchor,
            at: r.anchor,
            half,
            leader: false,
        };
        let free = |c: &PlacedLabel| placed.iter().all(|p| !p.overlaps(c, pad));
        if free(&cand) {
            placed.push(cand);
            continue;
        }
        let step = 2.0 * half[0].max(half[1]) + pad;
        let mut found = None;
        'rings: for ring in 1..=8 {
            for k in 0..16 {
                let a = std::f64::consts::TAU * f64::from(k) / 16.0 + 0.2 * f64::from(ring);
                let c = [
                    r.anchor[0] + f64::from(ring) * step * a.cos(),
                    r.anchor[1] + f64::from(ring) * step * a.sin(),
                ];
                cand.at = c;
                if inside(c) && free(&cand) {
                    found = Some(c);
                    break 'rings;
                }
            }
        }
        if let Some(c) = found {
            cand.at = c;
            cand.leader = true;
            placed.push(cand);
        }
    }
    placed
}

/// Draws the placed labels: leader lines (with a dot on the anchor) first, then the boxes.
pub fn draw(img: &mut Image, labels: &[PlacedLabel]) {
    for l in labels.iter().filter(|l| l.leader) {
        let s = f64::from(font::label_scale(img.width, img.height));
        draw_line(img, l.anchor, l.at, (0.5 * s).max(1.0), [40, 40, 46]);
        draw_dot(img, l.anchor, 1.2 * s, [40, 40, 46]);
    }
    for l in labels {
        font::draw_label(img, &l.text, l.at[0], l.at[1]);
    }
}

/// A line of half-width `r` from `a` to `b` (distance-field, anti-aliased).
fn draw_line(img: &mut Image, a: [f64; 2], b: [f64; 2], r: f64, color: [u8; 3]) {
    let (x0, x1) = (a[0].min(b[0]) - r - 1.0, a[0].max(b[0]) + r + 1.0);
    let (y0, y1) = (a[1].min(b[1]) - r - 1.0, a[1].max(b[1]) + r + 1.0);
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = (d[0] * d[0] + d[1] * d[1]).max(1e-12);
    for y in y0.floor() as i64..=y1.ceil() as i64 {
        for x in x0.floor() as i64..=x1.ceil() as i64 {
            let p = [x as f64 + 0.5 - a[0], y as f64 + 0.5 - a[1]];
            let t = ((p[0] * d[0] + p[1] * d[1]) / len2).clamp(0.0, 1.0);
            let q = [p[0] - t * d[0], p[1] - t * d[1]];
            let dist = (q[0] * q[0] + q[1] * q[1]).sqrt();
            let alpha = (r + 0.5 - dist).clamp(0.0, 1.0) as f32;
            if alpha > 0.0 {
                img.blend(x, y, color, alpha);
            }
        }
    }
}

fn draw_dot(img: &mut Image, c: [f64; 2], r: f64, color: [u8; 3]) {
    for y in (c[1] - r - 1.0).floor() as i64..=(c[1] + r + 1.0).ceil() as i64 {
        for x in (c[0] - r - 1.0).floor() as i64..=(c[0] + r + 1.0).ceil() as i64 {
            let dx = x as f64 + 0.5 - c[0];
            let dy = y as f64 + 0.5 - c[1];
            let alpha = (r + 0.5 - (dx * dx + dy * dy).sqrt()).clamp(0.0, 1.0) as f32;
            if alpha > 0.0 {
                img.blend(x, y, color, alpha);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crowded_labels_never_overlap_and_moved_ones_get_leaders() {
        // The bug: on a 32-piece totem the labels 20/24 and 28/32 were drawn on top of each
        // other (each at its piece's centre).
        let reqs: Vec<LabelRequest> = (0..32)
            .map(|i| LabelRequest {
                object: i,
                text: (i + 1).to_string(),
                // four columns of eight, much closer than a label is wide
                anchor: [400.0 + 6.0 * (i % 4) as f64, 200.0 + 9.0 * (i / 4) as f64],
                visible: 1000 - i as u64,
            })
            .collect();
        let placed = place(reqs, 1024, 768);
        assert_eq!(placed.len(), 32);
        for (i, a) in placed.iter().enumerate() {
            for b in &placed[i + 1..] {
                assert!(!a.overlaps(b, 0.0), "{} and {} overlap", a.text, b.text);
            }
            assert_eq!(a.leader, a.at != a.anchor);
        }
        assert!(placed.iter().any(|l| l.leader));
        assert!(!placed[0].leader, "the largest piece keeps its spot");
    }
}
