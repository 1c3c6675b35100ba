//! The exact front of two additive costs: bi-objective A* in the manner of BOA* (Hernández,
//! Ulloa, Baier, Salzman and Koenig, 2020/2023). Labels (a state and the two costs of a path to
//! it) leave the open list in lexicographic order of (f1, f2), f = g + a consistent lower
//! bound; a label is dropped when its second cost is no better than the best second cost of a
//! label already expanded at its state (`g2_min`), or when its f2 is no better than the best
//! second cost of a route already found. Every route it returns is non-dominated, each of the
//! front's points is returned once (ties on both costs keep the first), in increasing first
//! cost and strictly decreasing second cost.
//!
//! Ties pop to the label made first, so the answer is deterministic. A second cost may be
//! infinite (a path that is certain to be seen): such labels lose to every finite one and,
//! among themselves, keep the shortest.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A space of states `0..n` whose moves carry two non-negative costs.
pub trait BiSpace {
    /// How many states there are.
    fn state_count(&self) -> usize;
    /// Pushes the states the first move reaches, with that move's two costs.
    fn start_states(&self, out: &mut Vec<(usize, f64, f64)>);
    /// Pushes the states one move reaches from `state`, with its two costs.
    fn successors(&self, state: usize, out: &mut Vec<(usize, f64, f64)>);
    /// Lower bounds on both costs from `state` to a goal, consistent (never more than a move's
    /// cost plus the bound after it).
    fn bounds(&self, state: usize) -> (f64, f64);
    /// Whether a route may end at `state`.
    fn is_goal(&self, state: usize) -> bool;
}

/// A route of the front: its states (the start point, which is no state, left out) and costs.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontRoute {
    pub states: Vec<usize>,
    pub costs: (f64, f64),
}

/// Caps on the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Caps {
    /// Routes whose first cost is above this are not sought.
    pub max_first: f64,
    /// Stop at the first route whose second cost is at most this (the shortest route within
    /// a budget on the second cost).
    pub stop_at_second: f64,
    /// The most labels made; beyond it the search ends `TooLarge`.
    pub max_labels: usize,
}

impl Default for Caps {
    fn default() -> Self {
        Caps {
            max_first: f64::INFINITY,
            stop_at_second: f64::NEG_INFINITY,
            max_labels: usize::MAX,
        }
    }
}

/// How the search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum FrontSearch {
    /// The front (empty when no route exists), and the labels made.
    Found(Vec<FrontRoute>, usize),
    /// More labels than `Caps::max_labels` were needed.
    TooLarge(usize),
    /// `expanded` said stop.
    Stopped,
}

/// Bytes a label takes in the search: its arena entry and its open-list entry.
pub const LABEL_BYTES: usize = std::mem::size_of::<Label>() + std::mem::size_of::<Open>();

#[derive(Debug, Clone, Copy)]
struct Label {
    state: u32,
    parent: u32,
    g1: f64,
    g2: f64,
}

/// An open-list entry: the label's (f1, f2) and its index in the arena.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Open(f64, f64, u32);

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap pops the largest: smallest f1, then f2, then the label made first
        other
            .0
            .total_cmp(&self.0)
            .then(other.1.total_cmp(&self.1))
            .then(other.2.cmp(&self.2))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

const NO_PARENT: u32 = u32::MAX;

/// Whether `g2` is no better than `best` (NaN: nothing there yet, so anything is better).
#[inline]
fn no_better(g2: f64, best: f64) -> bool {
    g2 >= best
}

