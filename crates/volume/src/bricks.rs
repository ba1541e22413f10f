//! Fixed depth bricks and the binary-counter fold tree: one rule for cutting every column (or
//! ray) into runs and combining the runs, so threads, slabs and MPI ranks give the same bits.
//!
//! ## The rule
//! - The lattice is cut into fixed bricks of [`BRICK_EDGE`] = 64 cubes per axis: cube (i, j, k)
//!   lies in brick (⌊i/64⌋, ⌊j/64⌋, ⌊k/64⌋). The edge never depends on thread count, rank count
//!   or slab size.
//! - A column meets its cubes front to back; its cube sequence is cut into *runs*, the maximal
//!   stretches of consecutive cubes in one brick. Along an axis-aligned column the runs are the
//!   brick intervals of the depth axis ([`depth_runs`]); looking along the negative axis the first
//!   run is the far brick, which may be partial, because the bricks are fixed in the lattice.
//! - Each run is computed from the identity state (ΣIᵣ = 0, Iₜ = 1, B = 1) by the report's
//!   sequential loop (Ch. 3.2: Iᵣ = R·Iₜ; ΣIᵣ += Iᵣ; Iₜ −= Iᵣ; A3's B; stop at the first
//!   obstacle), giving a [`SlabColumn`].
//! - The runs are combined with [`SlabColumn::then`] in the **binary-counter tree** over the run
//!   sequence (run 0 = front): left to right keep a stack of (level, value); push (0, run); while
//!   the two top entries have equal level pop them (lower a, upper b) and push
//!   (level + 1, a.then(b)); at the end fold the stack from the top down: acc = top, then for each
//!   entry x below it acc = x.then(acc). ([`TreeFold`] streams it; [`FoldTree`] describes it.)
//!
//! The tree's complete nodes are the dyadic run ranges [i·2ˡ, (i+1)·2ˡ), plus the "tail" nodes
//! of the final fold, [s, runs) for s the start of a stack entry. The tree depends only on the
//! number of runs, so a node's value is the same whoever computes it, and it equals the
//! streaming fold of that node's runs alone ([`FoldTree::nodes_within`] lists the nodes a
//! worker owning a contiguous run range can compute by itself).
//!
//! A column whose cubes all lie in one brick (depth ≤ 64) is one run: it renders exactly as the
//! serial loop. Deeper columns differ from the serial loop only by rounding (the monoid of
//! [`crate::particles`] is associative in exact arithmetic).

use crate::particles::SlabColumn;
use std::ops::Range;

/// Cubes per brick edge (fixed; see the module docs).
pub const BRICK_EDGE: usize = 64;

/// The brick of lattice index `index` along one axis: ⌊index / 64⌋.
#[inline]
pub fn brick_of(index: usize) -> usize {
    index / BRICK_EDGE
}

/// Number of bricks along an axis of `extent` cubes: ⌈extent / 64⌉.
#[inline]
pub fn bricks_along(extent: usize) -> usize {
    extent.div_ceil(BRICK_EDGE)
}

/// The lattice indices of brick `brick` along an axis of `extent` cubes (the last may be short).
#[inline]
pub fn brick_lattice_range(brick: usize, extent: usize) -> Range<usize> {
    (brick * BRICK_EDGE).min(extent)..((brick + 1) * BRICK_EDGE).min(extent)
}

/// The runs of an axis-aligned column of `extent` cubes, in *view steps* (step 0 = the cube
/// nearest the eye): looking along the positive axis step s is lattice index s; `reversed`
/// (looking along the negative axis) step s is lattice index extent − 1 − s, and the first run
/// is the far brick, extent − 64·(bricks − 1) cubes long.
pub fn depth_runs(extent: usize, reversed: bool) -> impl Iterator<Item = Range<usize>> {
    let bricks = bricks_along(extent);
    (0..bricks).map(move |r| {
        if reversed {
            let lattice = brick_lattice_range(bricks - 1 - r, extent);
            extent - lattice.end..extent - lattice.start
        } else {
            brick_lattice_range(r, extent)
        }
    })
}

/// The run (0 = front) that view step `step` of an axis-aligned column of `extent` cubes lies
/// in (see [`depth_runs`]).
#[inline]
pub fn run_of_step(step: usize, extent: usize, reversed: bool) -> usize {
    if reversed {
        bricks_along(extent) - 1 - brick_of(extent - 1 - step)
    } else {
        brick_of(step)
    }
}

