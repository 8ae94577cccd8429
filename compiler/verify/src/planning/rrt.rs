//! RRT-Connect (Kuffner and LaValle, 2000) in joint space, with a multi-rooted goal tree
//! (one root per collision-free goal configuration), followed by shortcutting.
//!
//! Everything random comes from one [`SplitMix64`] seeded by the caller, and the budget
//! is a count of samples, never a clock: the same query gives the same path, bit for bit,
//! on every run and every machine.

use super::Space;
use robotc_geometry::rng::SplitMix64;

/// The joint-space step of one extension (rad, the largest joint's).
pub(super) const STEP_RAD: f64 = 0.35;

/// Shortcut attempts after a path is found, at most.
pub(super) const SHORTCUTS: usize = 100;

/// Shortcutting stops after this many attempts in a row that changed nothing.
const SHORTCUT_PATIENCE: usize = 30;

/// One search tree: configurations and each one's parent (the root's is itself).
struct Tree {
    nodes: Vec<Vec<f64>>,
    parent: Vec<usize>,
}

impl Tree {
    fn rooted(roots: &[Vec<f64>]) -> Tree {
        Tree {
            nodes: roots.to_vec(),
            parent: (0..roots.len()).collect(),
        }
    }

    /// The node nearest to `q` (weighted squared distance); ties by insertion order.
    fn nearest(&self, space: &Space, q: &[f64]) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, n) in self.nodes.iter().enumerate() {
            let d = space.nn_distance(n, q);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    fn push(&mut self, q: Vec<f64>, parent: usize) -> usize {
        self.nodes.push(q);
        self.parent.push(parent);
        self.nodes.len() - 1
    }

    /// The configurations from node `i` back to its root, `i` first.
    fn branch(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.nodes[i].clone()];
        while self.parent[i] != i {
            i = self.parent[i];
            out.push(self.nodes[i].clone());
        }
        out
    }
}

/// What an extension did.
enum Extend {
    /// Reached the sample (node index).
    Reached(usize),
    /// Moved one step toward it (node index).
    Advanced(usize),
    /// The first step collides.
    Trapped,
}

/// `q` moved from `from` toward `to` by at most [`STEP_RAD`] on the largest joint.
fn steer(from: &[f64], to: &[f64]) -> (Vec<f64>, bool) {
    let span = from
        .iter()
        .zip(to)
        .map(|(a, b)| (b - a).abs())
        .fold(0.0, f64::max);
    if span <= STEP_RAD {
        return (to.to_vec(), true);
    }
    let t = STEP_RAD / span;
    (
        from.iter().zip(to).map(|(a, b)| a + (b - a) * t).collect(),
        false,
    )
}

fn extend(space: &mut Space, tree: &mut Tree, q: &[f64]) -> Extend {
    let near = tree.nearest(space, q);
    let (new, reached) = steer(&tree.nodes[near], q);
    if !space.edge_free(&tree.nodes[near], &new) {
        return Extend::Trapped;
    }
    let i = tree.push(new, near);
    if reached {
        Extend::Reached(i)
    } else {
        Extend::Advanced(i)
    }
}

/// Extends `tree` toward `q` until it reaches it or is blocked; the last node reached.
fn connect(space: &mut Space, tree: &mut Tree, q: &[f64]) -> (bool, Option<usize>) {
    let mut last = None;
    loop {
        match extend(space, tree, q) {
            Extend::Reached(i) => return (true, Some(i)),
            Extend::Advanced(i) => last = Some(i),
            Extend::Trapped => return (false, last),
        }
    }
}

