//! The motion tree and its equivalence classes Γ<z, r>, in caller storage.
//!
//! Vertices live in one array; each class keeps its vertices as a singly linked list
//! through that array (`next_in_class`), so adding a vertex is O(1) and the nearest
//! vertex of a class is a scan of its (small) list. The abstraction's `slot` array maps
//! an abstract state to its class index.
//!
//! Class selection weight: `w = 1 / ((1 + (h - h_min) / ell)^greed * (1 + sel))`, with
//! `h` the class's heuristic (metres), `h_min` the least over all classes so far, `ell`
//! the mean roadmap edge length (so `(h - h_min) / ell` counts regions behind the
//! frontier), `greed` from the settings and `sel` the times the class was selected
//! (plus penalties for failed extensions). Classes nearer the goal are preferred
//! polynomially, by how far they are behind the frontier (an absolute `h / ell` would
//! make all classes weigh nearly the same far from the goal); repeated selection of a class that does not make progress lets the
//! others take over (as Plaku's selection-penalty scheme).
//!
//! The weights are summed in a Fenwick tree stored in the classes themselves (`fen`),
//! so selecting, adding and charging a class cost O(log classes), not a scan of all.

use crate::decomposition::RegionId;
use crate::dfa::StateId;
use crate::vehicle::{Fix, VehicleState};

use super::abstraction::{Abstraction, Capacity};

/// No vertex / no class.
pub const NONE: u32 = u32::MAX;

/// A motion-tree vertex: a state reached by steering from `parent` toward `target_m`
/// for `steps` propagation steps at `speed_mps`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vertex {
    pub state: VehicleState,
    pub target_m: [f32; 2],
    pub speed_mps: f32,
    pub parent: u32,
    pub next_in_class: u32,
    pub steps: u16,
    /// DFA state of the path to this vertex.
    pub z: StateId,
    pub region: RegionId,
    /// The vehicle has been inside its altitude band (the launch dive is over).
    pub band_reached: bool,
    /// Energy of the path from the root to this vertex (the power model), J.
    pub energy_j: f32,
    /// The GPS-fix accounting at `state`.
    pub fix: Fix,
    /// The task accounting at `state`.
    pub task: crate::world::Task,
    /// The edge into this vertex is (part of) a surfacing.
    pub surface: bool,
}

impl Vertex {
    /// All zeros (the `Default`), usable in a `static`.
    pub const ZERO: Vertex = Vertex {
        state: VehicleState::ZERO,
        target_m: [0.0; 2],
        speed_mps: 0.0,
        parent: 0,
        next_in_class: 0,
        steps: 0,
        z: 0,
        region: 0,
        band_reached: false,
        energy_j: 0.0,
        fix: Fix::FRESH,
        task: crate::world::Task::OUTSIDE,
        surface: false,
    };
}

/// An equivalence class: the vertices with the same <z, r>.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Class {
    /// Abstract state id `z * num_regions + r`.
    pub id: u32,
    pub head: u32,
    pub count: u32,
    /// Selections plus failure penalties.
    pub sel: u32,
    /// `1 / (1 + (h - h_min) / ell)^greed`, updated when `h_min` drops.
    pub base_weight: f32,
    /// The class's heuristic.
    pub h: f32,
    /// Fenwick node (1-based `i` = index + 1): the weights of classes
    /// `i - lowbit(i) .. i` (0-based, end exclusive).
    pub fen: f64,
}

impl Class {
    /// All zeros (the `Default`), usable in a `static`.
    pub const ZERO: Class = Class {
        id: 0,
        head: 0,
        count: 0,
        sel: 0,
        base_weight: 0.0,
        h: 0.0,
        fen: 0.0,
    };
}

impl Class {
    #[inline]
    fn weight(&self) -> f32 {
        self.base_weight / (1.0 + self.sel as f32)
    }
}

/// The tree over caller storage.
#[derive(Debug)]
pub struct Tree<'s> {
    pub vertices: &'s mut [Vertex],
    pub len: usize,
    pub classes: &'s mut [Class],
    pub num_classes: usize,
    /// Heuristic unit (mean roadmap edge length) and exponent of the class weight.
    pub ell: f32,
    pub greed: f32,
    /// Least finite heuristic over the classes.
    pub h_min: f32,
}

impl<'s> Tree<'s> {
    pub fn new(vertices: &'s mut [Vertex], classes: &'s mut [Class], ell: f32, greed: f32) -> Self {
        Tree {
            vertices,
            len: 0,
            classes,
            num_classes: 0,
            ell,
            greed,
            h_min: f32::INFINITY,
        }
    }