/// The streaming binary-counter fold of the module docs: [`TreeFold::push`] the runs front to
/// back, then [`TreeFold::finish`]. Holds at most ⌊log₂ runs⌋ + 1 values.
#[derive(Debug, Clone, Default)]
pub struct TreeFold {
    /// (level, value), levels strictly decreasing from bottom to top.
    stack: Vec<(u32, SlabColumn)>,
    /// Runs pushed so far.
    runs: usize,
}

impl TreeFold {
    /// An empty fold.
    pub fn new() -> Self {
        Self::default()
    }

    /// Runs pushed so far.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// Push the next run (behind every run pushed before).
    pub fn push(&mut self, run: SlabColumn) {
        let mut level = 0;
        let mut value = run;
        while let Some(&(top, lower)) = self.stack.last() {
            if top != level {
                break;
            }
            self.stack.pop();
            value = lower.then(value);
            level += 1;
        }
        self.stack.push((level, value));
        self.runs += 1;
    }

    /// The whole column: the stack folded from the top down (identity for no runs).
    pub fn finish(self) -> SlabColumn {
        let mut entries = self.stack.into_iter().rev();
        let Some((_, mut acc)) = entries.next() else {
            return SlabColumn::IDENTITY;
        };
        for (_, x) in entries {
            acc = x.then(acc);
        }
        acc
    }
}

/// A node of a [`FoldTree`]: a contiguous range of runs whose value the tree computes. Nodes are
/// identified by their range (dyadic ranges have power-of-two lengths, tail ranges do not, so
/// no two nodes of one tree share a range).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FoldNode {
    start: usize,
    end: usize,
}

impl FoldNode {
    /// The runs [start, end) this node folds.
    pub fn range(self) -> Range<usize> {
        self.start..self.end
    }
}

/// The structure of the binary-counter fold over `runs` runs (module docs), for distributed
/// evaluation: every node's value is `left.then(right)` of its children, leaves are the runs.
///
/// Nodes: the dyadic ranges [i·2ˡ, (i+1)·2ˡ) ⊆ [0, runs), and the tails [s, runs) where s is the
/// start of a stack entry of the final fold and at least two entries start at or after s. The
/// root is [0, runs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FoldTree {
    runs: usize,
}

impl FoldTree {
    /// The tree over `runs` runs.
    pub fn new(runs: usize) -> Self {
        Self { runs }
    }

    /// Number of runs (leaves).
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// The root (None for no runs).
    pub fn root(&self) -> Option<FoldNode> {
        (self.runs > 0).then_some(FoldNode {
            start: 0,
            end: self.runs,
        })
    }

    /// The leaf of run `run` (None past the last run).
    pub fn leaf(&self, run: usize) -> Option<FoldNode> {
        (run < self.runs).then_some(FoldNode {
            start: run,
            end: run + 1,
        })
    }

    /// The runs node `node` folds.
    pub fn range(&self, node: FoldNode) -> Range<usize> {
        node.range()
    }

    /// Length of the stack entry of the final fold that starts at `start`.
    fn stack_entry_len(&self, start: usize) -> usize {
        // The entries are the set bits of `runs` from the highest down; the one starting at
        // `start` is the highest set bit of runs − start.
        let rest = self.runs - start;
        1 << (usize::BITS - 1 - rest.leading_zeros())
    }

    /// True when `node` is a node of this tree.
    pub fn contains(&self, node: FoldNode) -> bool {
        let FoldNode { start, end } = node;
        if start >= end || end > self.runs {
            return false;
        }
        let len = end - start;
        if len.is_power_of_two() && start.is_multiple_of(len) {
            return true;
        }
        // A tail: end = runs and start is the start of a stack entry, i.e. start is a sum of
        // the highest set bits of runs (start's bits are the top bits of runs).
        // A tail: end = runs and start is runs with its low bits cleared (the start of a stack
        // entry): start is a multiple of the smallest power of two above runs − start.
        end == self.runs && start.is_multiple_of((len + 1).next_power_of_two())
    }

    /// The two children (front, back) of `node`, or None for a leaf (or a range that is not a
    /// node of this tree). `value(node) = value(front).then(value(back))`.
    pub fn children(&self, node: FoldNode) -> Option<(FoldNode, FoldNode)> {
        if !self.contains(node) || node.end - node.start < 2 {
            return None;
        }
        let FoldNode { start, end } = node;
        let len = end - start;
        let split = if len.is_power_of_two() && start.is_multiple_of(len) {
            start + len / 2
        } else {
            start + self.stack_entry_len(start)
        };
        Some((
            FoldNode { start, end: split },
            FoldNode { start: split, end },
        ))
    }

