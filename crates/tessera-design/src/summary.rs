//! Per-colour totals for summaries: how many pieces, how much volume and filament of each
//! colour, in filament-slot order. Mass = volume (mm³) / 1000 × density (g/cm³).
//! O(pieces × colours).

use crate::paint::Assignment;
use crate::DesignError;
use serde::Serialize;

/// Totals of one colour.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ColorTotal {
    /// Colour name.
    pub color_name: String,
    /// `#rrggbb`.
    pub hex: String,
    /// Filament slot (1-based).
    pub slot: u32,
    /// Piece numbers of this colour (1-based), in order.
    pub pieces: Vec<usize>,
    /// Total volume (mm³).
    pub volume_mm3: f64,
    /// Estimated filament mass (g).
    pub mass_g: f64,
}

/// Totals per colour, in slot order. `volumes[i]` is the volume (mm³) of the piece of
/// `assignments[i]`; `density` in g/cm³ (PLA 1.24).
///
/// ```
/// use tessera_design::{summary::color_totals, Assignment};
/// let a = |piece, slot: u32| Assignment {
///     piece, color_name: format!("c{slot}"), rgb: [0, 0, 0], group: "g".into(), slot,
/// };
/// let t = color_totals(&[1000.0, 500.0, 250.0], &[a(1, 1), a(2, 2), a(3, 1)], 1.24).unwrap();
/// assert_eq!(t[0].pieces, vec![1, 3]);
/// assert!((t[0].mass_g - 1.55).abs() < 1e-12);
/// ```
pub fn color_totals(
    volumes: &[f64],
    assignments: &[Assignment],
    density: f64,
) -> Result<Vec<ColorTotal>, DesignError> {
    if volumes.len() != assignments.len() {
        return Err(DesignError::Mismatch(format!(
            "{} piece volumes but {} colour assignments",
            volumes.len(),
            assignments.len()
        )));
    }
    if !(density.is_finite() && density > 0.0) {
        return Err(DesignError::invalid(
            "output.density",
            density.to_string(),
            "a positive density in g/cm³ (PLA 1.24)",
        ));
    }
    let mut out: Vec<ColorTotal> = Vec::new();
    for (a, &v) in assignments.iter().zip(volumes) {
        let i = match out
            .iter()
            .position(|t| t.slot == a.slot && t.color_name == a.color_name)
        {
            Some(i) => i,
            None => {
                out.push(ColorTotal {
                    color_name: a.color_name.clone(),
                    hex: a.hex(),
                    slot: a.slot,
                    pieces: Vec::new(),
                    volume_mm3: 0.0,
                    mass_g: 0.0,
                });
                out.len() - 1
            }
        };
        out[i].pieces.push(a.piece);
        out[i].volume_mm3 += v;
    }
    for t in &mut out {
        t.mass_g = t.volume_mm3 / 1000.0 * density;
    }
    out.sort_by_key(|t| t.slot);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mismatch_and_density_errors() {
        assert!(color_totals(&[1.0], &[], 1.0).is_err());
        assert!(color_totals(&[], &[], 0.0).is_err());
        assert_eq!(color_totals(&[], &[], 1.24).unwrap(), vec![]);
    }
}