    #[inline]
    pub fn vertex(&self, v: u32) -> Option<&Vertex> {
        self.vertices.get(..self.len)?.get(v as usize)
    }

    /// The class of abstract state `a`, if the tree has one. `slot[a]` names it only
    /// when that class exists and records `a` back (a sparse set): the slots need no
    /// clearing between searches, so a re-plan starts without an O(abstract states)
    /// pass.
    #[inline]
    pub fn class_of(&self, abs: &Abstraction<'_>, a: usize) -> Option<usize> {
        let i = abs.slot_of(a, |c| self.names(c, a))?;
        let c = *abs.slot.get(i)? as usize;
        let class = self.classes.get(..self.num_classes)?.get(c)?;
        (class.id == a as u32).then_some(c)
    }

    /// Whether class index `c` is abstract state `a`'s class.
    #[inline]
    fn names(&self, c: u32, a: usize) -> bool {
        self.classes
            .get(..self.num_classes)
            .and_then(|cs| cs.get(c as usize))
            .is_some_and(|x| x.id == a as u32)
    }

    /// Adds `vert` and files it in its class; returns its id.
    pub fn add(&mut self, abs: &mut Abstraction<'_>, vert: Vertex) -> Result<u32, Capacity> {
        let h = abs.h(vert.z, vert.region);
        self.add_with(abs, vert, h)
    }

    /// [`Tree::add`], with `h` the heuristic at the vertex's abstract state (read
    /// only when the vertex opens a class).
    pub fn add_with(
        &mut self,
        abs: &mut Abstraction<'_>,
        mut vert: Vertex,
        h: f32,
    ) -> Result<u32, Capacity> {
        let a = abs.id(vert.z, vert.region);
        let capacity = if abs.tour.is_some() {
            Capacity::Classes
        } else {
            Capacity::AbstractStates
        };
        let i = abs.slot_of(a, |c| self.names(c, a)).ok_or(capacity)?;
        let slot = abs.slot.get_mut(i).ok_or(capacity)?;
        let id = self.len as u32;
        let known = self
            .classes
            .get(..self.num_classes)
            .and_then(|cs| cs.get(*slot as usize))
            .is_some_and(|c| c.id == a as u32);
        let c = if !known {
            let c = self.num_classes;
            if c >= self.classes.len() {
                return Err(Capacity::Classes);
            }
            if self.len >= self.vertices.len() {
                return Err(Capacity::TreeVertices);
            }
            if h < self.h_min {
                self.h_min = h;
                self.reweigh();
            }
            let base_weight = self.base_weight(h);
            let class = self.classes.get_mut(c).ok_or(Capacity::Classes)?;
            *class = Class {
                id: a as u32,
                head: NONE,
                count: 0,
                sel: 0,
                base_weight,
                h,
                fen: 0.0,
            };
            *slot = c as u32;
            self.fen_append(c, base_weight as f64);
            self.num_classes += 1;
            c
        } else {
            *slot as usize
        };
        let class = self.classes.get_mut(c).ok_or(Capacity::Classes)?;
        let dst = self
            .vertices
            .get_mut(self.len)
            .ok_or(Capacity::TreeVertices)?;
        vert.next_in_class = class.head;
        *dst = vert;
        class.head = id;
        class.count += 1;
        self.len += 1;
        Ok(id)
    }

    /// The class's vertex nearest `p` in (x, y).
    pub fn nearest_in_class(&self, c: usize, p: [f32; 2]) -> Option<u32> {
        let class = self.classes.get(c)?;
        let mut v = class.head;
        let mut best = (NONE, f32::INFINITY);
        let mut guard = self.len;
        while v != NONE && guard > 0 {
            let vert = self.vertex(v)?;
            let dx = vert.state.x_m - p[0];
            let dy = vert.state.y_m - p[1];
            let d = dx * dx + dy * dy;
            if d < best.1 {
                best = (v, d);
            }
            v = vert.next_in_class;
            guard -= 1;
        }
        (best.0 != NONE).then_some(best.0)
    }