    /// The maximal nodes inside the run range `runs` (nodes whose range lies inside it and whose
    /// parent's does not), front to back. They cover `runs` exactly, so a worker owning runs
    /// [a, b) can compute these nodes alone (each as the [`TreeFold`] of its runs) and a
    /// combiner evaluates the root from all workers' nodes ([`FoldTree::evaluate`]).
    pub fn nodes_within(&self, runs: Range<usize>) -> Vec<FoldNode> {
        let mut out = Vec::new();
        if let Some(root) = self.root() {
            let runs = runs.start.min(self.runs)..runs.end.min(self.runs);
            self.collect_within(root, &runs, &mut out);
        }
        out
    }

    fn collect_within(&self, node: FoldNode, runs: &Range<usize>, out: &mut Vec<FoldNode>) {
        if node.end <= runs.start || node.start >= runs.end {
            return;
        }
        if runs.start <= node.start && node.end <= runs.end {
            out.push(node);
            return;
        }
        if let Some((front, back)) = self.children(node) {
            self.collect_within(front, runs, out);
            self.collect_within(back, runs, out);
        }
    }

    /// The value of `node` from known node values: `known(n)` gives a node's value when some
    /// worker computed it; otherwise the node is combined from its children. None when a leaf
    /// under `node` is unknown. Generic over the value (a column, an image of columns, …) with
    /// its `then`.
    pub fn evaluate_node<T>(
        &self,
        node: FoldNode,
        known: &mut impl FnMut(FoldNode) -> Option<T>,
        then: &impl Fn(T, T) -> T,
    ) -> Option<T> {
        if let Some(v) = known(node) {
            return Some(v);
        }
        let (front, back) = self.children(node)?;
        let a = self.evaluate_node(front, known, then)?;
        let b = self.evaluate_node(back, known, then)?;
        Some(then(a, b))
    }