/// The front of `space` from its start, under `caps`, calling `expanded` after every
/// expansion and stopping when it says false.
pub fn pareto_front<S: BiSpace>(
    space: &S,
    caps: Caps,
    mut expanded: impl FnMut() -> bool,
) -> FrontSearch {
    let n = space.state_count();
    let max_labels = caps.max_labels.min(NO_PARENT as usize);
    let mut g2_min = vec![f64::NAN; n];
    let mut goal_g2 = f64::NAN;
    let mut labels: Vec<Label> = Vec::new();
    let mut open = BinaryHeap::new();
    let mut out = Vec::new();
    let mut front = Vec::new();
    space.start_states(&mut out);
    let push = |labels: &mut Vec<Label>,
                open: &mut BinaryHeap<Open>,
                g2_min: &[f64],
                goal_g2: f64,
                (state, c1, c2): (usize, f64, f64),
                parent: u32,
                (g1, g2): (f64, f64)|
     -> bool {
        let (g1, g2) = (g1 + c1, g2 + c2);
        let (h1, h2) = space.bounds(state);
        let (f1, f2) = (g1 + h1, g2 + h2);
        if no_better(g2, g2_min[state]) || no_better(f2, goal_g2) || f1 > caps.max_first {
            return true;
        }
        if labels.len() >= max_labels {
            return false;
        }
        labels.push(Label {
            state: state as u32,
            parent,
            g1,
            g2,
        });
        open.push(Open(f1, f2, (labels.len() - 1) as u32));
        true
    };
    for &m in &out {
        if !push(
            &mut labels,
            &mut open,
            &g2_min,
            goal_g2,
            m,
            NO_PARENT,
            (0.0, 0.0),
        ) {
            return FrontSearch::TooLarge(labels.len());
        }
    }
    while let Some(Open(_, f2, id)) = open.pop() {
        let label = labels[id as usize];
        let state = label.state as usize;
        if no_better(label.g2, g2_min[state]) || no_better(f2, goal_g2) {
            continue;
        }
        g2_min[state] = label.g2;
        if !expanded() {
            return FrontSearch::Stopped;
        }
        if space.is_goal(state) {
            goal_g2 = label.g2;
            front.push(FrontRoute {
                states: route_of(&labels, id),
                costs: (label.g1, label.g2),
            });
            if label.g2 <= caps.stop_at_second {
                break;
            }
            continue;
        }
        out.clear();
        space.successors(state, &mut out);
        for &m in &out {
            if !push(
                &mut labels,
                &mut open,
                &g2_min,
                goal_g2,
                m,
                id,
                (label.g1, label.g2),
            ) {
                return FrontSearch::TooLarge(labels.len());
            }
        }
    }
    FrontSearch::Found(front, labels.len())
}

