//! Index bookkeeping for the mesher: the triangle strips of the walls
//! between rows, and how a run of rows is closed at its ends (apex cap,
//! lip, or — for a piece cut out for fusion — a cap across the section).

use super::lip;
use glam::DVec3;
use rayon::prelude::*;

/// Lip columns folded onto one corner of the inner loop, up to this many,
/// still get a ridge each; more are a fan and keep it flat
/// ([`Assembly::folded_at_lip`]).
const MAX_RIDGED_FOLD: usize = 2;

/// The vertex layout of the rows and the caps the whole solid needs.
pub(crate) struct Assembly<'a> {
    /// Points around every loop.
    pub m: u32,
    /// Index of the last row.
    pub nt: u32,
    /// The apex is a single point (vertex 0).
    pub apex_point: bool,
    /// First row with an inner loop.
    pub inner_start: Option<u32>,
    /// Index of the first inner-loop vertex.
    pub inner_base: u32,
    /// Per inner row: (column, corner column it collapses onto), sorted by
    /// column.
    pub inner_collapse: &'a [Vec<(u32, u32)>],
    pub apex_centre: Option<u32>,
    /// The centre of the inner cap (with a cavity) or of the lip's cap.
    pub end_centre: u32,
    /// The first of the lip's ridge vertices (one per column), when the
    /// lip is a band folded along a ridge (see `lip`).
    pub lip_ridge: Option<u32>,
}

/// Rows `first..=last` of the solid, and the centre vertices of the caps
/// at a cut end (needed only where the section has no cavity).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct RowRange {
    pub first: u32,
    pub last: u32,
    pub first_centre: Option<u32>,
    pub last_centre: Option<u32>,
}

