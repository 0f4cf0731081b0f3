//! The task's seam section: a polyline along wall roots, welded from its first point.

use crate::geometry::Vec2;

/// How far from the current progress a closed seam's progress is searched, m: the tip
/// moves about 0.1 mm per substep.
pub const PROGRESS_WINDOW: f64 = 0.05;

#[derive(Clone, Debug)]
pub struct SeamPath {
    points: Vec<Vec2>,
    /// Each segment's constants, computed once (progress is found every physics substep).
    segments: Vec<Segment>,
}

/// One segment a → b of the path.
#[derive(Clone, Copy, Debug)]
struct Segment {
    a: Vec2,
    /// b − a.
    dir: Vec2,
    len: f64,
    /// len², rounded as `len * len`.
    len2: f64,
    /// Arc length at a: the running sum of the lengths before it, in order.
    start: f64,
}

pub fn dist(a: Vec2, b: Vec2) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

impl SeamPath {
    pub fn new(points: Vec<Vec2>) -> Self {
        let mut start = 0.0;
        let segments = points
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0], w[1]);
                let len = dist(a, b);
                let seg = Segment {
                    a,
                    dir: [b[0] - a[0], b[1] - a[1]],
                    len,
                    len2: len * len,
                    start,
                };
                start += len;
                seg
            })
            .collect();
        Self { points, segments }
    }

    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// Heap bytes held (for the memory-per-env figure).
    pub fn heap_bytes(&self) -> usize {
        self.points.capacity() * std::mem::size_of::<Vec2>()
            + self.segments.capacity() * std::mem::size_of::<Segment>()
    }

    pub fn length(&self) -> f64 {
        self.segments.iter().map(|g| g.len).sum()
    }

    /// Whether `p` is within `radius` of an interior vertex (a corner) of the path.
    pub fn near_vertex(&self, p: Vec2, radius: f64) -> bool {
        let n = self.points.len();
        // Squared: no square root per welding substep.
        let r2 = radius * radius;
        n > 2
            && self.points[1..n - 1]
                .iter()
                .any(|v| (p[0] - v[0]).powi(2) + (p[1] - v[1]).powi(2) < r2)
    }

    /// The point at arc length `s` and the unit tangent there; before the start and past the
    /// end the first and last segments are extended.
    pub fn point_at(&self, s: f64) -> (Vec2, Vec2) {
        let last = self.segments.len() - 1;
        let k = self
            .segments
            .iter()
            .position(|g| s < g.start + g.len)
            .unwrap_or(last);
        let g = &self.segments[k];
        let t = [g.dir[0] / g.len, g.dir[1] / g.len];
        let along = s - g.start;
        ([g.a[0] + along * t[0], g.a[1] + along * t[1]], t)
    }

    /// Arc length of the point of the path nearest `p` (clamped to the path).
    pub fn progress(&self, p: Vec2) -> f64 {
        self.progress_within(p, f64::NEG_INFINITY, f64::INFINITY)
    }

    /// Arc length of the nearest point among the segments that overlap
    /// [hint − PROGRESS_WINDOW, hint + PROGRESS_WINDOW]: on a closed seam, whose end lies on
    /// its start, the nearest segment alone is ambiguous there.
    pub fn progress_near(&self, p: Vec2, hint: f64) -> f64 {
        self.progress_within(p, hint - PROGRESS_WINDOW, hint + PROGRESS_WINDOW)
    }

    fn progress_within(&self, p: Vec2, lo: f64, hi: f64) -> f64 {
        let mut best = (f64::INFINITY, 0.0);
        for g in &self.segments {
            if g.start + g.len < lo || g.start > hi {
                continue;
            }
            let (a, dir) = (g.a, g.dir);
            let dot = (p[0] - a[0]) * dir[0] + (p[1] - a[1]) * dir[1];
            // (dot / len²).clamp(0, 1), dividing only inside the segment: the quotient is ≤ 0
            // when dot ≤ 0 and ≥ 1 when dot ≥ len², so the clamp gives the same t.
            let t = if dot <= 0.0 {
                0.0
            } else if dot >= g.len2 {
                1.0
            } else {
                (dot / g.len2).clamp(0.0, 1.0)
            };
            let q = [a[0] + t * dir[0], a[1] + t * dir[1]];
            // Squared distance: the same order as the distance, without a square root per
            // segment per substep.
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            if d < best.0 {
                best = (d, g.start + t * g.len);
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_arc_length_through_the_corner() {
        let path = SeamPath::new(vec![[0.0, 0.0], [0.0, 1.0], [1.0, 1.0]]);
        assert!((path.length() - 2.0).abs() < 1e-12);
        assert!((path.progress([0.1, 0.4]) - 0.4).abs() < 1e-12);
        assert!((path.progress([0.5, 0.9]) - 1.5).abs() < 1e-12);
        assert!((path.progress([-1.0, -1.0]) - 0.0).abs() < 1e-12);
        assert!(path.near_vertex([0.001, 0.999], 0.002));
        assert!(!path.near_vertex([0.0, 0.5], 0.002));
        assert_eq!(path.point_at(0.25), ([0.0, 0.25], [0.0, 1.0]));
        assert_eq!(path.point_at(1.5), ([0.5, 1.0], [1.0, 0.0]));
        // Extended past both ends.
        assert_eq!(path.point_at(-0.5), ([0.0, -0.5], [0.0, 1.0]));
        assert_eq!(path.point_at(2.5), ([1.5, 1.0], [1.0, 0.0]));
    }

    #[test]
    fn a_closed_seam_finds_progress_near_the_hint() {
        // Round a unit square from (0, 0.2) back to (0, 0.3): the first and last segments overlap.
        let path = SeamPath::new(vec![
            [0.0, 0.2],
            [0.0, 1.0],
            [1.0, 1.0],
            [1.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.3],
        ]);
        let len = path.length();
        assert!((path.progress_near([0.0, 0.25], 0.0) - 0.05).abs() < 1e-12);
        assert!((path.progress_near([0.0, 0.25], len - 0.06) - (len - 0.05)).abs() < 1e-12);
        assert!((path.progress_near([0.5, 1.0], 1.3) - 1.3).abs() < 1e-12);
    }
}
