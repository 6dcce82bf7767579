//! Cellular automata: Wolfram's elementary rules 0–255 and k-colour
//! totalistic rules, optionally box-smoothed for display.

use super::engine::{Engine, stream};
use super::rng::Rng;
use super::spec::{
    Boundary, CaInit, Elementary as ElementarySpec, MultiState as MultiSpec, PatternSpec,
};

/// One row update of an elementary automaton: cell i becomes bit
/// (4·left + 2·centre + right) of `rule`.
pub fn elementary_step(rule: u8, row: &[u8], out: &mut [u8], boundary: Boundary) {
    let n = row.len();
    for i in 0..n {
        let (l, r) = neighbours(row, i, boundary);
        let idx = (l << 2) | (row[i] << 1) | r;
        out[i] = (rule >> idx) & 1;
    }
}

/// One row update of a k-colour totalistic automaton: cell i becomes digit
/// number (left + centre + right) of `code` in base k.
pub fn totalistic_step(k: u32, code: u64, row: &[u8], out: &mut [u8], boundary: Boundary) {
    let n = row.len();
    for i in 0..n {
        let (l, r) = neighbours(row, i, boundary);
        let sum = (l + row[i] + r) as u32;
        out[i] = ((code / (k as u64).pow(sum)) % k as u64) as u8;
    }
}

fn neighbours(row: &[u8], i: usize, boundary: Boundary) -> (u8, u8) {
    let n = row.len();
    match boundary {
        // Outside the aperture is dead.
        Boundary::ZeroFlux => (
            if i == 0 { 0 } else { row[i - 1] },
            if i + 1 == n { 0 } else { row[i + 1] },
        ),
        Boundary::Periodic => (row[(i + n - 1) % n], row[(i + 1) % n]),
    }
}

fn initial(init: CaInit, n: usize, states: u32, density: f64, seed: u64) -> Vec<u8> {
    match init {
        CaInit::Single => {
            let mut v = vec![0u8; n];
            v[n / 2] = 1;
            v
        }
        CaInit::Random => {
            let mut rng = Rng::stream(seed, stream::INIT);
            (0..n)
                .map(|_| {
                    if states == 2 {
                        u8::from(rng.uniform() < density)
                    } else {
                        rng.below(states as usize) as u8
                    }
                })
                .collect()
        }
    }
}

/// Values state/(k−1), box-averaged over ±`smooth` cells.
fn emit_smoothed(row: &[u8], states: u32, smooth: usize, out: &mut Vec<f64>) {
    let scale = 1.0 / (states - 1) as f64;
    if smooth == 0 {
        out.extend(row.iter().map(|&s| s as f64 * scale));
        return;
    }
    let n = row.len();
    for i in 0..n {
        let lo = i.saturating_sub(smooth);
        let hi = (i + smooth).min(n - 1);
        let sum: u32 = row[lo..=hi].iter().map(|&s| s as u32).sum();
        out.push(sum as f64 * scale / (hi - lo + 1) as f64);
    }
}

fn resize_states(row: &mut Vec<u8>, n: usize, rng: &mut Rng) {
    while row.len() < n {
        let p = rng.below(row.len() + 1);
        let v = row.get(p).or(row.last()).copied().unwrap_or(0);
        row.insert(p, v);
    }
    while row.len() > n && row.len() > 1 {
        let p = rng.below(row.len());
        row.remove(p);
    }
}

pub(crate) struct Elementary {
    row: Vec<u8>,
    next: Vec<u8>,
    rule: u8,
    smooth: usize,
    boundary: Boundary,
}

impl Elementary {
    pub(crate) fn new(m: &ElementarySpec, spec: &PatternSpec, n: usize, seed: u64) -> Self {
        Elementary {
            row: initial(m.init, n, 2, m.density, seed),
            next: vec![0; n],
            rule: m.rule as u8,
            smooth: m.smooth,
            boundary: spec.boundary,
        }
    }
}

impl Engine for Elementary {
    fn len(&self) -> usize {
        self.row.len()
    }
    fn advance(&mut self, steps: usize) {
        for _ in 0..steps {
            elementary_step(self.rule, &self.row, &mut self.next, self.boundary);
            std::mem::swap(&mut self.row, &mut self.next);
        }
    }
    fn emit(&self, _species: usize, out: &mut Vec<f64>) {
        emit_smoothed(&self.row, 2, self.smooth, out);
    }
    fn resize(&mut self, n: usize, rng: &mut Rng) {
        resize_states(&mut self.row, n.max(1), rng);
        self.next.resize(self.row.len(), 0);
    }
}

pub(crate) struct MultiState {
    row: Vec<u8>,
    next: Vec<u8>,
    k: u32,
    code: u64,
    smooth: usize,
    boundary: Boundary,
}

impl MultiState {
    pub(crate) fn new(m: &MultiSpec, spec: &PatternSpec, n: usize, seed: u64) -> Self {
        MultiState {
            row: initial(m.init, n, m.colours, 0.5, seed),
            next: vec![0; n],
            k: m.colours,
            code: m.code,
            smooth: m.smooth,
            boundary: spec.boundary,
        }
    }
}

impl Engine for MultiState {
    fn len(&self) -> usize {
        self.row.len()
    }
    fn advance(&mut self, steps: usize) {
        for _ in 0..steps {
            totalistic_step(self.k, self.code, &self.row, &mut self.next, self.boundary);
            std::mem::swap(&mut self.row, &mut self.next);
        }
    }
    fn emit(&self, _species: usize, out: &mut Vec<f64>) {
        emit_smoothed(&self.row, self.k, self.smooth, out);
    }
    fn resize(&mut self, n: usize, rng: &mut Rng) {
        resize_states(&mut self.row, n.max(1), rng);
        self.next.resize(self.row.len(), 0);
    }
}