    /// The root's value from known node values (see [`FoldTree::evaluate_node`]); the identity
    /// for no runs, None when some run is not covered.
    pub fn evaluate(
        &self,
        mut known: impl FnMut(FoldNode) -> Option<SlabColumn>,
    ) -> Option<SlabColumn> {
        match self.root() {
            None => Some(SlabColumn::IDENTITY),
            Some(root) => self.evaluate_node(root, &mut known, &|a: SlabColumn, b| a.then(b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::ColumnSegment;
    use proptest::prelude::*;

    fn run_strategy() -> impl Strategy<Value = SlabColumn> {
        (
            0.0f64..0.6,
            0.2f64..1.0,
            0.5f64..1.0,
            proptest::option::weighted(0.15, 0u32..1000),
        )
            .prop_map(|(r, t, b, hit)| SlabColumn {
                segment: ColumnSegment {
                    reflected: r,
                    transmitted: t,
                    returned: b,
                },
                hit,
            })
    }

    fn structural(tree: &FoldTree, node: FoldNode, runs: &[SlabColumn]) -> SlabColumn {
        match tree.children(node) {
            None => {
                assert_eq!(node.end - node.start, 1, "only leaves lack children");
                runs[node.start]
            }
            Some((a, b)) => {
                assert_eq!(a.start, node.start);
                assert_eq!(a.end, b.start);
                assert_eq!(b.end, node.end);
                structural(tree, a, runs).then(structural(tree, b, runs))
            }
        }
    }

    fn stream(runs: &[SlabColumn]) -> SlabColumn {
        let mut fold = TreeFold::new();
        for &r in runs {
            fold.push(r);
        }
        fold.finish()
    }

    fn bits(c: SlabColumn) -> (u64, u64, u64, Option<u32>) {
        (
            c.segment.reflected.to_bits(),
            c.segment.transmitted.to_bits(),
            c.segment.returned.to_bits(),
            c.hit,
        )
    }

    #[test]
    fn small_trees_by_hand() {
        // 1 run: the leaf is the root.
        let t = FoldTree::new(1);
        assert_eq!(t.children(t.root().unwrap()), None);
        // 6 runs: stack [0,4) [4,6): root = [0,4) then [4,6).
        let t = FoldTree::new(6);
        let root = t.root().unwrap();
        let (a, b) = t.children(root).unwrap();
        assert_eq!((a.range(), b.range()), (0..4, 4..6));
        // 7 runs: [0,4) then ([4,6) then [6,7)).
        let t = FoldTree::new(7);
        let (a, b) = t.children(t.root().unwrap()).unwrap();
        assert_eq!((a.range(), b.range()), (0..4, 4..7));
        let (c, d) = t.children(b).unwrap();
        assert_eq!((c.range(), d.range()), (4..6, 6..7));
        assert_eq!(
            t.nodes_within(2..7)
                .into_iter()
                .map(FoldNode::range)
                .collect::<Vec<_>>(),
            vec![2..4, 4..7]
        );
        assert_eq!(
            t.nodes_within(1..5)
                .into_iter()
                .map(FoldNode::range)
                .collect::<Vec<_>>(),
            vec![1..2, 2..4, 4..5]
        );
        // not nodes
        assert!(!t.contains(FoldNode { start: 1, end: 3 }));
        assert!(!t.contains(FoldNode { start: 5, end: 7 }));
        assert!(t.contains(FoldNode { start: 4, end: 7 }));
        assert!(t.contains(FoldNode { start: 6, end: 7 }));
        assert_eq!(t.children(FoldNode { start: 1, end: 3 }), None);
    }

    #[test]
    fn every_node_reached_from_the_root_is_a_node_and_leaves_are_runs() {
        for n in 1..=40 {
            let tree = FoldTree::new(n);
            let mut todo = vec![tree.root().unwrap()];
            let mut leaves = Vec::new();
            while let Some(node) = todo.pop() {
                assert!(tree.contains(node), "{n}: {node:?}");
                match tree.children(node) {
                    Some((a, b)) => todo.extend([b, a]),
                    None => leaves.push(node.range().start),
                }
            }
            assert_eq!(leaves, (0..n).collect::<Vec<_>>());
            assert_eq!(tree.nodes_within(0..n), vec![tree.root().unwrap()]);
        }
    }

    #[test]
    fn depth_runs_are_fixed_in_the_lattice() {
        assert_eq!(
            depth_runs(150, false).collect::<Vec<_>>(),
            vec![0..64, 64..128, 128..150]
        );
        // reversed: step s is index 149 − s; the far brick [128, 150) comes first (22 cubes).
        assert_eq!(
            depth_runs(150, true).collect::<Vec<_>>(),
            vec![0..22, 22..86, 86..150]
        );
        assert_eq!(depth_runs(64, true).collect::<Vec<_>>(), vec![0..64]);
        assert_eq!(depth_runs(0, false).count(), 0);
        for extent in [1, 63, 64, 65, 128, 150, 513] {
            for reversed in [false, true] {
                for (r, run) in depth_runs(extent, reversed).enumerate() {
                    for s in run {
                        assert_eq!(run_of_step(s, extent, reversed), r);
                        let lattice = if reversed { extent - 1 - s } else { s };
                        let brick = brick_of(lattice);
                        let expect = if reversed {
                            bricks_along(extent) - 1 - r
                        } else {
                            r
                        };
                        assert_eq!(brick, expect);
                    }
                }
            }
        }
    }

    proptest! {
        #[test]
        fn streaming_fold_equals_structural_tree(
            runs in proptest::collection::vec(run_strategy(), 1..=40)
        ) {
            let tree = FoldTree::new(runs.len());
            let root = tree.root().unwrap();
            prop_assert_eq!(bits(stream(&runs)), bits(structural(&tree, root, &runs)));
        }

        #[test]
        fn workers_owning_run_ranges_compose_to_the_same_bits(
            runs in proptest::collection::vec(run_strategy(), 1..=40),
            cuts in proptest::collection::vec(0usize..=40, 0..5),
        ) {
            let n = runs.len();
            let tree = FoldTree::new(n);
            let mut cuts: Vec<usize> = cuts.into_iter().map(|c| c % (n + 1)).collect();
            cuts.push(0);
            cuts.push(n);
            cuts.sort_unstable();
            cuts.dedup();
            // Every worker computes its maximal nodes by streaming the node's runs alone.
            let mut known = std::collections::HashMap::new();
            for w in cuts.windows(2) {
                let nodes = tree.nodes_within(w[0]..w[1]);
                let covered: usize = nodes.iter().map(|n| n.range().len()).sum();
                prop_assert_eq!(covered, w[1] - w[0]);
                for node in nodes {
                    prop_assert!(tree.contains(node));
                    known.insert(node, stream(&runs[node.range()]));
                }
            }
            let composed = tree.evaluate(|node| known.get(&node).copied()).unwrap();
            prop_assert_eq!(bits(composed), bits(stream(&runs)));
        }
    }
}
