//! Distances from every region to every area, and a tour bound over the areas still
//! to visit: the heuristic of a compositional mission, which cannot enumerate the
//! product of its parts' states with the regions.
//!
//! One Dijkstra per area over the decomposition, from the regions a path can be in
//! that area through ([`Decomposition::reach`]), gives `dist(i, r)`: n runs, n x R
//! values, in caller storage. The distance between two areas is the least `dist(i, r)`
//! over area `j`'s regions. From region `r` with the areas `open` still to visit, an
//! open tour must first reach one of them and then join them all, so it is at least
//! the nearest open area plus a minimum spanning tree over the open areas
//! ([`AreaDistances::tour_bound`]), up to the roadmap's approximation of the sea.

use crate::capacity::{Capacity, MAX_AREAS};
use crate::decomposition::{Decomposition, RegionId};
use crate::dfa::Label;

use super::abstraction::{Heap, NOT_QUEUED};

/// Storage for [`AreaDistances::build`], handed in by the caller: the distances for
/// the life `'s` of the result, the Dijkstra scratch only for the build (`'q`).
#[derive(Debug)]
pub struct AreaDistanceStorage<'s, 'q> {
    /// `dist(i, r)` at `i * regions + r`: areas x regions.
    pub dist_m: &'s mut [f32],
    /// Area to area, `i * areas + j`: areas x areas.
    pub between_m: &'s mut [f32],
    /// Dijkstra's heap positions and heap: regions each.
    pub pos: &'q mut [u32],
    pub heap: &'q mut [u32],
}

/// Region-to-area distances over a decomposition.
#[derive(Debug)]
pub struct AreaDistances<'s> {
    areas: usize,
    regions: usize,
    dist_m: &'s [f32],
    between_m: &'s [f32],
}

impl<'s> AreaDistances<'s> {
    /// Runs one Dijkstra per area `0..areas`. An area no region reaches is infinitely
    /// far from everywhere.
    pub fn build(
        dec: &Decomposition<'_>,
        areas: usize,
        st: AreaDistanceStorage<'s, '_>,
    ) -> Result<Self, Capacity> {
        let regions = dec.num_regions();
        if areas > MAX_AREAS {
            return Err(Capacity::Areas);
        }
        let AreaDistanceStorage {
            dist_m,
            between_m,
            pos,
            heap,
        } = st;
        let dist_m = dist_m
            .get_mut(..areas * regions)
            .ok_or(Capacity::AbstractStates)?;
        let between_m = between_m
            .get_mut(..areas * areas)
            .ok_or(Capacity::AbstractStates)?;
        let pos = pos.get_mut(..regions).ok_or(Capacity::Regions)?;
        let heap = heap.get_mut(..regions).ok_or(Capacity::Regions)?;
        for (i, key) in dist_m.chunks_exact_mut(regions.max(1)).enumerate() {
            key.fill(f32::INFINITY);
            pos.fill(NOT_QUEUED);
            let mut q = Heap::new(heap, pos, key);
            for r in 0..regions {
                if dec.reach(r as RegionId).is_some_and(|l| l >> i & 1 == 1) {
                    q.push_or_decrease(r, 0.0);
                }
            }
            while let Some(r) = q.pop() {
                let d = q.key_of(r);
                for (n, len_m) in dec.neighbors(r as RegionId) {
                    q.push_or_decrease(n as usize, d + len_m);
                }
            }
        }
        for i in 0..areas {
            for j in 0..areas {
                let d = if i == j {
                    0.0
                } else {
                    (0..regions)
                        .filter(|&r| dec.reach(r as RegionId).is_some_and(|l| l >> j & 1 == 1))
                        .map(|r| {
                            dist_m
                                .get(i * regions + r)
                                .copied()
                                .unwrap_or(f32::INFINITY)
                        })
                        .fold(f32::INFINITY, f32::min)
                };
                if let Some(x) = between_m.get_mut(i * areas + j) {
                    *x = d;
                }
            }
        }
        Ok(AreaDistances {
            areas,
            regions,
            dist_m,
            between_m,
        })
    }