/// A collision-free path from `start` to one of `goals` (both ends included), or `None`
/// when `budget` samples were drawn without connecting the trees. The start and every
/// goal must be collision-free. Returns the samples drawn too.
pub(super) fn rrt_connect(
    space: &mut Space,
    start: &[f64],
    goals: &[Vec<f64>],
    budget: usize,
    rng: &mut SplitMix64,
) -> (Option<Vec<Vec<f64>>>, usize) {
    let mut a = Tree::rooted(&[start.to_vec()]);
    let mut b = Tree::rooted(goals);
    // Whether `a` is the start tree (the trees swap after every sample).
    let mut a_is_start = true;
    for drawn in 1..=budget {
        let q = space.sample(rng);
        let new = match extend(space, &mut a, &q) {
            Extend::Reached(i) | Extend::Advanced(i) => i,
            Extend::Trapped => {
                std::mem::swap(&mut a, &mut b);
                a_is_start = !a_is_start;
                continue;
            }
        };
        let target = a.nodes[new].clone();
        if let (true, Some(j)) = connect(space, &mut b, &target) {
            let mut from_a = a.branch(new);
            let from_b = b.branch(j);
            // `from_a` runs from the meeting node to a's root, `from_b` likewise; the
            // meeting configuration is in both.
            from_a.reverse();
            let mut path = from_a;
            path.extend(from_b.into_iter().skip(1));
            if !a_is_start {
                path.reverse();
            }
            return (Some(path), drawn);
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    (None, budget)
}

/// Shortens a collision-free path: first every vertex that the one before can see past
/// is dropped (greedy, from the start), then up to [`SHORTCUTS`] random shortcuts between
/// two points anywhere on the path (not only vertices) replace the piece between them
/// when the straight joint move is free (stopping after [`SHORTCUT_PATIENCE`] in a row
/// that were not), then the greedy pass again. Every new edge is checked like the
/// search's (at 1°), or at the final check's 1° / 1 mm when the space says so.
pub(super) fn shortcut(
    space: &mut Space,
    path: Vec<Vec<f64>>,
    rng: &mut SplitMix64,
) -> Vec<Vec<f64>> {
    let mut path = greedy(space, path);
    let mut idle = 0;
    for _ in 0..SHORTCUTS {
        if path.len() < 3 || idle >= SHORTCUT_PATIENCE {
            break;
        }
        idle += 1;
        let lengths: Vec<f64> = path
            .windows(2)
            .map(|w| space.cost_distance(&w[0], &w[1]))
            .collect();
        let total: f64 = lengths.iter().sum();
        if total <= 0.0 {
            break;
        }
        let (mut s, mut t) = (rng.range(0.0, total), rng.range(0.0, total));
        if s > t {
            std::mem::swap(&mut s, &mut t);
        }
        let (i, qa) = point_at(&path, &lengths, s);
        let (j, qb) = point_at(&path, &lengths, t);
        // Points on the same edge: nothing to cut.
        if j <= i {
            continue;
        }
        if !space.edge_free_shortcut(&qa, &qb) {
            continue;
        }
        // What stays of the two cut edges is sampled anew from its new end (by the search's
        // checks and by the final one), at other points than the whole edge was: checked
        // as such, or the final check can meet what the whole edge's samples stepped over.
        // (Asked only when shortcuts are checked at 1° / 1 mm.)
        if space.shortcuts_fine()
            && (!space.edge_free_shortcut(&path[i], &qa)
                || !space.edge_free_shortcut(&qb, &path[j + 1]))
        {
            continue;
        }
        idle = 0;
        // path[..=i], qa, qb, path[j+1..]: qa lies on edge (i, i+1), qb on edge (j, j+1).
        let mut next = path[..=i].to_vec();
        next.push(qa);
        next.push(qb);
        next.extend_from_slice(&path[j + 1..]);
        next.dedup_by(|x, y| x == y);
        path = next;
    }
    greedy(space, path)
}

/// Drops every vertex the kept vertex before it can see past.
fn greedy(space: &mut Space, path: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    if path.len() < 3 {
        return path;
    }
    let mut out = vec![path[0].clone()];
    let mut i = 0;
    while i < path.len() - 1 {
        // The farthest vertex visible from i (i + 1 always is: the path is free).
        let mut j = path.len() - 1;
        while j > i + 1 && !space.edge_free_shortcut(&path[i], &path[j]) {
            j -= 1;
        }
        out.push(path[j].clone());
        i = j;
    }
    out
}

/// The edge index and configuration at distance `s` along the path.
fn point_at(path: &[Vec<f64>], lengths: &[f64], s: f64) -> (usize, Vec<f64>) {
    let mut left = s;
    for (i, l) in lengths.iter().enumerate() {
        if left <= *l || i == lengths.len() - 1 {
            let t = if *l > 0.0 {
                (left / l).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = path[i]
                .iter()
                .zip(&path[i + 1])
                .map(|(a, b)| a + (b - a) * t)
                .collect();
            return (i, q);
        }
        left -= l;
    }
    (0, path[0].clone())
}
