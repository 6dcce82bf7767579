//! Index bookkeeping for the mesher: the triangle strips of the walls
//! between rows, and how a run of rows is closed at its ends (apex cap,
//! lip, or — for a piece cut out for fusion — a cap across the section).

use super::{intersect, lip, lip_dome};
use glam::DVec3;
use rayon::prelude::*;

/// A fold of more lip columns than this onto one corner of the inner loop
/// keeps its flat fan without being tried beaded (bounding the test of
/// [`Assembly::flatten_crossing_folds`]: pairs of its triangles).
const MAX_BEADED_FOLD: usize = 16;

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
    /// The first of the apex dome's rings ([`lip::APEX_DOME_RINGS`] loops of
    /// `m` vertices, from the first loop towards the cap's centre), when
    /// the apex is capped.
    pub apex_dome: Option<u32>,
    /// The centre of the inner cap (with a cavity) or of the lip's cap.
    pub end_centre: u32,
    /// The first of the lip cap's rings ([`lip_dome::LIP_DOME_RINGS`] loops
    /// of `m` vertices, from the last loop towards `end_centre`), when the
    /// shell has no cavity at the lip.
    pub lip_dome: Option<u32>,
    /// The first of the lip's bead vertices ([`lip::BEAD_POINTS`] per
    /// column, column by column), when the lip is a band from an outer to
    /// an inner loop (see `lip`).
    pub lip_bead: Option<u32>,
    /// Per lip column: folded onto a corner of the inner loop in a fold
    /// kept flat ([`Assembly::flatten_crossing_folds`]); empty for none.
    pub flat_folds: Vec<bool>,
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

    /// The bead of the lip's band, [`lip::BEAD_POINTS`] points per column
    /// from the outer loop to the inner one (see `lip`), from the last two
    /// rows of both walls (`wall_mm` the wall's thickness); `None` without
    /// a cavity at the lip or without an inner row before it.
    pub fn lip_bead_points(
        &self,
        positions: &[DVec3],
        wall_mm: f64,
    ) -> Option<Vec<[DVec3; lip::BEAD_POINTS]>> {
        let last = self.nt;
        if last == 0 || !self.has_inner(last - 1) {
            return None;
        }
        let p = |k: u32| positions[k as usize];
        let m = self.m;
        // Each wall's direction back from the lip along its last row, and
        // the lip's direction at the column (a column folded onto a corner
        // has no rim of its own inside).
        let frame = |j: u32| {
            let rim_outer = p(self.outer(last, j + 1)) - p(self.outer(last, j + m - 1));
            let rim_inner = p(self.inner(last, j + 1)) - p(self.inner(last, j + m - 1));
            let rim = if rim_inner.length_squared() > 0.0 {
                rim_outer.normalize_or_zero() + rim_inner.normalize_or_zero()
            } else {
                rim_outer
            };
            [
                (p(self.outer(last - 1, j)) - p(self.outer(last, j))).normalize_or_zero(),
                (p(self.inner(last - 1, j)) - p(self.inner(last, j))).normalize_or_zero(),
                rim.normalize_or_zero(),
            ]
        };
        // The columns of a fold share one frame (the mean of theirs): each
        // in its own, their beads left the shared corner in directions 17°
        // apart and the band between the fold's neighbours crossed itself
        // there (turritella's columellar corner), so the fold was kept flat,
        // and thin.
        let mut frames: Vec<[DVec3; 3]> = (0..m).map(frame).collect();
        for (first, len) in self.folds() {
            let columns = || (first..first + len).map(|c| c % m as usize);
            let mut mean = [DVec3::ZERO; 3];
            for c in columns() {
                for (a, b) in mean.iter_mut().zip(frames[c]) {
                    *a += b;
                }
            }
            for c in columns() {
                frames[c] = mean;
            }
        }
        let points = (0..m)
            .map(|j| {
                let (o, i) = (p(self.outer(last, j)), p(self.inner(last, j)));
                let cut = if self.shares_inner_rim(j) {
                    lip::LipCut::Sheared
                } else if self.shares_inner_rim(j + 1) || self.shares_inner_rim(j + m - 1) {
                    lip::LipCut::Between
                } else {
                    lip::LipCut::Square
                };
                let [o_back, i_back, rim] = frames[j as usize];
                lip::bead_points(o, o_back, i, i_back, rim, wall_mm, cut)
            })
            .collect();
        Some(points)
    }

    /// Column `j` of the lip's inner loop is in a fold kept flat: its bead
    /// is the corner vertex itself, so the fold's triangles are a flat fan
    /// that all meet in it.
    fn folded_at_lip(&self, j: u32) -> bool {
        self.flat_folds.get(j as usize).copied().unwrap_or(false)
    }

    /// The lip's folds: the longest runs of two or more columns with one
    /// corner of the inner loop, round the loop (a run may wrap past column
    /// 0), as (first column, length). None when every column is on one
    /// corner (no lip to bead).
    fn folds(&self) -> Vec<(usize, usize)> {
        let m = self.m as usize;
        let corner = |j: usize| self.inner(self.nt, j as u32);
        let Some(start) = (0..m).find(|&j| corner(j) != corner((j + m - 1) % m)) else {
            return Vec::new();
        };
        let mut folds = Vec::new();
        let mut j = 0;
        while j < m {
            let first = (start + j) % m;
            let mut len = 1;
            while len < m && corner((first + len) % m) == corner(first) {
                len += 1;
            }
            if len >= 2 {
                folds.push((first, len));
            }
            j += len;
        }
        folds
    }

    /// Keeps flat every fold of the lip (columns sharing one corner of the
    /// inner loop) whose beaded band, with its neighbours', would cross
    /// itself, and every fold of more than [`MAX_BEADED_FOLD`] columns.
    /// `positions` hold the bead's points. A fold's beads all meet at its
    /// corner; a fan round an outer loop that is not star-shaped from the
    /// corner (lyria's folds of four, turritella's of three) folds over
    /// itself there, and its piece could not be fused (lyria: 17 crossing
    /// pairs). Flat, a fold's rim on the outer wall keeps an edge (the ends
    /// of nautilus's chord: about 83°, 0.27 mm thin at every wall from
    /// 3.3 mm); beaded where it does not cross, it passes.
    pub fn flatten_crossing_folds(&mut self, positions: &[DVec3]) {
        let m = self.m as usize;
        let Some(base) = self.lip_bead else {
            return;
        };
        let mut flat = vec![false; m];
        for (first, len) in self.folds() {
            let crosses = len > MAX_BEADED_FOLD || {
                // The band's quads from the column before the fold to the
                // one after it.
                let mut tris = Vec::new();
                for c in 0..=len {
                    let j = ((first + m - 1 + c) % m) as u32;
                    self.lip_band_between(positions, base, j, &mut tris);
                }
                let p = |v: u32| positions[v as usize];
                tris.retain(|t| {
                    (p(t[1]) - p(t[0]))
                        .cross(p(t[2]) - p(t[0]))
                        .length_squared()
                        > 0.0
                });
                (0..tris.len()).any(|a| {
                    (a + 1..tris.len())
                        .any(|b| intersect::mesh_triangles_intersect(positions, tris[a], tris[b]))
                })
            };
            if crosses {
                for c in 0..len {
                    flat[(first + c) % m] = true;
                }
            }
        }
        self.flat_folds = flat;
    }

    /// Column `j` of the lip's inner loop is folded onto a corner it shares
    /// with a neighbouring column.
    fn shares_inner_rim(&self, j: u32) -> bool {
        let (last, m) = (self.nt, self.m);
        let corner = self.inner(last, j);
        corner == self.inner(last, j + 1) || corner == self.inner(last, j + m - 1)
    }

    /// Point `k` across the lip's band of column `j`: the outer loop at
    /// 0, the bead's points from 1 to [`lip::BEAD_POINTS`], the inner loop
    /// after them (`base` the first bead vertex).
    fn across_lip(&self, base: u32, j: u32, k: usize) -> u32 {
        let j = j % self.m;
        if k == 0 {
            self.outer(self.nt, j)
        } else if k > lip::BEAD_POINTS || self.folded_at_lip(j) {
            self.inner(self.nt, j)
        } else {
            base + j * lip::BEAD_POINTS as u32 + (k - 1) as u32
        }
    }

    /// The lip band's triangles between columns `j` and `j + 1` (`base`
    /// the first bead vertex), each quad split along its shorter diagonal
    /// as the walls' are (split one way only, the quads skewed where a
    /// fold's beads meet its corner creased at 55°).
    fn lip_band_between(&self, positions: &[DVec3], base: u32, j: u32, out: &mut Vec<[u32; 3]>) {
        for k in 0..=lip::BEAD_POINTS {
            let (a0, a1) = (self.across_lip(base, j, k), self.across_lip(base, j + 1, k));
            let (c0, c1) = (
                self.across_lip(base, j, k + 1),
                self.across_lip(base, j + 1, k + 1),
            );
            split_quad(positions, [a0, a1, c1, c0], out);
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
        let mut strips: Vec<Vec<[u32; 3]>> = (first..last)
            .into_par_iter()
            .map(|i| {
                let mut out = Vec::with_capacity(2 * m as usize);
                for j in 0..m {
                    let (a, b) = (self.outer(i, j), self.outer(i, j + 1));
                    let (c, d) = (self.outer(i + 1, j + 1), self.outer(i + 1, j));
                    split_quad(positions, [a, b, c, d], &mut out);
                }
                if self.has_inner(i) {
                    for j in 0..m {
                        let (a, b) = (self.inner(i, j), self.inner(i, j + 1));
                        let (c, d) = (self.inner(i + 1, j + 1), self.inner(i + 1, j));
                        // Reversed: the inner wall faces the cavity.
                        split_quad(positions, [a, d, c, b], &mut out);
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
            // The apex's dome (facing back), or a cut's flat fan.
            let rim: Vec<u32> = (0..m).map(|j| self.outer(first, j)).collect();
            let dome = self
                .apex_dome
                .filter(|_| first == 0)
                .map(|d| (d, lip::APEX_DOME_RINGS as u32));
            cap_over_rings(rim, dome, c, true, &mut ends);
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
        let bead = self.lip_bead.filter(|_| last == self.nt);
        if let Some(b) = bead {
            for j in 0..m {
                self.lip_band_between(positions, b, j, &mut ends);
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
                // The lip's cap (facing on), or a cut's flat fan.
                let rim: Vec<u32> = (0..m).map(|j| self.outer(last, j)).collect();
                let dome = self
                    .lip_dome
                    .filter(|_| last == self.nt)
                    .map(|d| (d, lip_dome::LIP_DOME_RINGS as u32));
                cap_over_rings(rim, dome, c, false, &mut ends);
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

/// Closes the loop `rim` at the vertex `centre`: strips from the rim ring by
/// ring over `rings` (the first ring's index and how many, each as long as
/// the rim), then a fan. Facing on along growth (the lip), or back (the
/// apex).
fn cap_over_rings(
    rim: Vec<u32>,
    rings: Option<(u32, u32)>,
    centre: u32,
    facing_back: bool,
    out: &mut Vec<[u32; 3]>,
) {
    let m = rim.len();
    let mut put = |[a, b, c]: [u32; 3]| push(out, if facing_back { [a, c, b] } else { [a, b, c] });
    let mut from = rim;
    if let Some((first, count)) = rings {
        for r in 0..count {
            let ring: Vec<u32> = (0..m as u32).map(|j| first + r * m as u32 + j).collect();
            for j in 0..m {
                let k = (j + 1) % m;
                put([ring[j], from[j], from[k]]);
                put([ring[j], from[k], ring[k]]);
            }
            from = ring;
        }
    }
    for j in 0..m {
        put([centre, from[j], from[(j + 1) % m]]);
    }
}

/// Splits the quad `a b c d` (in order round it) into two triangles along
/// its shorter diagonal.
fn split_quad(positions: &[DVec3], [a, b, c, d]: [u32; 4], out: &mut Vec<[u32; 3]>) {
    let p = |k: u32| positions[k as usize];
    if p(a).distance_squared(p(c)) <= p(b).distance_squared(p(d)) {
        push(out, [a, b, c]);
        push(out, [a, c, d]);
    } else {
        push(out, [a, b, d]);
        push(out, [b, c, d]);
    }
}

/// Pushes a triangle unless collapsed vertices made it degenerate.
fn push(out: &mut Vec<[u32; 3]>, t: [u32; 3]) {
    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
        out.push(t);
    }
}
