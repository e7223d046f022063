//! The square Lees–Edwards box (docs/model.md, "Particles and box").
//!
//! The box is `[0, L)^2`. Its image one box up is displaced by the offset
//! `delta = L (gamma - floor(gamma))` in x, so the lattice of images is spanned
//! by `a = (L, 0)` and `b = (delta, L)`. The offset is always computed from the
//! strain, never accumulated.

use glam::DVec2;

/// A square periodic box of side `length` sheared in x with Lees–Edwards images.
///
/// `strain` is the accumulated shear strain `gamma`; only its fractional part
/// matters for the geometry, but the full value is kept so that
/// `gamma = gammadot * dt * step` stays exact bookkeeping.
///
/// ```
/// use jam_core::LeesEdwardsBox;
/// use glam::DVec2;
/// let bx = LeesEdwardsBox::new(10.0, 1.25);
/// assert!((bx.lees_edwards_offset() - 2.5).abs() < 1e-12);
/// // A particle leaving through the top re-enters at the bottom, shifted by -delta.
/// let p = bx.wrap(DVec2::new(5.0, 10.5));
/// assert!((p - DVec2::new(2.5, 0.5)).length() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeesEdwardsBox {
    /// Side `L` of the square box, in units of the small diameter.
    pub length: f64,
    /// Accumulated shear strain `gamma` (dimensionless, any sign).
    pub strain: f64,
}

/// Wrap one coordinate into `[0, l)`, never `l` itself and never `-0.0`.
///
/// `%` on `f64` is the exact IEEE remainder with the sign of `x`; adding `l`
/// to a tiny negative remainder can round up to `l`, which then maps to 0 (the
/// two are the same point of the circle to within that rounding). A zero
/// remainder takes the same path, so that `-0.0` (from `x = -0.0` or
/// `x = -l`) comes out as `+0.0` and a written frame never holds `-0`.
#[inline]
pub fn wrap_coordinate(x: f64, l: f64) -> f64 {
    let mut r = x % l;
    if r <= 0.0 {
        r += l;
    }
    if r >= l { 0.0 } else { r }
}

impl LeesEdwardsBox {
    /// A box of side `length` at strain `strain`.
    pub fn new(length: f64, strain: f64) -> Self {
        Self { length, strain }
    }

    /// The Lees–Edwards offset `delta = L (gamma - floor(gamma))`, in `[0, L)`.
    #[inline]
    pub fn lees_edwards_offset(&self) -> f64 {
        offset_for_strain(self.length, self.strain)
    }

    /// Lattice vectors `(a, b)` with `a = (L, 0)` and `b = (delta, L)`: the image
    /// of a point `r` one box up is `r + b`, one box right `r + a`.
    pub fn lattice_vectors(&self) -> (DVec2, DVec2) {
        (
            DVec2::new(self.length, 0.0),
            DVec2::new(self.lees_edwards_offset(), self.length),
        )
    }

    /// Area `L^2`.
    pub fn area(&self) -> f64 {
        self.length * self.length
    }

    /// Wrap a position into `[0, L)^2` through the Lees–Edwards images: each
    /// pass through the top subtracts `delta` from x, each pass through the
    /// bottom adds it, then x is wrapped periodically.
    ///
    /// A point already inside (a sign-positive coordinate below `L`, so not
    /// `-0.0`) is returned as it is: the bits the general path gives it
    /// (its `p.y - ny L` then restores `p.y` exactly), without its two
    /// libm calls. Most particles at a rebuild are inside.
    #[inline]
    pub fn wrap(&self, p: DVec2) -> DVec2 {
        let l = self.length;
        if p.x.is_sign_positive() && p.x < l && p.y.is_sign_positive() && p.y < l {
            return p;
        }
        let (w, _) = self.wrap_with_images(p);
        w
    }

    /// As [`wrap`](Self::wrap), also returning the image numbers `(nx, ny)` with
    /// `p = w + nx a + ny b` up to the rounding of the subtraction.
    #[inline]
    pub fn wrap_with_images(&self, p: DVec2) -> (DVec2, (i64, i64)) {
        let l = self.length;
        let delta = self.lees_edwards_offset();
        let mut ny = (p.y / l).floor();
        let mut y = p.y - ny * l;
        // Guard the rounding of `p.y - ny * l` at the edges of [0, L).
        if y < 0.0 {
            y += l;
            ny -= 1.0;
        }
        if y >= l {
            y -= l;
            ny += 1.0;
        }
        if y >= l || y < 0.0 {
            y = 0.0;
        }
        let x_shifted = p.x - ny * delta;
        let nx = (x_shifted / l).floor();
        let x = wrap_coordinate(x_shifted, l);
        (DVec2::new(x, y), (nx as i64, ny as i64))
    }

    /// Minimum image of a separation `d = r_i - r_j` exactly as docs/model.md ("Lees–Edwards") states:
    /// `ny = round(dy/L)`, `dx -= ny delta`, `dy -= ny L`, then
    /// `dx -= L round(dx/L)`.
    #[inline]
    pub fn minimum_image(&self, d: DVec2) -> DVec2 {
        let l = self.length;
        let ny = (d.y / l).round();
        let mut dx = d.x - ny * self.lees_edwards_offset();
        let dy = d.y - ny * l;
        dx -= l * (dx / l).round();
        DVec2::new(dx, dy)
    }

    /// Affine host-medium velocity `u(y) = gammadot (y - L/2) x̂` at height `y`.
    #[inline]
    pub fn affine_velocity(&self, shear_rate: f64, y: f64) -> DVec2 {
        DVec2::new(affine_flow_x(shear_rate, y, 0.5 * self.length), 0.0)
    }
}

/// The affine flow about the box's centre line (docs/model.md,
/// "Lees–Edwards"): `factor (y - L/2)`, with `half_l = L/2`. With
/// `factor = gammadot` it is the host velocity `u_x(y)`; with a strain
/// change `factor = Δγ` the affine displacement along `x`. Every path that
/// moves or measures against the affine flow uses it.
///
/// ```
/// assert_eq!(jam_core::geometry::affine_flow_x(1e-3, 15.0, 10.0), 5e-3);
/// ```
#[inline(always)]
pub fn affine_flow_x(factor: f64, y: f64, half_l: f64) -> f64 {
    factor * (y - half_l)
}

/// `delta = L (gamma - floor(gamma))`, in `[0, L)` for `L > 0` (a result
/// that rounds to `L` is mapped to 0).
///
/// `gamma - floor(gamma)` is never negative (exact for `gamma >= 0` by
/// Sterbenz's lemma; for `gamma < 0` the rounded value of a positive
/// difference), but it can round up to 1 for a tiny negative `gamma`.
#[inline]
pub fn offset_for_strain(length: f64, strain: f64) -> f64 {
    let frac = strain - strain.floor();
    let delta = length * frac;
    if delta >= length { 0.0 } else { delta }
}