impl Assembly<'_> {
    fn outer(&self, i: u32, j: u32) -> u32 {
        if i == 0 && self.apex_point {
            return 0;
        }
        i * self.m + j % self.m
    }

    fn inner(&self, i: u32, j: u32) -> u32 {
        let i0 = self.inner_start.unwrap_or(0);
        let j = j % self.m;
        let collapsed = &self.inner_collapse[(i - i0) as usize];
        let j = collapsed
            .binary_search_by_key(&j, |&(c, _)| c)
            .map_or(j, |k| collapsed[k].1);
        self.inner_base + (i - i0) * self.m + j
    }

    fn has_inner(&self, i: u32) -> bool {
        self.inner_start.is_some_and(|i0| i >= i0)
    }

    /// The loops of row `i` in order around them: the outer loop, and the
    /// inner one inside the cavity (a column folded onto a corner appears
    /// as that corner, once).
    pub fn row_loops(&self, i: u32) -> Vec<Vec<u32>> {
        let mut loops = vec![(0..self.m).map(|j| self.outer(i, j)).collect::<Vec<_>>()];
        if self.has_inner(i) {
            let mut inner: Vec<u32> = (0..self.m).map(|j| self.inner(i, j)).collect();
            inner.dedup();
            loops.push(inner);
        }
        loops
    }

    /// The ridge of the lip's band, one point per column (see `lip`), from
    /// the last two rows of both walls (`wall_mm` the wall's thickness);
    /// `None` without a cavity at the lip
    /// or without an inner row before it.
    pub fn lip_ridge_points(&self, positions: &[DVec3], wall_mm: f64) -> Option<Vec<DVec3>> {
        let last = self.nt;
        if last == 0 || !self.has_inner(last - 1) {
            return None;
        }
        let p = |k: u32| positions[k as usize];
        let m = self.m;
        let points = (0..m)
            .map(|j| {
                let prev = j + m - 1;
                let rim_outer = p(self.outer(last, j + 1)) - p(self.outer(last, prev));
                let rim_inner = p(self.inner(last, j + 1)) - p(self.inner(last, prev));
                // A column folded onto a corner has no rim of its own inside.
                let rim = if rim_inner.length_squared() > 0.0 {
                    rim_outer.normalize_or_zero() + rim_inner.normalize_or_zero()
                } else {
                    rim_outer
                };
                let (o, i) = (p(self.outer(last, j)), p(self.inner(last, j)));
                if self.folded_at_lip(j) {
                    return i;
                }
                lip::ridge_point(
                    o,
                    p(self.outer(last - 1, j)) - o,
                    i,
                    p(self.inner(last - 1, j)) - i,
                    rim,
                    wall_mm,
                )
            })
            .collect();
        Some(points)
    }

    /// Column `j` of the lip's inner loop is folded onto a corner shared
    /// with more than [`MAX_RIDGED_FOLD`] columns: a fan. Such columns keep
    /// their flat fan to that corner: their ridge is the corner vertex
    /// itself, so the fan's triangles still all meet in it (a fan from a
    /// corner round an outer loop that is not star-shaped from it overlaps
    /// itself, coplanar, where split: lyria's last piece crossed itself in
    /// 17 pairs). A corner shared by two columns only (the ends of
    /// nautilus's and argonauta's chord) is no fan, and gets its ridge: flat,
    /// its rim on the outer wall kept an edge of about 83°, 0.27 mm thin
    /// whatever the wall.
    fn folded_at_lip(&self, j: u32) -> bool {
        let (last, m) = (self.nt, self.m);
        let corner = self.inner(last, j);
        if corner != self.inner(last, j + 1) && corner != self.inner(last, j + m - 1) {
            return false;
        }
        let sharing = (0..m).filter(|&k| self.inner(last, k) == corner).count();
        sharing > MAX_RIDGED_FOLD
    }

    /// The lip's ridge vertex of column `j` (`base` the first ridge vertex).
    fn ridge(&self, base: u32, j: u32) -> u32 {
        let j = j % self.m;
        if self.folded_at_lip(j) {
            self.inner(self.nt, j)
        } else {
            base + j
        }
    }

    /// The whole solid's triangles.
    pub fn triangles(&self, positions: &[DVec3]) -> Vec<[u32; 3]> {
        self.piece(
            positions,
            RowRange {
                first: 0,
                last: self.nt,
                first_centre: None,
                last_centre: None,
            },
        )
    }

    /// The triangles of the closed solid between two rows: the walls'
    /// strips, and each end closed — by the apex cap or the lip at the
    /// solid's own ends, and at a cut by the section: a fan to its centre
    /// where there is no cavity, else the band from the outer to the inner
    /// loop (the lip's band). Two pieces cut at one row share that row's
    /// cap exactly, facing opposite ways.
    pub fn piece(&self, positions: &[DVec3], range: RowRange) -> Vec<[u32; 3]> {
        let m = self.m;
        let RowRange { first, last, .. } = range;
        let shorter_ac = |a: u32, b: u32, c: u32, d: u32| {
            let p = |k: u32| positions[k as usize];
            p(a).distance_squared(p(c)) <= p(b).distance_squared(p(d))
        };
        let quad = |a: u32, b: u32, c: u32, d: u32, out: &mut Vec<[u32; 3]>| {
            if shorter_ac(a, b, c, d) {
                push(out, [a, b, c]);
                push(out, [a, c, d]);
            } else {
                push(out, [a, b, d]);
                push(out, [b, c, d]);
            }
        };
        let mut strips: Vec<Vec<[u32; 3]>> = (first..last)
            .into_par_iter()
            .map(|i| {
                let mut out = Vec::with_capacity(2 * m as usize);
                for j in 0..m {
                    let (a, b) = (self.outer(i, j), self.outer(i, j + 1));
                    let (c, d) = (self.outer(i + 1, j + 1), self.outer(i + 1, j));
                    quad(a, b, c, d, &mut out);
                }
                if self.has_inner(i) {
                    for j in 0..m {
                        let (a, b) = (self.inner(i, j), self.inner(i, j + 1));
                        let (c, d) = (self.inner(i + 1, j + 1), self.inner(i + 1, j));
                        // Reversed: the inner wall faces the cavity.
                        quad(a, d, c, b, &mut out);
                    }
                }
                out
            })
            .collect();

        let mut ends = Vec::new();
        // The start: the apex cap, or the cut's section facing back.
        let start_fan = if first == 0 {
            self.apex_centre
        } else {
            range.first_centre
        };
        if first > 0 && self.has_inner(first) {
            for j in 0..m {
                let (o0, o1) = (self.outer(first, j), self.outer(first, j + 1));
                let (n0, n1) = (self.inner(first, j), self.inner(first, j + 1));
                push(&mut ends, [o0, n1, o1]);
                push(&mut ends, [o0, n0, n1]);
            }
        } else if let Some(c) = start_fan {
            for j in 0..m {
                push(
                    &mut ends,
                    [c, self.outer(first, j + 1), self.outer(first, j)],
                );
            }
        }
        // The inner cap where the cavity starts, unless a cut's band at
        // that very row closes it.
        if let Some(i0) = self.inner_start
            && i0 <= last
            && (i0 > first || first == 0)
        {
            let c = self.end_centre;
            for j in 0..m {
                push(&mut ends, [c, self.inner(i0, j), self.inner(i0, j + 1)]);
            }
        }
        // The end: the lip (or its cap), or the cut's section facing on.
        let ridge = self.lip_ridge.filter(|_| last == self.nt);
        if let Some(r) = ridge {
            for j in 0..m {
                let (o0, o1) = (self.outer(last, j), self.outer(last, j + 1));
                let (n0, n1) = (self.inner(last, j), self.inner(last, j + 1));
                let (r0, r1) = (self.ridge(r, j), self.ridge(r, j + 1));
                push(&mut ends, [o0, o1, r1]);
                push(&mut ends, [o0, r1, r0]);
                push(&mut ends, [r0, r1, n1]);
                push(&mut ends, [r0, n1, n0]);
            }
        } else if self.has_inner(last) {
            for j in 0..m {
                let (o0, o1) = (self.outer(last, j), self.outer(last, j + 1));
                let (n0, n1) = (self.inner(last, j), self.inner(last, j + 1));
                push(&mut ends, [o0, o1, n1]);
                push(&mut ends, [o0, n1, n0]);
            }
        } else {
            let c = if last == self.nt {
                Some(self.end_centre)
            } else {
                range.last_centre
            };
            if let Some(c) = c {
                for j in 0..m {
                    push(&mut ends, [c, self.outer(last, j), self.outer(last, j + 1)]);
                }
            }
        }
        strips.push(ends);
        let total = strips.iter().map(Vec::len).sum();
        let mut triangles = Vec::with_capacity(total);
        for s in strips {
            triangles.extend_from_slice(&s);
        }
        triangles
    }
}

/// Pushes a triangle unless collapsed vertices made it degenerate.
fn push(out: &mut Vec<[u32; 3]>, t: [u32; 3]) {
    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
        out.push(t);
    }
}
