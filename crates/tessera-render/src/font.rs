//! A tiny built-in 5×7 bitmap font and label drawing.
//!
//! Glyphs cover digits, `A–Z`, `a–z`, space and `- # ? . _ : / ( ) +`; any other character is
//! drawn as `?`. Each glyph is seven rows of five bits (bit 4 = leftmost column). Labels are
//! drawn scaled by an integer factor chosen from the image size (×3 at 1024×768), dark text on
//! a white badge (a circle for one or two characters, a pill for longer text) with a thin dark
//! border, so they read on any piece colour.
//! Drawing is O(box area); labels outside the image are clipped, never an error.

use crate::image::Image;

/// Glyph width in font pixels.
pub const GLYPH_W: u32 = 5;
/// Glyph height in font pixels.
pub const GLYPH_H: u32 = 7;
/// Longest label drawn; longer text is cut.
pub const MAX_LABEL_CHARS: usize = 40;

const DIGITS: [[u8; 7]; 10] = [
    [
        0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110,
    ],
    [
        0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
    ],
    [
        0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111,
    ],
    [
        0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110,
    ],
    [
        0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010,
    ],
    [
        0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110,
    ],
    [
        0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110,
    ],
    [
        0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000,
    ],
    [
        0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110,
    ],
    [
        0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100,
    ],
];

const UPPER: [[u8; 7]; 26] = [
    [
        0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001,
    ], // A
    [
        0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110,
    ], // B
    [
        0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110,
    ], // C
    [
        0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100,
    ], // D
    [
        0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111,
    ], // E
    [
        0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000,
    ], // F
    [
        0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111,
    ], // G
    [
        0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001,
    ], // H
    [
        0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
    ], // I
    [
        0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100,
    ], // J
    [
        0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001,
    ], // K
    [
        0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111,
    ], // L
    [
        0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001,
    ], // M
    [
        0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001,
    ], // N
    [
        0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110,
    ], // O
    [
        0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000,
    ], // P
    [
        0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101,
    ], // Q
    [
        0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001,
    ], // R
    [
        0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110,
    ], // S
    [
        0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100,
    ], // T
    [
        0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110,
    ], // U
    [
        0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100,
    ], // V
    [
        0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010,
    ], // W
    [
        0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001,
    ], // X
    [
        0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100,
    ], // Y
    [
        0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111,
    ], // Z
];

const LOWER: [[u8; 7]; 26] = [
    [
        0b00000, 0b00000, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111,
    ], // a
    [
        0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110,
    ], // b
    [
        0b00000, 0b00000, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110,
    ], // c
    [
        0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111,
    ], // d
    [
        0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110,
    ], // e
    [
        0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000,
    ], // f
    [
        0b00000, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110,
    ], // g
    [
        0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001,
    ], // h
    [
        0b00100, 0b00000, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110,
    ], // i
    [
        0b00010, 0b00000, 0b00110, 0b00010, 0b00010, 0b10010, 0b01100,
    ], // j
    [
        0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010,
    ], // k
    [
        0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
    ], // l
    [
        0b00000, 0b00000, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001,
    ], // m
    [
        0b00000, 0b00000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001,
    ], // n
    [
        0b00000, 0b00000, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110,
    ], // o
    [
        0b00000, 0b00000, 0b11110, 0b10001, 0b11110, 0b10000, 0b10000,
    ], // p
    [
        0b00000, 0b00000, 0b01101, 0b10011, 0b01111, 0b00001, 0b00001,
    ], // q
    [
        0b00000, 0b00000, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000,
    ], // r
    [
        0b00000, 0b00000, 0b01110, 0b10000, 0b01110, 0b00001, 0b11110,
    ], // s
    [
        0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110,
    ], // t
    [
        0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101,
    ], // u
    [
        0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100,
    ], // v
    [
        0b00000, 0b00000, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010,
    ], // w
    [
        0b00000, 0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001,
    ], // x
    [
        0b00000, 0b00000, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110,
    ], // y
    [
        0b00000, 0b00000, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111,
    ], // z
];

