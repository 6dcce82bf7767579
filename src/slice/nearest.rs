//! Greedy nearest-first order of open paths, with the endpoints in a
//! uniform grid: each pick looks at the rings of cells around the nozzle
//! until no unvisited cell can hold anything nearer, instead of at every
//! remaining path. The order is exactly the quadratic scan's: the smallest
//! squared distance, then the lowest index, then the path's start before
//! its end.

use super::poly::{Path, Point};

/// Endpoints per cell on average when the grid is built.
const ENDPOINTS_PER_CELL: f64 = 2.0;
/// The grid is rebuilt from the remaining paths when fewer than this share
/// of the endpoints it was built with are left (so far-apart leftovers do
/// not make each search walk many empty cells).
const REBUILD_SHARE: usize = 4;

fn d2(a: Point, b: Point) -> i64 {
    let dx = i64::from(a.x) - i64::from(b.x);
    let dy = i64::from(a.y) - i64::from(b.y);
    dx * dx + dy * dy
}

/// The endpoints of the live paths, bucketed by cell.
struct Grid {
    x0: i64,
    y0: i64,
    cell: i64,
    nx: i64,
    ny: i64,
    /// Per cell: (path, whether the endpoint is its end).
    cells: Vec<Vec<(u32, bool)>>,
    built_with: usize,
}

impl Grid {
    fn build(ends: &[[Point; 2]], alive: &[bool]) -> Grid {
        let live: Vec<usize> = (0..ends.len()).filter(|&i| alive[i]).collect();
        let (mut lo, mut hi) = ((i64::MAX, i64::MAX), (i64::MIN, i64::MIN));
        for &i in &live {
            for p in ends[i] {
                lo = (lo.0.min(p.x.into()), lo.1.min(p.y.into()));
                hi = (hi.0.max(p.x.into()), hi.1.max(p.y.into()));
            }
        }
        let n = 2 * live.len();
        let (w, h) = ((hi.0 - lo.0).max(1), (hi.1 - lo.1).max(1));
        // Square cells, about ENDPOINTS_PER_CELL endpoints each on average;
        // no narrower than the longer side over the wanted count, so a
        // long thin spread cannot ask for more than 3× that many cells.
        let cells_wanted = (n as f64 / ENDPOINTS_PER_CELL).max(1.0);
        let by_area = ((w as f64) * (h as f64) / cells_wanted).sqrt();
        let by_side = w.max(h) as f64 / cells_wanted;
        let cell = (by_area.max(by_side).ceil() as i64).max(1);
        let (nx, ny) = (w / cell + 1, h / cell + 1);
        let mut cells = vec![Vec::new(); (nx * ny) as usize];
        for &i in &live {
            for (k, p) in ends[i].iter().enumerate() {
                let (cx, cy) = (
                    (i64::from(p.x) - lo.0) / cell,
                    (i64::from(p.y) - lo.1) / cell,
                );
                cells[(cy * nx + cx) as usize].push((i as u32, k == 1));
            }
        }
        Grid {
            x0: lo.0,
            y0: lo.1,
            cell,
            nx,
            ny,
            cells,
            built_with: n,
        }
    }

    /// The nearest live endpoint to `at`: (squared distance, path, is end).
    fn nearest(
        &self,
        at: Point,
        ends: &[[Point; 2]],
        alive: &[bool],
    ) -> Option<(i64, usize, bool)> {
        let cx = ((i64::from(at.x) - self.x0) / self.cell).clamp(0, self.nx - 1);
        let cy = ((i64::from(at.y) - self.y0) / self.cell).clamp(0, self.ny - 1);
        let mut best: Option<(i64, usize, bool)> = None;
        let max_ring = self.nx.max(self.ny);
        for r in 0..=max_ring {
            let mut visit = |x: i64, y: i64| {
                if x < 0 || y < 0 || x >= self.nx || y >= self.ny {
                    return;
                }
                for &(i, end) in &self.cells[(y * self.nx + x) as usize] {
                    let i = i as usize;
                    if !alive[i] {
                        continue;
                    }
                    let cand = (d2(at, ends[i][usize::from(end)]), i, end);
                    if best.is_none_or(|b| cand < b) {
                        best = Some(cand);
                    }
                }
            };
            if r == 0 {
                visit(cx, cy);
            } else {
                for x in cx - r..=cx + r {
                    visit(x, cy - r);
                    visit(x, cy + r);
                }
                for y in cy - r + 1..cy + r {
                    visit(cx - r, y);
                    visit(cx + r, y);
                }
            }
            // Everything in rings beyond r is more than r cells away.
            if let Some(b) = best
                && b.0 <= (r * self.cell) * (r * self.cell)
            {
                break;
            }
        }
        best
    }
}