    /// The distances a [`AreaDistances::build`] over the same `dec` and `areas` left
    /// in `st`, read as they are: a resumed search's guide, without the n searches.
    pub fn resume(
        dec: &Decomposition<'_>,
        areas: usize,
        st: AreaDistanceStorage<'s, '_>,
    ) -> Result<Self, Capacity> {
        let regions = dec.num_regions();
        if areas > MAX_AREAS {
            return Err(Capacity::Areas);
        }
        let dist_m = st
            .dist_m
            .get(..areas * regions)
            .ok_or(Capacity::AbstractStates)?;
        let between_m = st
            .between_m
            .get(..areas * areas)
            .ok_or(Capacity::AbstractStates)?;
        Ok(AreaDistances {
            areas,
            regions,
            dist_m,
            between_m,
        })
    }

    pub fn areas(&self) -> usize {
        self.areas
    }

    /// Roadmap distance from region `r` to area `i`, metres.
    #[inline]
    pub fn to_area(&self, i: usize, r: RegionId) -> f32 {
        if i >= self.areas || r as usize >= self.regions {
            return f32::INFINITY;
        }
        self.dist_m
            .get(i * self.regions + r as usize)
            .copied()
            .unwrap_or(f32::INFINITY)
    }

    /// Roadmap distance from area `i` to area `j`, metres.
    #[inline]
    pub fn between(&self, i: usize, j: usize) -> f32 {
        if i >= self.areas || j >= self.areas {
            return f32::INFINITY;
        }
        self.between_m
            .get(i * self.areas + j)
            .copied()
            .unwrap_or(f32::INFINITY)
    }

    /// The neighbour of `r` one edge closer to area `i`, `None` inside it or where it
    /// is unreachable: following it is a shortest roadmap path there.
    pub fn toward(&self, dec: &Decomposition<'_>, i: usize, r: RegionId) -> Option<RegionId> {
        let here = self.to_area(i, r);
        if here <= 0.0 || !here.is_finite() {
            return None;
        }
        dec.neighbors(r)
            .map(|(n, len_m)| (n, self.to_area(i, n) + len_m))
            .filter(|(_, d)| d.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(n, _)| n)
    }

    /// A bound on an open tour from `r` through every area in `open` (bit `i` = area
    /// `i`): the nearest open area plus a minimum spanning tree over the open areas
    /// (Prim's, O(k^2) for k open areas). 0 when nothing is open; infinite when an
    /// open area cannot be reached.
    pub fn tour_bound(&self, r: RegionId, open: Label) -> f32 {
        let open = open & mask(self.areas);
        if open == 0 {
            return 0.0;
        }
        let nearest = bits(open)
            .map(|i| self.to_area(i, r))
            .fold(f32::INFINITY, f32::min);
        nearest + self.spanning_tree(open)
    }

    /// The weight of a minimum spanning tree over the areas in `open`.
    pub fn spanning_tree(&self, open: Label) -> f32 {
        let open = open & mask(self.areas);
        let Some(first) = bits(open).next() else {
            return 0.0;
        };
        // Best connection of each area not yet in the tree.
        let mut best = [f32::INFINITY; MAX_AREAS];
        let mut outside = open & !(1u64 << first);
        for j in bits(outside) {
            if let Some(b) = best.get_mut(j) {
                *b = self.between(first, j).min(self.between(j, first));
            }
        }
        let mut total = 0.0f32;
        while outside != 0 {
            let Some(next) = bits(outside).min_by(|&a, &b| {
                let ka = best.get(a).copied().unwrap_or(f32::INFINITY);
                let kb = best.get(b).copied().unwrap_or(f32::INFINITY);
                ka.total_cmp(&kb)
            }) else {
                break;
            };
            total += best.get(next).copied().unwrap_or(f32::INFINITY);
            outside &= !(1u64 << next);
            for j in bits(outside) {
                let d = self.between(next, j).min(self.between(j, next));
                if let Some(b) = best.get_mut(j)
                    && d < *b
                {
                    *b = d;
                }
            }
        }
        total
    }
}