    /// Picks a class with probability proportional to its weight; `u` in [0, 1).
    /// `None` when every class has infinite heuristic.
    pub fn select(&self, u: f32) -> Option<usize> {
        let n = self.num_classes;
        let fen = |i: usize| self.classes.get(i.wrapping_sub(1)).map_or(0.0, |c| c.fen);
        let mut total = 0.0f64;
        let mut i = n;
        while i > 0 {
            total += fen(i);
            i &= i - 1;
        }
        if total <= 0.0 || !total.is_finite() {
            return None;
        }
        // Descend: the largest prefix of classes whose weights sum to at most `x`.
        let mut x = u as f64 * total;
        let mut pos = 0usize;
        let mut step = if n == 0 {
            0
        } else {
            1usize << (usize::BITS - 1 - n.leading_zeros())
        };
        while step > 0 {
            let next = pos + step;
            if next <= n && fen(next) <= x {
                x -= fen(next);
                pos = next;
            }
            step >>= 1;
        }
        match self.classes.get(pos) {
            Some(c) if pos < n && c.weight() > 0.0 => Some(pos),
            // Rounding at the very end (or a zero weight): the last class with weight.
            _ => self
                .classes
                .get(..n)?
                .iter()
                .rposition(|c| c.weight() > 0.0),
        }
    }

    /// Charges class `c` for a selection (`penalty` extra for a failed extension).
    pub fn charge(&mut self, c: usize, penalty: u32) {
        let Some(cl) = self.classes.get_mut(c) else {
            return;
        };
        let before = cl.weight();
        cl.sel = cl.sel.saturating_add(1 + penalty);
        let delta = cl.weight() as f64 - before as f64;
        if delta != 0.0 {
            self.fen_add(c, delta);
        }
    }

    /// `1 / (1 + (h - h_min) / ell)^greed`; 0 for an infinite `h`.
    fn base_weight(&self, h: f32) -> f32 {
        if !h.is_finite() {
            return 0.0;
        }
        let x = 1.0 + (h - self.h_min).max(0.0) / self.ell;
        let g = self.greed;
        // Integer exponents (the default 4) by multiplication: reweighing is O(classes).
        if g == crate::math::floorf(g) && (1.0..=16.0).contains(&g) {
            let mut p = 1.0f32;
            for _ in 0..g as u32 {
                p *= x;
            }
            1.0 / p
        } else {
            1.0 / crate::math::powf(x, g)
        }
    }

    /// Recomputes every class's base weight for a new `h_min` and rebuilds the Fenwick
    /// tree in O(classes).
    fn reweigh(&mut self) {
        let n = self.num_classes;
        for c in 0..n {
            let Some(&cl) = self.classes.get(c) else {
                break;
            };
            let base_weight = self.base_weight(cl.h);
            if let Some(x) = self.classes.get_mut(c) {
                x.base_weight = base_weight;
                x.fen = x.weight() as f64;
            }
        }
        for i in 1..=n {
            let j = i + (i & i.wrapping_neg());
            let f = self.classes.get(i - 1).map_or(0.0, |x| x.fen);
            if j <= n
                && let Some(x) = self.classes.get_mut(j - 1)
            {
                x.fen += f;
            }
        }
    }

    /// Appends class `c` (= the current count) of weight `w` to the Fenwick tree.
    fn fen_append(&mut self, c: usize, w: f64) {
        let i = c + 1;
        let low = i & i.wrapping_neg();
        let mut sum = w;
        let mut k = 1;
        while k < low {
            sum += self.classes.get(i - k - 1).map_or(0.0, |x| x.fen);
            k <<= 1;
        }
        if let Some(x) = self.classes.get_mut(c) {
            x.fen = sum;
        }
    }

    /// Adds `delta` to class `c`'s weight in the Fenwick tree.
    fn fen_add(&mut self, c: usize, delta: f64) {
        let n = self.num_classes;
        let mut i = c + 1;
        while i <= n {
            if let Some(x) = self.classes.get_mut(i - 1) {
                x.fen += delta;
            }
            i += i & i.wrapping_neg();
        }
    }