const QUESTION: [u8; 7] = [
    0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b00000, 0b00100,
];

/// The glyph rows of a character, or `None` if the font has no glyph for it.
pub fn glyph(c: char) -> Option<[u8; 7]> {
    Some(match c {
        '0'..='9' => DIGITS[c as usize - '0' as usize],
        'A'..='Z' => UPPER[c as usize - 'A' as usize],
        'a'..='z' => LOWER[c as usize - 'a' as usize],
        ' ' => [0; 7],
        '-' => [0, 0, 0, 0b11111, 0, 0, 0],
        '#' => [
            0b01010, 0b01010, 0b11111, 0b01010, 0b11111, 0b01010, 0b01010,
        ],
        '?' => QUESTION,
        '.' => [0, 0, 0, 0, 0, 0b01100, 0b01100],
        '_' => [0, 0, 0, 0, 0, 0, 0b11111],
        ':' => [0, 0b01100, 0b01100, 0, 0b01100, 0b01100, 0],
        '/' => [0, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0],
        '(' => [
            0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010,
        ],
        ')' => [
            0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000,
        ],
        '+' => [0, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0],
        _ => return None,
    })
}

/// The font scale used for an image: ×1 for tiny images, ×3 at 1024×768, up to ×8.
pub fn label_scale(width: u32, height: u32) -> u32 {
    ((width.min(height) as f32 / 256.0).round() as u32).clamp(1, 8)
}

/// Size in pixels of `text` drawn at `scale` (without the box).
pub fn text_size(text: &str, scale: u32) -> (u32, u32) {
    let n = text.chars().take(MAX_LABEL_CHARS).count() as u32;
    if n == 0 {
        return (0, GLYPH_H * scale);
    }
    ((n * (GLYPH_W + 1) - 1) * scale, GLYPH_H * scale)
}

/// Draws `text` with its top-left corner at (x, y), each font pixel a `scale × scale` square.
pub fn draw_text(img: &mut Image, text: &str, x: i64, y: i64, scale: u32, color: [u8; 3]) {
    let s = i64::from(scale.max(1));
    for (i, c) in text.chars().take(MAX_LABEL_CHARS).enumerate() {
        let g = glyph(c).unwrap_or(QUESTION);
        let gx = x + i as i64 * (i64::from(GLYPH_W) + 1) * s;
        for (row, bits) in g.iter().enumerate() {
            for col in 0..GLYPH_W {
                if bits & (1 << (GLYPH_W - 1 - col)) != 0 {
                    let px = gx + i64::from(col) * s;
                    let py = y + row as i64 * s;
                    for dy in 0..s {
                        for dx in 0..s {
                            img.blend(px + dx, py + dy, color, 1.0);
                        }
                    }
                }
            }
        }
    }
}

/// Draws a label centred at (cx, cy) in pixels: dark text on a white round badge or pill with a
/// thin dark border. Empty text draws nothing.
pub fn draw_label(img: &mut Image, text: &str, cx: f64, cy: f64) {
    let text = text.trim();
    if text.is_empty() || !cx.is_finite() || !cy.is_finite() {
        return;
    }
    let s = label_scale(img.width, img.height);
    let (tw, th) = text_size(text, s);
    let (pad_x, pad_y) = (f64::from(4 * s), f64::from(3 * s));
    let half_h = f64::from(th) / 2.0 + pad_y;
    // At least as wide as tall: short labels become round badges, longer ones pills.
    let half_w = (f64::from(tw) / 2.0 + pad_x).max(half_h);
    // Integer text origin so glyph squares are crisp.
    let tx = (cx - f64::from(tw) / 2.0).round() as i64;
    let ty = (cy - f64::from(th) / 2.0).round() as i64;
    let (bx, by) = (
        tx as f64 + f64::from(tw) / 2.0,
        ty as f64 + f64::from(th) / 2.0,
    );
    let radius = half_h;
    let border = (f64::from(s) * 0.5).max(1.0);
    let x0 = (bx - half_w - 2.0).floor() as i64;
    let x1 = (bx + half_w + 2.0).ceil() as i64;
    let y0 = (by - half_h - 2.0).floor() as i64;
    let y1 = (by + half_h + 2.0).ceil() as i64;
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let d = rounded_box_distance(px - bx, py - by, half_w, half_h, radius);
            let outer = (0.5 - d).clamp(0.0, 1.0) as f32;
            if outer <= 0.0 {
                continue;
            }
            let inner = (0.5 - (d + border)).clamp(0.0, 1.0) as f32;
            img.blend(x, y, [60, 60, 66], outer);
            img.blend(x, y, [255, 255, 255], inner);
        }
    }
    draw_text(img, text, tx, ty, s, [28, 28, 32]);
}