fn mask(n: usize) -> Label {
    if n >= 64 { u64::MAX } else { (1u64 << n) - 1 }
}

/// The set bits of `m`, lowest first.
fn bits(mut m: Label) -> impl Iterator<Item = usize> {
    core::iter::from_fn(move || {
        (m != 0).then(|| {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            i
        })
    })
}

#[cfg(test)]
mod tests {
    extern crate std;
    use std::vec;
    use std::vec::Vec;

    use super::*;
    use crate::decomposition::tests::strip;

    fn build(dec: &Decomposition<'_>, areas: usize) -> (Vec<f32>, Vec<f32>) {
        let r = dec.num_regions();
        let (mut d, mut b) = (vec![0.0; areas * r], vec![0.0; areas * areas]);
        let (mut pos, mut heap) = (vec![0; r], vec![0; r]);
        AreaDistances::build(
            dec,
            areas,
            AreaDistanceStorage {
                dist_m: &mut d,
                between_m: &mut b,
                pos: &mut pos,
                heap: &mut heap,
            },
        )
        .unwrap();
        (d, b)
    }

    /// Brute force: every open tour over the open areas' orders, each leg the area
    /// distance, the first from `r`.
    fn best_tour(ad: &AreaDistances<'_>, r: RegionId, open: &[usize]) -> f32 {
        fn go(ad: &AreaDistances<'_>, at: usize, rest: &mut Vec<usize>) -> f32 {
            if rest.is_empty() {
                return 0.0;
            }
            let mut best = f32::INFINITY;
            for k in 0..rest.len() {
                let j = rest.remove(k);
                best = best.min(ad.between(at, j) + go(ad, j, rest));
                rest.insert(k, j);
            }
            best
        }
        let mut best = f32::INFINITY;
        for (k, &i) in open.iter().enumerate() {
            let mut rest: Vec<usize> = open.to_vec();
            rest.remove(k);
            best = best.min(ad.to_area(i, r) + go(ad, i, &mut rest));
        }
        best
    }

    #[test]
    fn distances_follow_the_roadmap_and_bound_every_tour() {
        // Regions 0..12 on a line, 10 m apart; area i covers region 3 * i + 1.
        let mut labels = [0u64; 12];
        for i in 0..4 {
            labels[3 * i + 1] = 1 << i;
        }
        let areas = 4;
        let mut bytes = [0u8; 4096];
        let n = strip(&mut bytes, &labels);
        let dec = Decomposition::decode(&bytes[..n]).unwrap();
        let (d, b) = build(&dec, areas);
        let ad = AreaDistances {
            areas,
            regions: 12,
            dist_m: &d,
            between_m: &b,
        };
        assert_eq!(ad.to_area(0, 1), 0.0);
        assert_eq!(ad.to_area(0, 5), 40.0);
        assert_eq!(ad.to_area(3, 0), 100.0);
        assert_eq!(ad.between(0, 2), 60.0);
        assert_eq!(ad.toward(&dec, 0, 5), Some(4));
        assert_eq!(ad.toward(&dec, 0, 1), None);
        // On a line the nearest-plus-tree bound is exact from an end: 10 + 90.
        assert_eq!(ad.tour_bound(0, 0b1111), 100.0);
        for r in 0..12u16 {
            for open in 1u64..16 {
                let set: Vec<usize> = (0..4).filter(|i| open >> i & 1 == 1).collect();
                let bound = ad.tour_bound(r, open);
                let best = best_tour(&ad, r, &set);
                assert!(
                    bound <= best + 1e-3,
                    "r {r} open {open:b}: {bound} > {best}"
                );
            }
        }
        assert_eq!(ad.tour_bound(3, 0), 0.0);
    }
}
