"""Boruvka's step between the connected components of a point set, on a compiled kd-tree.

:func:`nearest_outsiders` finds, for every component, its closest pair (member, outsider) in
Euclidean distance: the edge Boruvka's minimum-spanning-tree algorithm adds for it. One
median-split kd-tree of all points (:func:`build_tree`) serves every round. Before a round each
node is marked with the component of its points when they all share one; searches skip the
nodes of their own component and every node farther than the best pair the component has so far
(the pruning of the single-tree Boruvka of March, Ram & Gray, "Fast Euclidean minimum spanning
tree", KDD 2010). The points of the leaves that hold several components search first, one by
one: they lie where components meet and give tight bounds. Every leaf of one component then
gathers, once, the leaves whose boxes come closer to its box than that bound, and only its
points' distances to those leaves' outsiders are computed: a large component's interior costs a
box test instead of a search around a hole.

Ties are broken as a search of every member in index order would: the lowest member index among
the closest pairs, then the lowest outsider index.
"""

from __future__ import annotations

import numpy as np

from bcead.jit import kernel

LEAF_SIZE = 8
"""Most points per kd-tree leaf."""


@kernel
def build_tree(pts: np.ndarray, leaf_size: int):
    """Median-split kd-tree of ``pts`` (N, D): point order and, per node, its range in that
    order, its children (-1 for a leaf) and its bounding box. Children follow their parent."""
    n, d = pts.shape
    cap = 2 * n + 1  # a binary tree of at most n leaves
    order = np.arange(n)
    start = np.empty(cap, np.int64)
    end = np.empty(cap, np.int64)
    left = np.full(cap, -1, np.int64)
    right = np.full(cap, -1, np.int64)
    lo = np.empty((cap, d))
    hi = np.empty((cap, d))
    stack = np.empty(cap, np.int64)
    start[0], end[0], n_nodes, top = 0, n, 1, 0
    stack[0] = 0
    while top >= 0:
        node = stack[top]
        top -= 1
        s, e = start[node], end[node]
        for k in range(d):
            lo[node, k] = pts[order[s], k]
            hi[node, k] = pts[order[s], k]
        for m in range(s + 1, e):
            for k in range(d):
                v = pts[order[m], k]
                lo[node, k] = min(lo[node, k], v)
                hi[node, k] = max(hi[node, k], v)
        if e - s <= leaf_size:
            continue
        dim = int(np.argmax(hi[node] - lo[node]))
        if not hi[node, dim] > lo[node, dim]:
            continue  # all points coincide: a leaf however many
        segment = order[s:e].copy()
        order[s:e] = segment[np.argsort(pts[segment, dim], kind="mergesort")]
        mid = (s + e) // 2
        for child, (cs, ce) in enumerate(((s, mid), (mid, e))):
            start[n_nodes], end[n_nodes] = cs, ce
            if child == 0:
                left[node] = n_nodes
            else:
                right[node] = n_nodes
            top += 1
            stack[top] = n_nodes
            n_nodes += 1
    return order, start[:n_nodes], end[:n_nodes], left[:n_nodes], right[:n_nodes], \
        lo[:n_nodes], hi[:n_nodes]


@kernel
def _box_distance2(pts: np.ndarray, i: int, lo: np.ndarray, hi: np.ndarray, node: int) -> float:
    """Squared distance of point i to the bounding box of ``node`` (0 inside)."""
    total = 0.0
    for k in range(pts.shape[1]):
        v = pts[i, k]
        if v < lo[node, k]:
            gap = lo[node, k] - v
            total += gap * gap
        elif v > hi[node, k]:
            gap = v - hi[node, k]
            total += gap * gap
    return total


@kernel
def _node_labels(labels, order, start, end, left, right) -> np.ndarray:
    """The component of every node whose points all share one, else -1 (children first)."""
    out = np.full(start.size, -1, np.int64)
    for node in range(start.size - 1, -1, -1):
        if left[node] >= 0:
            a, b = out[left[node]], out[right[node]]
            out[node] = a if a == b else -1
            continue
        first = labels[order[start[node]]]
        same = True
        for m in range(start[node] + 1, end[node]):
            if labels[order[m]] != first:
                same = False
                break
        out[node] = first if same else -1
    return out