/// The states of the path ending at label `id`, first state first.
fn route_of(labels: &[Label], mut id: u32) -> Vec<usize> {
    let mut states = Vec::new();
    while id != NO_PARENT {
        let l = labels[id as usize];
        states.push(l.state as usize);
        id = l.parent;
    }
    states.reverse();
    states
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A graph given as edges (from, to, c1, c2), with zero bounds; state 0 is entered from the
    /// start point at no cost.
    struct Edges {
        n: usize,
        edges: Vec<(usize, usize, f64, f64)>,
        goal: usize,
    }

    impl BiSpace for Edges {
        fn state_count(&self) -> usize {
            self.n
        }
        fn start_states(&self, out: &mut Vec<(usize, f64, f64)>) {
            out.push((0, 0.0, 0.0));
        }
        fn successors(&self, s: usize, out: &mut Vec<(usize, f64, f64)>) {
            out.extend(
                self.edges
                    .iter()
                    .filter(|e| e.0 == s)
                    .map(|e| (e.1, e.2, e.3)),
            );
        }
        fn bounds(&self, _: usize) -> (f64, f64) {
            (0.0, 0.0)
        }
        fn is_goal(&self, s: usize) -> bool {
            s == self.goal
        }
    }

    /// Every route from 0 to the goal of a DAG, with its costs.
    fn all_routes(g: &Edges, s: usize) -> Vec<(Vec<usize>, (f64, f64))> {
        if s == g.goal {
            return vec![(vec![s], (0.0, 0.0))];
        }
        g.edges
            .iter()
            .filter(|e| e.0 == s)
            .flat_map(|e| {
                all_routes(g, e.1).into_iter().map(move |(mut r, (a, b))| {
                    r.insert(0, s);
                    (r, (a + e.2, b + e.3))
                })
            })
            .collect()
    }

    fn front_of(g: &Edges) -> Vec<(f64, f64)> {
        match pareto_front(g, Caps::default(), || true) {
            FrontSearch::Found(f, _) => f.iter().map(|r| r.costs).collect(),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_front_of_a_small_graph_is_every_non_dominated_route_once() {
        // 0 -> {1, 2, 3} -> 4, three trade-offs and one dominated route, and a tie
        let g = Edges {
            n: 5,
            edges: vec![
                (0, 1, 1.0, 5.0),
                (0, 2, 2.0, 2.0),
                (0, 3, 3.0, 3.0),
                (1, 4, 1.0, 0.0),
                (2, 4, 1.0, 0.0),
                (3, 4, 1.0, 0.0),
                (0, 4, 6.0, 0.5),
            ],
            goal: 4,
        };
        assert_eq!(front_of(&g), vec![(2.0, 5.0), (3.0, 2.0), (6.0, 0.5)]);
    }

    #[test]
    fn the_front_of_random_dags_equals_the_brute_force_one() {
        let mut x = 12345u64;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            // whole numbers, so that sums in any order are exact
            (x % 10) as f64
        };
        for _ in 0..50 {
            let n = 9;
            let mut edges = Vec::new();
            for a in 0..n {
                for b in a + 1..n {
                    if rnd() < 4.0 {
                        edges.push((a, b, rnd(), rnd()));
                    }
                }
            }
            let g = Edges {
                n,
                edges,
                goal: n - 1,
            };
            let routes = all_routes(&g, 0);
            let mut expected: Vec<(f64, f64)> = routes
                .iter()
                .map(|r| r.1)
                .filter(|&(a, b)| {
                    !routes
                        .iter()
                        .any(|r| r.1.0 <= a && r.1.1 <= b && (r.1.0 < a || r.1.1 < b))
                })
                .collect();
            expected.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
            expected.dedup();
            assert_eq!(front_of(&g), expected);
        }
    }

    #[test]
    fn an_infinite_second_cost_keeps_only_the_shortest_such_route() {
        let inf = f64::INFINITY;
        let g = Edges {
            n: 3,
            edges: vec![
                (0, 2, 1.0, inf),
                (0, 1, 1.0, inf),
                (1, 2, 1.0, 0.0),
                (0, 2, 5.0, 1.0),
            ],
            goal: 2,
        };
        assert_eq!(front_of(&g), vec![(1.0, inf), (5.0, 1.0)]);
    }

    #[test]
    fn caps_bound_the_length_stop_at_a_budget_and_refuse_too_many_labels() {
        let g = Edges {
            n: 5,
            edges: vec![
                (0, 1, 1.0, 5.0),
                (0, 2, 2.0, 2.0),
                (1, 4, 1.0, 0.0),
                (2, 4, 1.0, 0.0),
                (0, 4, 6.0, 0.5),
            ],
            goal: 4,
        };
        let run = |caps| match pareto_front(&g, caps, || true) {
            FrontSearch::Found(f, _) => f.iter().map(|r| r.costs).collect::<Vec<_>>(),
            other => panic!("{other:?}"),
        };
        let capped = Caps {
            max_first: 4.0,
            ..Caps::default()
        };
        assert_eq!(run(capped), vec![(2.0, 5.0), (3.0, 2.0)]);
        let budget = Caps {
            stop_at_second: 2.5,
            ..Caps::default()
        };
        assert_eq!(run(budget), vec![(2.0, 5.0), (3.0, 2.0)]);
        let tiny = Caps {
            max_labels: 2,
            ..Caps::default()
        };
        assert_eq!(pareto_front(&g, tiny, || true), FrontSearch::TooLarge(2));
    }
}