    /// The class `(z, r)` of class index `c`.
    pub fn class_state(&self, abs: &Abstraction<'_>, c: usize) -> Option<(StateId, RegionId)> {
        let id = self.classes.get(c)?.id as usize;
        let nr = abs.num_regions.max(1);
        Some(((id / nr) as StateId, (id % nr) as RegionId))
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;
    use crate::decomposition::Decomposition;
    use crate::decomposition::tests::strip;
    use crate::dfa::Dfa;
    use crate::planner::TaskCosts;
    use crate::planner::abstraction::tests::{Owned, coverage2};

    #[test]
    fn classes_group_vertices_and_selection_prefers_low_h() {
        let mut db = [0u8; 1024];
        let n = strip(&mut db, &[0, 1, 0, 0, 0, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut o = Owned::new();
        let mut abs = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        abs.slot.fill(NONE);
        let mut vs = [Vertex::default(); 8];
        let mut cs = [Class::default(); 3];
        let mut t = Tree::new(&mut vs, &mut cs, 10.0, 4.0);
        let mk = |x: f32, z, region| Vertex {
            state: VehicleState {
                x_m: x,
                y_m: 5.0,
                ..Default::default()
            },
            z,
            region,
            parent: NONE,
            ..Default::default()
        };
        let a = t.add(&mut abs, mk(1.0, 0, 0)).unwrap();
        let b = t.add(&mut abs, mk(8.0, 0, 0)).unwrap();
        let c = t.add(&mut abs, mk(15.0, 1, 1)).unwrap();
        assert_eq!((a, b, c), (0, 1, 2));
        assert_eq!(t.num_classes, 2);
        assert_eq!(t.classes[0].count, 2);
        assert_eq!(t.nearest_in_class(0, [9.0, 5.0]), Some(1));
        assert_eq!(t.nearest_in_class(0, [0.0, 5.0]), Some(0));
        assert_eq!(t.class_state(&abs, 1), Some((1, 1)));
        // h(<0,0>) = 50, h(<1,1>) = 40 = h_min: with greed 4 and ell 10 the second
        // weighs (1 + 10 / 10)^4 = 16 times more; u near 1 picks it, u near 0 the first.
        assert_eq!(t.select(0.0), Some(0));
        assert_eq!(t.select(0.99), Some(1));
        let w0 = 1.0 / 2f32.powi(4);
        let w1 = 1.0;
        let split = w0 / (w0 + w1);
        assert_eq!(t.select(split - 0.01), Some(0));
        assert_eq!(t.select(split + 0.01), Some(1));
        // Selection penalties shift the split.
        t.charge(1, 9);
        let w1 = w1 / 11.0;
        let split = w0 / (w0 + w1);
        assert_eq!(t.select(split - 0.01), Some(0));
        assert_eq!(t.select(split + 0.01), Some(1));
        // A third class fits, a fourth does not.
        t.add(&mut abs, mk(25.0, 1, 2)).unwrap();
        assert_eq!(t.add(&mut abs, mk(35.0, 1, 3)), Err(Capacity::Classes));
        // Existing classes still take vertices until the vertex array is full.
        for _ in 0..4 {
            t.add(&mut abs, mk(2.0, 0, 0)).unwrap();
        }
        assert_eq!(t.add(&mut abs, mk(2.0, 0, 0)), Err(Capacity::TreeVertices));
        assert_eq!(t.classes[0].count, 6);
    }

    #[test]
    fn fenwick_selection_matches_a_linear_scan() {
        let mut db = [0u8; 1024];
        let n = strip(&mut db, &[0, 1, 0, 0, 0, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut o = Owned::new();
        let mut abs = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        abs.slot.fill(NONE);
        let mut vs = [Vertex::default(); 64];
        let mut cs = [Class::default(); 32];
        let mut t = Tree::new(&mut vs, &mut cs, 10.0, 2.0);
        let linear = |t: &Tree<'_>, u: f32| -> Option<usize> {
            let w: std::vec::Vec<f64> = t.classes[..t.num_classes]
                .iter()
                .map(|c| c.weight() as f64)
                .collect();
            let total: f64 = w.iter().sum();
            let mut x = u as f64 * total;
            for (i, wi) in w.iter().enumerate() {
                if *wi > 0.0 {
                    if x < *wi {
                        return Some(i);
                    }
                    x -= wi;
                }
            }
            None
        };
        let mut k = 0u32;
        for z in 0..4u16 {
            for r in 0..6u16 {
                t.add(
                    &mut abs,
                    Vertex {
                        z,
                        region: r,
                        parent: NONE,
                        ..Default::default()
                    },
                )
                .unwrap();
                // Charge a pseudo-random earlier class after every add.
                k = k.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                t.charge((k >> 8) as usize % t.num_classes, k % 3);
                for q in 0..50 {
                    let u = (q as f32 + 0.37) / 50.0;
                    assert_eq!(
                        t.select(u),
                        linear(&t, u),
                        "{} classes, u {u}",
                        t.num_classes
                    );
                }
            }
        }
        assert_eq!(t.num_classes, 24);
    }
}
