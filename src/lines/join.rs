//! Joining tracked chains through the junctions they meet at, by good
//! continuation: the two branches of a junction that run on most nearly
//! straight become one chain, as a pen draws one line through a crossing
//! rather than stopping at it.
//!
//! Tracking ([`super::track`]) stops every walk at a junction, so a line
//! with a spur (a hair, a short crease, a fork the thinning left) is cut
//! in two there, and each half is drawn as its own stroke with a rounded
//! end. Where the spur is later dropped as too short, the cut is left with
//! nothing to explain it. Joined, the line is one stroke: one curve fitted
//! through it, its width following its strength through the junction, and
//! half the ends (fewer pen lifts for a plotter, less path data for a
//! vector animation).
//!
//! # Algorithm
//!
//! * Only ends that are not free are joined (a free end is a true endpoint
//!   of the skeleton, told by the caller): ends at a junction, and the
//!   rarer ends of walks that stopped at a dead end. Two such ends may
//!   join when their pixels are within Chebyshev distance 2 (a walk stops
//!   on a junction's hub, the others start beside it).
//! * The *outward direction* of an end is from the chain's point
//!   [`DIRECTION_PX`] steps in to its end point. Two ends continue each
//!   other when their outward directions are within [`MAX_TURN_DEG`] of
//!   opposite and the gap between them leads on from each (not back
//!   along it, as between the side-by-side ends of two parallel lines).
//!   The two ends of one chain join only when it is longer than twice
//!   [`DIRECTION_PX`] (a loop hanging from a junction): a short piece
//!   between two junctions has opposite directions at its ends by
//!   construction. Pairs are taken greedily, straightest first, each end
//!   at most once.
//! * Linked chains are walked into one chain each, oriented along the walk;
//!   where the two end pixels are not adjacent, the pixel between them is
//!   inserted (it may be paper, or the hub another line kept), so
//!   consecutive points stay 8-adjacent. A walk that comes back to its
//!   start is a closed chain.
//!
//! Closed chains and free ends are left alone. The output keeps the order
//! of each walk's first chain; which chains are joined does not depend on
//! the input order but where two pairs are equally straight. Cost:
//! O(points), plus 25 hash lookups per end and a sort of the candidate
//! pairs.
//!
//! Written by hand: which lines a drawing is made of is the heart of the
//! look, and no crate decides it.

use super::track::Chain;
use std::collections::HashMap;

/// How many steps in from an end its outward direction is measured over,
/// pixels: long enough not to follow the last staircase step, short
/// enough to be the direction at the junction.
pub const DIRECTION_PX: usize = 5;

/// The largest turn, degrees, between two branches joined into one line.
pub const MAX_TURN_DEG: f32 = 50.0;

type Pixel = (u32, u32);

/// One end of a chain: the chain's index and which end (0 first, 1 last).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct End {
    chain: usize,
    side: usize,
}

/// `chains` joined through their junctions; `free(p)` says whether an end
/// at pixel `p` is a free end (an endpoint of the skeleton), which is
/// never joined. See the module documentation.
pub fn join_through(chains: Vec<Chain>, free: impl Fn(Pixel) -> bool) -> Vec<Chain> {
    let ends: Vec<End> = chains
        .iter()
        .enumerate()
        .filter(|(_, c)| !c.closed && c.points.len() >= 2)
        .flat_map(|(chain, _)| [End { chain, side: 0 }, End { chain, side: 1 }])
        .filter(|e| !free(end_pixel(&chains, *e)))
        .collect();
    let links = pair_ends(&chains, &ends);
    if links.is_empty() {
        return chains;
    }
    walk(chains, &links)
}

fn end_pixel(chains: &[Chain], e: End) -> Pixel {
    let p = &chains[e.chain].points;
    if e.side == 0 {
        p[0]
    } else {
        p[p.len() - 1]
    }
}