@kernel
def _distance2(pts: np.ndarray, i: int, j: int) -> float:
    total = 0.0
    for k in range(pts.shape[1]):
        diff = pts[i, k] - pts[j, k]
        total += diff * diff
    return total


@kernel
def _offer(best, best_i, best_j, c: int, d2: float, i: int, j: int) -> None:
    """Keep (i, j) as component c's pair if closer, or as close with a lower (i, j)."""
    if d2 < best[c] or (d2 == best[c] and (i < best_i[c] or (i == best_i[c] and j < best_j[c]))):
        best[c], best_i[c], best_j[c] = d2, i, j


@kernel
def _box_box2(lo: np.ndarray, hi: np.ndarray, a: int, b: int) -> float:
    """Squared distance between the bounding boxes of nodes a and b (0 if they meet)."""
    total = 0.0
    for k in range(lo.shape[1]):
        gap = max(lo[a, k] - hi[b, k], lo[b, k] - hi[a, k], 0.0)
        total += gap * gap
    return total


@kernel
def _search(pts, labels, i, order, start, end, left, right, lo, hi, node_label, best, best_i,
            best_j, stack) -> None:
    """Offer point i's pairs with every outsider closer than its component's best pair."""
    c = labels[i]
    top = 0
    stack[0] = 0
    while top >= 0:
        node = stack[top]
        top -= 1
        if node_label[node] == c or _box_distance2(pts, i, lo, hi, node) > best[c]:
            continue
        if left[node] < 0:
            for m in range(start[node], end[node]):
                j = order[m]
                if labels[j] != c:
                    _offer(best, best_i, best_j, c, _distance2(pts, i, j), i, j)
            continue
        near, far = left[node], right[node]
        if _box_distance2(pts, i, lo, hi, far) < _box_distance2(pts, i, lo, hi, near):
            near, far = far, near
        stack[top + 1] = far
        stack[top + 2] = near
        top += 2


@kernel
def _nearest(pts, labels, n_labels, order, start, end, left, right, lo, hi):
    node_label = _node_labels(labels, order, start, end, left, right)
    best = np.full(n_labels, np.inf)
    best_i = np.full(n_labels, -1, np.int64)
    best_j = np.full(n_labels, -1, np.int64)
    stack = np.empty(2 * start.size + 2, np.int64)
    near_leaves = np.empty(start.size, np.int64)
    for q in range(start.size):  # mixed leaves first, a search per point: tight bounds
        if left[q] < 0 and node_label[q] < 0:
            for m in range(start[q], end[q]):
                _search(pts, labels, order[m], order, start, end, left, right, lo, hi,
                        node_label, best, best_i, best_j, stack)
    for q in range(start.size):  # then the leaves of one component
        c = node_label[q]
        if left[q] >= 0 or c < 0:
            continue
        # one component: the leaves whose boxes lie closer to this one's than its best pair
        n_near, top = 0, 0
        stack[0] = 0
        while top >= 0:
            node = stack[top]
            top -= 1
            if node_label[node] == c or _box_box2(lo, hi, q, node) > best[c]:
                continue
            if left[node] < 0:
                near_leaves[n_near] = node
                n_near += 1
            else:
                stack[top + 1] = left[node]
                stack[top + 2] = right[node]
                top += 2
        for m in range(start[q], end[q]):
            i = order[m]
            for r in range(n_near):
                node = near_leaves[r]
                if _box_distance2(pts, i, lo, hi, node) > best[c]:
                    continue
                for mm in range(start[node], end[node]):
                    j = order[mm]
                    if labels[j] != c:
                        _offer(best, best_i, best_j, c, _distance2(pts, i, j), i, j)
    return best_i, best_j


def nearest_outsiders(pts: np.ndarray, labels: np.ndarray, tree: tuple) -> list[tuple[int, int]]:
    """Per component (in ascending label order), its closest pair to another one as
    ``(low index, high index)``; ``tree`` is :func:`build_tree` of ``pts``."""
    uniq, compact = np.unique(labels, return_inverse=True)
    best_i, best_j = _nearest(np.ascontiguousarray(pts, dtype=float), compact.astype(np.int64),
                              len(uniq), *tree)
    return [(int(min(a, b)), int(max(a, b))) for a, b in zip(best_i, best_j, strict=True)]
