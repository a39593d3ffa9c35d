//! # tessera-predicates
//!
//! The one exact-predicates kernel of Tessera: every decision of the mesh, triangulation and
//! cut crates that depends on the sign of a geometric expression goes through here, and every
//! answer is a [`Sign`].
//!
//! ## Catalogue
//! - [`orient2d`], [`orient3d`]: orientation of three points in the plane, four in space
//!   (Shewchuk's adaptive predicates, `robust` crate).
//! - [`incircle`]: is a point inside the circle through three others (a filter, an integer
//!   stage for similar-magnitude coordinates, a port of Shewchuk's adaptive stages).
//! - [`plane_side`]: the side of a point with respect to the plane `n·p = d`.
//! - [`sphere_side`], [`cylinder_side`]: the sides of spheres and cylinders.
//! - [`expansion`]: the one exact arithmetic they fall back to (error-free transformations,
//!   expansion sums and products, [`Expansion`]).
//!
//! ## Conventions
//! Each predicate is a floating-point evaluation with a forward error bound (a *filter*) and an
//! exact fallback when the value is within the bound of zero; the `*_exact` variants skip the
//! filter (tests compare the two at the filters' bounds). No epsilon decides anything: a
//! returned `Zero` means the real-number expression of the given doubles is exactly zero.
//!
//! ```
//! use tessera_predicates::{plane_side, Sign};
//! // 0.1 + 0.2 != 0.3 in f64, but the sign is exact for the stored values.
//! assert_eq!(plane_side([1.0, 1.0, 0.0], [0.1, 0.2, 5.0], 0.3), Sign::Positive);
//! ```

pub mod expansion;
mod incircle;
mod orient;
mod plane;
pub mod quadric;

pub use expansion::Expansion;
pub use incircle::incircle;
pub use orient::{orient2d, orient3d};
pub use plane::{plane_side, plane_side_exact};
pub use quadric::{cylinder_side, cylinder_side_exact, sphere_side, sphere_side_exact};

/// The sign of a real number: the answer of every predicate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sign {
    /// Strictly below zero.
    Negative,
    /// Exactly zero.
    Zero,
    /// Strictly above zero.
    Positive,
}

impl Sign {
    /// The sign of an f64 (`NaN` counts as zero).
    ///
    /// ```
    /// use tessera_predicates::Sign;
    /// assert_eq!(Sign::of(-0.0), Sign::Zero);
    /// assert_eq!(Sign::of(2.5), Sign::Positive);
    /// ```
    #[inline]
    pub fn of(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The opposite sign (`Zero` stays `Zero`).
    #[inline]
    pub fn flip(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }

    /// `-1`, `0` or `1`.
    #[inline]
    pub fn as_i8(self) -> i8 {
        match self {
            Sign::Negative => -1,
            Sign::Zero => 0,
            Sign::Positive => 1,
        }
    }
}