/// The paths in greedy nearest-first order from `*at`, each reversed when
/// its end is the nearer; `*at` ends where the last one ends.
pub fn nearest_first(paths: Vec<Path>, at: &mut Point) -> Vec<Path> {
    let ends: Vec<[Point; 2]> = paths.iter().map(|p| [p[0], p[p.len() - 1]]).collect();
    let mut alive = vec![true; paths.len()];
    let mut left = paths.len();
    let mut slots: Vec<Option<Path>> = paths.into_iter().map(Some).collect();
    let mut out = Vec::with_capacity(left);
    let mut grid = Grid::build(&ends, &alive);
    while left > 0 {
        if REBUILD_SHARE * 2 * left < grid.built_with {
            grid = Grid::build(&ends, &alive);
        }
        let Some((_, i, reversed)) = grid.nearest(*at, &ends, &alive) else {
            break;
        };
        alive[i] = false;
        left -= 1;
        let Some(mut p) = slots[i].take() else { break };
        if reversed {
            p.reverse();
        }
        *at = p[p.len() - 1];
        out.push(p);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quadratic scan the grid replaces.
    fn scan(paths: Vec<Path>, at: &mut Point) -> Vec<Path> {
        let mut left: Vec<Option<Path>> = paths.into_iter().map(Some).collect();
        let mut out = Vec::new();
        for _ in 0..left.len() {
            let mut best = (i64::MAX, 0, false);
            for (i, p) in left.iter().enumerate() {
                let Some(p) = p else { continue };
                let (s, e) = (d2(*at, p[0]), d2(*at, p[p.len() - 1]));
                if s < best.0 {
                    best = (s, i, false);
                }
                if e < best.0 {
                    best = (e, i, true);
                }
            }
            let mut p = left[best.1].take().unwrap();
            if best.2 {
                p.reverse();
            }
            *at = p[p.len() - 1];
            out.push(p);
        }
        out
    }

    #[test]
    fn a_long_thin_spread_gets_few_cells() {
        let paths: Vec<Path> = (0..1000)
            .map(|k| vec![Point::new(k * 2500, 0), Point::new(k * 2500 + 1, 1)])
            .collect();
        let ends: Vec<[Point; 2]> = paths.iter().map(|p| [p[0], p[p.len() - 1]]).collect();
        let grid = Grid::build(&ends, &vec![true; paths.len()]);
        assert!(
            grid.cells.len() <= 3 * 1000 + 1,
            "{} cells",
            grid.cells.len()
        );
        let mut at = Point::new(0, 0);
        assert_eq!(nearest_first(paths, &mut at).len(), 1000);
    }

    #[test]
    fn the_grid_picks_exactly_what_the_scan_picks() {
        // A deterministic scatter with clusters, ties (a lattice) and far
        // outliers.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = |m: i32| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % m as u64) as i32
        };
        let mut paths: Vec<Path> = Vec::new();
        for k in 0..3000 {
            let (x, y) = match k % 3 {
                0 => (next(1000), next(1000)),
                1 => (10 * (k % 40), 10 * (k / 40)),
                _ => (next(200_000) - 100_000, next(50)),
            };
            let len = 1 + next(300);
            paths.push(vec![Point::new(x, y), Point::new(x + len, y + next(7))]);
        }
        let (mut a, mut b) = (Point::new(5, 5), Point::new(5, 5));
        let fast = nearest_first(paths.clone(), &mut a);
        let slow = scan(paths, &mut b);
        assert_eq!(fast, slow);
        assert_eq!(a, b);
    }
}