/// The unit vector from `DIRECTION_PX` steps in to the end, or `None` for
/// a chain too short to have one.
fn outward(chains: &[Chain], e: End) -> Option<[f32; 2]> {
    let p = &chains[e.chain].points;
    let k = DIRECTION_PX.min(p.len() - 1);
    let (end, inner) = if e.side == 0 {
        (p[0], p[k])
    } else {
        (p[p.len() - 1], p[p.len() - 1 - k])
    };
    let d = [end.0 as f32 - inner.0 as f32, end.1 as f32 - inner.1 as f32];
    let n = d[0].hypot(d[1]);
    (n > 0.0).then(|| [d[0] / n, d[1] / n])
}

fn chebyshev(a: Pixel, b: Pixel) -> u32 {
    a.0.abs_diff(b.0).max(a.1.abs_diff(b.1))
}

/// The links between ends, both ways: `(end, end)` for every joined pair.
fn pair_ends(chains: &[Chain], ends: &[End]) -> HashMap<(usize, usize), End> {
    let at: Vec<Pixel> = ends.iter().map(|&e| end_pixel(chains, e)).collect();
    let mut by_pixel: HashMap<Pixel, Vec<usize>> = HashMap::new();
    for (k, &p) in at.iter().enumerate() {
        by_pixel.entry(p).or_default().push(k);
    }
    let limit = -MAX_TURN_DEG.to_radians().cos();
    let mut candidates: Vec<(f32, usize, usize)> = Vec::new();
    for (k, &(x, y)) in at.iter().enumerate() {
        let Some(a) = outward(chains, ends[k]) else {
            continue;
        };
        for qy in y.saturating_sub(2)..=y.saturating_add(2) {
            for qx in x.saturating_sub(2)..=x.saturating_add(2) {
                for &m in by_pixel.get(&(qx, qy)).into_iter().flatten() {
                    if m <= k || !may_join(chains, ends[k], ends[m]) {
                        continue;
                    }
                    let Some(b) = outward(chains, ends[m]) else {
                        continue;
                    };
                    // The gap must lead on from each end, not back along
                    // it: two parallel lines whose ends lie side by side
                    // point the same way but are not one line.
                    let gap = [qx as f32 - x as f32, qy as f32 - y as f32];
                    if gap[0] * a[0] + gap[1] * a[1] < 0.0 || gap[0] * b[0] + gap[1] * b[1] > 0.0 {
                        continue;
                    }
                    let straightness = a[0] * b[0] + a[1] * b[1];
                    if straightness <= limit {
                        candidates.push((straightness, k, m));
                    }
                }
            }
        }
    }
    // Straightest first; ties by index, so the result never depends on
    // the hash map's order.
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    let mut used = vec![false; ends.len()];
    let mut links = HashMap::new();
    for (_, k, m) in candidates {
        if used[k] || used[m] {
            continue;
        }
        used[k] = true;
        used[m] = true;
        let (a, b) = (ends[k], ends[m]);
        links.insert((a.chain, a.side), b);
        links.insert((b.chain, b.side), a);
    }
    links
}

/// Whether two ends may be joined: any two ends of different chains, but
/// the two ends of one chain only when it is long enough for their
/// directions to be measured on points of their own. A short piece
/// between two junctions has opposite outward directions at its two ends
/// by construction, and would otherwise close on itself as the
/// straightest pair of all.
fn may_join(chains: &[Chain], a: End, b: End) -> bool {
    a.chain != b.chain || chains[a.chain].points.len() > 2 * DIRECTION_PX
}

/// Appends `points` (reversed when entered at its last end) to `out`,
/// bridging a gap of one pixel with the pixel between.
fn append(out: &mut Vec<Pixel>, points: &[Pixel], reversed: bool) {
    let first = if reversed {
        points.last()
    } else {
        points.first()
    };
    // Chains from one skeleton share no pixel, but a joined chain must
    // not repeat one either way.
    let mut skip = 0;
    if let (Some(&last), Some(&first)) = (out.last(), first) {
        bridge(out, last, first);
        skip = usize::from(last == first);
    }
    if reversed {
        out.extend(points.iter().rev().skip(skip));
    } else {
        out.extend_from_slice(&points[skip..]);
    }
}

/// Pushes the pixel between `a` and `b` when they are two apart (on a
/// knight's step, the one rounded down, which touches both).
fn bridge(out: &mut Vec<Pixel>, a: Pixel, b: Pixel) {
    if chebyshev(a, b) == 2 {
        let mid = |u: u32, v: u32| u.min(v) + u.abs_diff(v) / 2;
        out.push((mid(a.0, b.0), mid(a.1, b.1)));
    }
}

