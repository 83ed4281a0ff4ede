//! [`RgbImage`] and the few raster operations the side view needs (anti-aliased capsules and
//! discs, convex polygons, rectangles).

use crate::error::{Error, Result};
use crate::view::{Colour, check_size};

/// A row-major RGB8 image: pixel `(col, row)` is `data[3 * (row * width + col)..][..3]`, row 0
/// at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbImage {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// `width * height * 3` bytes.
    pub data: Vec<u8>,
}

impl RgbImage {
    /// An image filled with `colour`.
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`] or [`Error::TooLarge`] for a bad size.
    pub fn new(width: u32, height: u32, colour: Colour) -> Result<RgbImage> {
        check_size(u64::from(width), u64::from(height))?;
        let n = width as usize * height as usize;
        let mut data = Vec::with_capacity(3 * n);
        for _ in 0..n {
            data.extend_from_slice(&colour);
        }
        Ok(RgbImage {
            width,
            height,
            data,
        })
    }

    /// Checks that `data` has `width * height * 3` bytes and the size is valid.
    ///
    /// # Errors
    ///
    /// [`Error::ZeroSize`], [`Error::TooLarge`] or [`Error::DataLength`].
    pub fn check(&self) -> Result<()> {
        check_size(u64::from(self.width), u64::from(self.height))?;
        let expected = self.width as usize * self.height as usize * 3;
        if self.data.len() != expected {
            return Err(Error::DataLength {
                width: self.width,
                height: self.height,
                expected,
                got: self.data.len(),
            });
        }
        Ok(())
    }

    /// The colour at `(col, row)`, or None outside the image.
    pub fn pixel(&self, col: u32, row: u32) -> Option<Colour> {
        if col >= self.width || row >= self.height {
            return None;
        }
        let i = 3 * (row as usize * self.width as usize + col as usize);
        self.data.get(i..i + 3).map(|p| [p[0], p[1], p[2]])
    }

    /// Number of pixels whose colour differs from `colour`.
    pub fn count_not(&self, colour: Colour) -> usize {
        self.data.chunks_exact(3).filter(|p| *p != colour).count()
    }

    /// Copies `other` into this image with its top-left corner at `(col, row)` (clipped).
    pub fn paste(&mut self, other: &RgbImage, col: u32, row: u32) {
        let w = other.width.min(self.width.saturating_sub(col)) as usize;
        for r in 0..other.height.min(self.height.saturating_sub(row)) {
            let src = 3 * (r as usize * other.width as usize);
            let dst = 3 * ((row + r) as usize * self.width as usize + col as usize);
            if let (Some(s), Some(d)) = (
                other.data.get(src..src + 3 * w),
                self.data.get_mut(dst..dst + 3 * w),
            ) {
                d.copy_from_slice(s);
            }
        }
    }

    /// Blends `colour` over pixel `(col, row)` with opacity `alpha` in [0, 1].
    pub(crate) fn blend(&mut self, col: i64, row: i64, colour: Colour, alpha: f64) {
        if col < 0 || row < 0 || col >= i64::from(self.width) || row >= i64::from(self.height) {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        if a <= 0.0 {
            return;
        }
        let i = 3 * (row as usize * self.width as usize + col as usize);
        if let Some(p) = self.data.get_mut(i..i + 3) {
            for (c, new) in p.iter_mut().zip(colour) {
                let v = f64::from(*c) * (1.0 - a) + f64::from(new) * a;
                *c = v.round().clamp(0.0, 255.0) as u8;
            }
        }
    }

    /// Pixel columns/rows whose centres may lie within `r` of the box `[lo, hi]` (clipped).
    fn span(&self, lo: f64, hi: f64, r: f64, limit: u32) -> std::ops::Range<i64> {
        let a = (lo - r - 1.0).floor().max(0.0) as i64;
        let b = ((hi + r + 1.0).ceil() as i64).min(i64::from(limit));
        a..b.max(a)
    }

    /// A line segment `p0 -> p1` (pixel coordinates) with round caps, `radius` px around the
    /// segment, anti-aliased.
    pub(crate) fn capsule(&mut self, p0: (f64, f64), p1: (f64, f64), radius: f64, colour: Colour) {
        let (dx, dy) = (p1.0 - p0.0, p1.1 - p0.1);
        let len2 = dx * dx + dy * dy;
        let cols = self.span(p0.0.min(p1.0), p0.0.max(p1.0), radius, self.width);
        let rows = self.span(p0.1.min(p1.1), p0.1.max(p1.1), radius, self.height);
        for row in rows {
            for col in cols.clone() {
                let (px, py) = (col as f64 + 0.5, row as f64 + 0.5);
                let t = if len2 > 0.0 {
                    (((px - p0.0) * dx + (py - p0.1) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (cx, cy) = (p0.0 + t * dx, p0.1 + t * dy);
                let d = ((px - cx).powi(2) + (py - cy).powi(2)).sqrt();
                self.blend(col, row, colour, radius + 0.5 - d);
            }
        }
    }

    /// A filled disc, anti-aliased.
    pub(crate) fn disc(&mut self, centre: (f64, f64), radius: f64, colour: Colour) {
        self.capsule(centre, centre, radius, colour);
    }

    /// Fills the pixels whose centres lie inside the convex polygon `points` (any winding).
    pub(crate) fn convex_polygon(&mut self, points: &[(f64, f64)], colour: Colour) {
        if points.len() < 3 {
            return;
        }
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in points {
            x0 = x0.min(p.0);
            x1 = x1.max(p.0);
            y0 = y0.min(p.1);
            y1 = y1.max(p.1);
        }
        let cols = self.span(x0, x1, 0.0, self.width);
        for row in self.span(y0, y1, 0.0, self.height) {
            for col in cols.clone() {
                let (px, py) = (col as f64 + 0.5, row as f64 + 0.5);
                let mut sign = 0.0_f64;
                let inside = points
                    .iter()
                    .zip(points.iter().cycle().skip(1))
                    .all(|(a, b)| {
                        let cross = (b.0 - a.0) * (py - a.1) - (b.1 - a.1) * (px - a.0);
                        if cross == 0.0 {
                            return true;
                        }
                        if sign == 0.0 {
                            sign = cross.signum();
                        }
                        cross.signum() == sign
                    });
                if inside {
                    self.blend(col, row, colour, 1.0);
                }
            }
        }
    }

    /// Fills whole pixels of the columns `cols` and rows `rows` (clipped).
    pub(crate) fn fill_rows_cols(
        &mut self,
        cols: std::ops::Range<u32>,
        rows: std::ops::Range<u32>,
        colour: Colour,
    ) {
        for row in rows.start..rows.end.min(self.height) {
            for col in cols.start..cols.end.min(self.width) {
                self.blend(i64::from(col), i64::from(row), colour, 1.0);
            }
        }
    }
}

/// Convex hull (counter-clockwise in pixel coordinates' own sense) of `points`, Andrew's
/// monotone chain.
pub(crate) fn convex_hull(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_square_with_inner_point_has_four_corners() {
        let pts = [(0.0, 0.0), (2.0, 0.0), (1.0, 1.0), (2.0, 2.0), (0.0, 2.0)];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&(1.0, 1.0)));
    }

    #[test]
    fn polygon_fills_its_area() {
        let mut img = RgbImage::new(20, 20, [0, 0, 0]).unwrap();
        img.convex_polygon(
            &[(2.0, 2.0), (12.0, 2.0), (12.0, 7.0), (2.0, 7.0)],
            [9, 9, 9],
        );
        assert_eq!(img.count_not([0, 0, 0]), 50);
    }

    #[test]
    fn capsule_covers_about_its_area() {
        let mut img = RgbImage::new(100, 40, [0, 0, 0]).unwrap();
        img.capsule((20.0, 20.0), (80.0, 20.0), 3.0, [255, 255, 255]);
        let full = img.data.chunks_exact(3).filter(|p| p[0] == 255).count();
        // 60 px x 6 px body plus a 3 px-radius disc (28 px); edges anti-aliased
        assert!((360..=420).contains(&full), "{full}");
    }
}