/// Signed distance from (x, y) (relative to the centre) to a rounded box of half-extents
/// (hw, hh) and corner radius r; negative inside.
fn rounded_box_distance(x: f64, y: f64, hw: f64, hh: f64, r: f64) -> f64 {
    let qx = x.abs() - (hw - r);
    let qy = y.abs() - (hh - r);
    let outside = (qx.max(0.0).powi(2) + qy.max(0.0).powi(2)).sqrt();
    outside + qx.max(qy).min(0.0) - r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_required_character_has_a_distinct_glyph() {
        let chars: Vec<char> = ('0'..='9')
            .chain('A'..='Z')
            .chain('a'..='z')
            .chain("-#".chars())
            .collect();
        let mut seen = std::collections::HashMap::new();
        for c in chars {
            let g = glyph(c).unwrap();
            assert!(g.iter().any(|r| *r != 0), "{c} is blank");
            assert!(g.iter().all(|r| *r < 32), "{c} is wider than 5");
            if let Some(other) = seen.insert(g, c) {
                panic!("{c} and {other} look the same");
            }
        }
        assert_eq!(glyph(' '), Some([0; 7]));
        assert_eq!(glyph('é'), None);
    }

    #[test]
    fn text_is_drawn_and_clipped() {
        let mut img = Image::new(40, 20, [255, 255, 255, 255]);
        draw_text(&mut img, "8", 1, 1, 2, [0, 0, 0]);
        // The top bar of "8" starts one font pixel in: (1 + 2, 1).
        assert_eq!(img.pixel(3, 1), Some([0, 0, 0, 255]));
        assert_eq!(img.pixel(1, 1), Some([255, 255, 255, 255]));
        // Far outside: no panic.
        draw_label(&mut img, "12", -500.0, 9e9);
        draw_label(&mut img, "12", f64::NAN, 3.0);
        // Characters outside the font are drawn as '?', never a panic.
        let mut a = Image::new(40, 20, [255, 255, 255, 255]);
        let mut b = a.clone();
        draw_text(&mut a, "é", 0, 0, 1, [0, 0, 0]);
        draw_text(&mut b, "?", 0, 0, 1, [0, 0, 0]);
        assert_eq!(a, b);
        let (w, h) = text_size("12", 3);
        assert_eq!((w, h), (33, 21));
    }

    #[test]
    fn label_has_box_border_and_text() {
        let mut img = Image::new(200, 100, [0, 0, 255, 255]);
        draw_label(&mut img, "7", 100.0, 50.0);
        let px: Vec<[u8; 4]> = (0..100)
            .flat_map(|y| (0..200).map(move |x| (x, y)))
            .filter_map(|(x, y)| img.pixel(x, y))
            .collect();
        assert!(px.contains(&[255, 255, 255, 255]), "white box");
        assert!(px.contains(&[28, 28, 32, 255]), "dark text");
        assert_eq!(
            img.pixel(0, 0),
            Some([0, 0, 255, 255]),
            "untouched far away"
        );
    }
}