/// Walks the links into joined chains.
fn walk(chains: Vec<Chain>, links: &HashMap<(usize, usize), End>) -> Vec<Chain> {
    let n = chains.len();
    // A chain is taken out of its slot when it is walked.
    let mut slots: Vec<Option<Chain>> = chains.into_iter().map(Some).collect();
    let mut out: Vec<(usize, Chain)> = Vec::new();
    // Walks from an unlinked end first, then what is left: cycles.
    for cycles in [false, true] {
        for start in 0..n {
            let Some(c) = slots[start].as_ref() else {
                continue;
            };
            let linked = |side| links.contains_key(&(start, side));
            let side = if c.closed || !(linked(0) || linked(1)) {
                out.extend(slots[start].take().map(|c| (start, c)));
                continue;
            } else if !linked(0) {
                0
            } else if !linked(1) {
                1
            } else if cycles {
                0
            } else {
                continue;
            };
            let mut points = Vec::new();
            let (mut at, mut entered) = (start, side);
            let closed = loop {
                let Some(c) = slots[at].take() else {
                    break false;
                };
                append(&mut points, &c.points, entered == 1);
                match links.get(&(at, 1 - entered)) {
                    Some(next) if next.chain == start => break true,
                    Some(next) if slots[next.chain].is_some() => {
                        at = next.chain;
                        entered = next.side;
                    }
                    _ => break false,
                }
            };
            if closed {
                let (first, last) = (points[0], points[points.len() - 1]);
                bridge(&mut points, last, first);
            }
            out.push((start, Chain { points, closed }));
        }
    }
    out.sort_by_key(|(k, _)| *k);
    out.into_iter().map(|(_, c)| c).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(points: Vec<Pixel>) -> Chain {
        Chain {
            points,
            closed: false,
        }
    }

    fn row(y: u32, x0: u32, x1: u32) -> Vec<Pixel> {
        if x0 <= x1 {
            (x0..=x1).map(|x| (x, y)).collect()
        } else {
            (x1..=x0).rev().map(|x| (x, y)).collect()
        }
    }

    fn column(x: u32, y0: u32, y1: u32) -> Vec<Pixel> {
        (y0..=y1).map(|y| (x, y)).collect()
    }

    /// The 40 pixels of the square ring (0, 0)–(10, 10), from (0, 5) up,
    /// round, and back down to (0, 6).
    fn square_ring() -> Vec<Pixel> {
        let mut ring: Vec<Pixel> = (0..=5).rev().map(|y| (0, y)).collect();
        ring.extend(row(0, 1, 10));
        ring.extend(column(10, 1, 10));
        ring.extend(row(10, 9, 0));
        ring.extend((6..=9).rev().map(|y| (0, y)));
        ring
    }

    fn adjacent(c: &Chain) -> bool {
        c.points.windows(2).all(|w| chebyshev(w[0], w[1]) == 1)
            && (!c.closed || chebyshev(c.points[0], *c.points.last().unwrap()) == 1)
    }

    /// Free ends: the given pixels.
    fn free_at(list: Vec<Pixel>) -> impl Fn(Pixel) -> bool {
        move |p| list.contains(&p)
    }

    #[test]
    fn the_bar_of_a_t_becomes_one_line_and_the_stem_stays() {
        // The walk from the left reaches the hub (10, 5); the right half and
        // the stem start beside it.
        let chains = vec![
            chain(row(5, 0, 10)),
            chain(row(5, 11, 20)),
            chain(column(10, 6, 14)),
        ];
        let free = free_at(vec![(0, 5), (20, 5), (10, 14)]);
        let out = join_through(chains, free);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].points, row(5, 0, 20));
        assert!(!out[0].closed);
        assert_eq!(out[1].points, column(10, 6, 14));
    }

    #[test]
    fn the_two_lines_of_a_cross_go_straight_through() {
        // Both lines stop short of the hub (10, 10), which the first keeps.
        let chains = vec![
            chain(row(10, 0, 10)),
            chain(row(10, 20, 11)),
            chain(column(10, 0, 9)),
            chain(column(10, 11, 20)),
        ];
        let free = free_at(vec![(0, 10), (20, 10), (10, 0), (10, 20)]);
        let out = join_through(chains, free);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].points, row(10, 0, 20));
        // The vertical line is bridged over the hub, which the first has.
        assert_eq!(out[1].points, column(10, 0, 20));
        assert!(out.iter().all(adjacent));
    }

    #[test]
    fn a_sharp_corner_and_free_ends_are_not_joined() {
        // Two branches meeting at a right angle turn by 90°.
        let corner = vec![chain(row(5, 0, 10)), chain(column(11, 6, 15))];
        let out = join_through(corner.clone(), free_at(vec![(0, 5), (11, 15)]));
        assert_eq!(out, corner);
        // Two collinear lines whose facing ends are free endpoints (a gap
        // in a dashed line) stay apart.
        let dashes = vec![chain(row(5, 0, 10)), chain(row(5, 12, 20))];
        let all = free_at(vec![(0, 5), (10, 5), (12, 5), (20, 5)]);
        assert_eq!(join_through(dashes.clone(), all), dashes);
    }

    #[test]
    fn a_ring_cut_at_two_junctions_closes() {
        // The square ring from (0, 5) round to (0, 6), cut in the middle of
        // its right and left sides (where spurs were dropped): joined, one
        // closed chain.
        let ring = square_ring();
        assert_eq!(ring.len(), 40);
        let (top, bottom) = ring.split_at(21);
        let joined = join_through(vec![chain(top.to_vec()), chain(bottom.to_vec())], |_| false);
        assert_eq!(joined.len(), 1);
        assert!(joined[0].closed);
        assert!(adjacent(&joined[0]));
        assert_eq!(joined[0].points, ring);
    }

    #[test]
    fn a_short_piece_between_junctions_stays_open_and_joins_its_neighbours() {
        // Pieces of two and three pixels between two junctions, on their
        // own: nothing to join them to, and they must not close on
        // themselves.
        for piece in [row(5, 5, 6), row(5, 5, 7)] {
            let out = join_through(vec![chain(piece.clone())], |_| false);
            assert_eq!(out, vec![chain(piece)]);
        }
        // Between two lines it carries on, whichever order they come in.
        let (a, b, c) = (row(5, 0, 9), row(5, 10, 11), row(5, 12, 20));
        let free = || free_at(vec![(0, 5), (20, 5)]);
        for order in [[0, 1, 2], [1, 0, 2], [2, 1, 0], [1, 2, 0]] {
            let pieces = [&a, &b, &c];
            let input = order.iter().map(|&k| chain(pieces[k].clone())).collect();
            let out = join_through(input, free());
            assert_eq!(out.len(), 1, "{order:?}");
            let mut points = out[0].points.clone();
            if points[0] != (0, 5) {
                points.reverse();
            }
            assert_eq!(points, row(5, 0, 20), "{order:?}");
        }
    }

    #[test]
    fn a_loop_hanging_from_a_junction_closes_on_itself() {
        // The square ring from (0, 5) round to (0, 6), as one open chain
        // whose two ends meet where a spur left.
        let ring = square_ring();
        let out = join_through(vec![chain(ring.clone())], |_| false);
        assert_eq!(out.len(), 1);
        assert!(out[0].closed && adjacent(&out[0]));
        assert_eq!(out[0].points, ring);
    }

    #[test]
    fn parallel_lines_whose_ends_lie_side_by_side_stay_apart() {
        // They point opposite ways, but the gap between their ends leads
        // back along each: joined, they would draw a hairpin.
        let lines = vec![chain(row(5, 2, 10)), chain(row(7, 16, 8))];
        let free = free_at(vec![(2, 5), (16, 7)]);
        assert_eq!(join_through(lines.clone(), free), lines);
    }

    #[test]
    fn a_closed_chain_and_a_lone_line_pass_unchanged() {
        let ring = Chain {
            points: vec![(1, 0), (2, 1), (1, 2), (0, 1)],
            closed: true,
        };
        let line = chain(row(7, 0, 6));
        let input = vec![ring, line];
        assert_eq!(join_through(input.clone(), |_| false), input);
    }
}
