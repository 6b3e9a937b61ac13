"""Compiled (numba) loops of the re-weighting hot path: the per-epoch sums of the normal
equations and their layout in CSC order, the linearised ranges, the Gaussian cost and the
priors' cost and gradient.

Each replaces several numpy passes over the measurements by one, so a re-solve costs little
more than its sparse factorisation. They reproduce numpy's arithmetic bit for bit: the same
operations in the same order, and sums in the order of numpy's pairwise summation
(:func:`pairwise_sum`; ``np.add.reduceat`` adds a segment's first element to the pairwise sum
of the rest). The tests hold each to its numpy formulation with ``==``.
"""

from __future__ import annotations

import numpy as np

from bcead.jit import kernel

_BLOCK = 128
"""numpy's ``PW_BLOCKSIZE``: up to it, the pairwise sum is eight interleaved partial sums."""


@kernel
def _block_sum(a: np.ndarray, start: int, n: int) -> float:
    """numpy's pairwise sum of ``a[start:start + n]`` for ``n <= 128``: sequential below 8
    elements, else eight interleaved partial sums added as a tree, then the rest."""
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[start + i]
        return res
    r0, r1, r2, r3 = a[start], a[start + 1], a[start + 2], a[start + 3]
    r4, r5, r6, r7 = a[start + 4], a[start + 5], a[start + 6], a[start + 7]
    i = 8
    while i < n - (n % 8):
        k = start + i
        r0 += a[k]
        r1 += a[k + 1]
        r2 += a[k + 2]
        r3 += a[k + 3]
        r4 += a[k + 4]
        r5 += a[k + 5]
        r6 += a[k + 6]
        r7 += a[k + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[start + i]
        i += 1
    return res


@kernel
def pairwise_sum(a: np.ndarray, start: int, n: int) -> float:
    """Sum of ``a[start:start + n]`` in the order of numpy's pairwise summation (that of
    ``np.add.reduce`` on contiguous data): blocks of at most 128, halves above (the left one a
    multiple of 8). The halving runs on an explicit stack: numba cannot cache a recursion."""
    if n <= _BLOCK:
        return _block_sum(a, start, n)
    depth = 64
    s_start, s_n = np.empty(depth, np.int64), np.empty(depth, np.int64)
    s_stage, partial = np.zeros(depth, np.int64), np.empty(depth)
    top, n_partial = 0, 0
    s_start[0], s_n[0] = start, n
    while top >= 0:
        st, nn = s_start[top], s_n[top]
        if nn <= _BLOCK:
            partial[n_partial] = _block_sum(a, st, nn)
            n_partial += 1
            top -= 1
            continue
        half = nn // 2
        half -= half % 8
        stage = s_stage[top]
        s_stage[top] = stage + 1
        if stage < 2:               # push the left half, then the right one
            top += 1
            s_start[top] = st if stage == 0 else st + half
            s_n[top] = half if stage == 0 else nn - half
            s_stage[top] = 0
        else:                       # both halves summed: left + right
            n_partial -= 1
            partial[n_partial - 1] = partial[n_partial - 1] + partial[n_partial]
            top -= 1
    return partial[0]


@kernel
def weighted_epoch_sums(hT: np.ndarray, w00: np.ndarray, w01: np.ndarray, w10: np.ndarray,
                        w11: np.ndarray, e: np.ndarray, phase: bool, matrix: bool,
                        pair_i: np.ndarray, pair_j: np.ndarray, starts: np.ndarray,
                        chunks: np.ndarray, rows: np.ndarray, scratch: np.ndarray,
                        out: np.ndarray, coupling: np.ndarray, we_phase: np.ndarray) -> None:
    """Per-epoch sums into the rows of ``out`` (rows x epochs): with ``matrix``, ``total h_r``
    and the products ``(total h_i) h_j`` of the pairs, then (when ``e`` has rows) ``we h_r``.

    From the weights ``W`` (code and phase with ``phase``, else code only: ``W00`` alone) and
    the residual ``e``: ``total = W00 + 2 W01 + W11`` and ``we = (W e)_0 + (W e)_1`` per chunk
    into ``scratch``, ``coupling = W01 + W11`` (with ``matrix``) and ``we_phase = (W e)_1``
    for every measurement (phase only). Measurements are sorted by epoch, ``starts`` holds each
    epoch's first one; ``chunks`` (epoch bounds) cut them into pieces whose rows fit the
    cache-sized buffer ``rows``. Each sum is ``np.add.reduceat``'s: the segment's first element
    plus the pairwise sum of the rest."""
    n_meas = hT.shape[1]
    grad = e.shape[0] > 0
    for c in range(len(chunks) - 1):
        a, b = chunks[c], chunks[c + 1]
        m0 = starts[a]
        m1 = starts[b] if b < len(starts) else n_meas
        total, we = scratch[0, : m1 - m0], scratch[1, : m1 - m0]
        for m in range(m0, m1):
            k = m - m0
            if phase:
                if matrix:
                    total[k] = (w00[m] + 2.0 * w01[m]) + w11[m]
                    coupling[m] = w01[m] + w11[m]
                if grad:
                    e0, e1 = e[m, 0], e[m, 1]
                    p = w10[m] * e0 + w11[m] * e1
                    we[k] = (w00[m] * e0 + w01[m] * e1) + p
                    we_phase[m] = p
            else:
                total[k] = w00[m]
                if grad:
                    we[k] = w00[m] * e[m, 0]
        n_rows = _chunk_rows(hT, total if matrix else total[:0], we if grad else we[:0], m0, m1,
                             pair_i, pair_j, rows)
        _segment_sums(rows, n_rows, starts, a, b, m0, m1, out)


@kernel
def _chunk_rows(hT: np.ndarray, total: np.ndarray, we: np.ndarray, m0: int, m1: int,
                pair_i: np.ndarray, pair_j: np.ndarray, rows: np.ndarray) -> int:
    """The rows of measurements ``m0:m1`` (``total`` and ``we`` are theirs) into ``rows``;
    returns their number."""
    n_m = hT.shape[0]
    n_p = len(pair_i) if len(total) else 0
    first_we = n_m + n_p if len(total) else 0
    w = m1 - m0                      # 1-d views: contiguous loops numba vectorises
    if len(total):
        for r in range(n_m):
            _product(hT[r, m0:m1], total, rows[r, :w])
        for p in range(n_p):
            _product(rows[pair_i[p], :w], hT[pair_j[p], m0:m1], rows[n_m + p, :w])
    if len(we):
        for r in range(n_m):
            _product(hT[r, m0:m1], we, rows[first_we + r, :w])
    return first_we + (n_m if len(we) else 0)


@kernel
def _product(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = a * b`` (1-d)."""
    for k in range(len(out)):
        out[k] = a[k] * b[k]


@kernel
def _segment_sums(rows: np.ndarray, n_rows: int, starts: np.ndarray, a: int, b: int, m0: int,
                  m1: int, out: np.ndarray) -> None:
    """``out[:n_rows, a:b] = np.add.reduceat(rows[:n_rows, :m1 - m0], starts[a:b] - m0,
    axis=1)``, four rows at a time: their sums are independent."""
    for r in range(0, n_rows, 4):
        k = min(4, n_rows - r)
        v0, v1 = rows[r], rows[r + min(1, k - 1)]
        v2, v3 = rows[r + min(2, k - 1)], rows[r + k - 1]
        for e in range(a, b):
            s = starts[e] - m0
            n_rest = (starts[e + 1] if e + 1 < b else m1) - m0 - s - 1
            if 0 < n_rest < 8:           # sequential: a_0 + (a_1 + a_2 + ...)
                c0, c1, c2, c3 = v0[s + 1], v1[s + 1], v2[s + 1], v3[s + 1]
                for q in range(s + 2, s + 1 + n_rest):
                    c0 += v0[q]
                    c1 += v1[q]
                    c2 += v2[q]
                    c3 += v3[q]
                c0, c1, c2, c3 = v0[s] + c0, v1[s] + c1, v2[s] + c2, v3[s] + c3
            elif 0 < n_rest <= _BLOCK:
                c0 = v0[s] + _block_sum(v0, s + 1, n_rest)
                c1 = v1[s] + _block_sum(v1, s + 1, n_rest)
                c2 = v2[s] + _block_sum(v2, s + 1, n_rest)
                c3 = v3[s] + _block_sum(v3, s + 1, n_rest)
            elif n_rest:
                c0 = v0[s] + pairwise_sum(v0, s + 1, n_rest)
                c1 = v1[s] + pairwise_sum(v1, s + 1, n_rest)
                c2 = v2[s] + pairwise_sum(v2, s + 1, n_rest)
                c3 = v3[s] + pairwise_sum(v3, s + 1, n_rest)
            else:
                c0, c1, c2, c3 = v0[s], v1[s], v2[s], v3[s]
            out[r, e] = c0          # rows past n_rows repeat the last one: not written
            if k > 1:
                out[r + 1, e] = c1
            if k > 2:
                out[r + 2, e] = c2
            if k > 3:
                out[r + 3, e] = c3


@kernel
def arc_sums(amb: np.ndarray, w11: np.ndarray, out: np.ndarray) -> None:
    """``out`` = the per-arc sums of ``w11`` in measurement order (``np.bincount``'s)."""
    out[:] = 0.0
    for m in range(len(amb)):
        out[amb[m]] += w11[m]


@kernel
def lay_out(work: np.ndarray, source: np.ndarray, const: np.ndarray, hT: np.ndarray,
            coupling: np.ndarray, bits: int, values: np.ndarray) -> None:
    """The CSC values in one sequential pass: ``values[p] = work[source[p]] + const[i]`` (the
    ``i``-th such entry) where ``source[p] >= 0``, else the ambiguity-epoch entry
    ``hT[k, m] coupling[m] + 0.0`` (its constant part) of ``source[p] = -(m << bits | k) - 1``.
    """
    mask = (1 << bits) - 1
    i = 0
    for p in range(len(values)):
        src = source[p]
        if src >= 0:
            values[p] = work[src] + const[i]
            i += 1
        else:
            mk = -1 - src
            m = mk >> bits
            values[p] = hT[mk & mask, m] * coupling[m] + 0.0


@kernel
def add_at(values: np.ndarray, pos: np.ndarray, add: np.ndarray) -> None:
    """``np.add.at(values, pos, add)``: the relinearised motion factors' Hessian entries."""
    for i in range(len(pos)):
        values[pos[i]] += add[i]


@kernel
def odometry_terms(x: np.ndarray, index: np.ndarray, frames: np.ndarray, dt: np.ndarray,
                   delta: np.ndarray, variance: np.ndarray, phi: np.ndarray, kernel_code: int,
                   c: float, tri_a: np.ndarray, tri_b: np.ndarray, grad: np.ndarray,
                   hess: np.ndarray) -> float:
    """The odometry factors (:mod:`bcead.core.odometry`) at the flat state ``x`` in one pass:
    returns their cost (``0.5 r' W r``, or the kernel's loss: ``kernel_code`` 1 Huber, 2 Cauchy
    of constant ``c`` on the whitened norm), adds each factor's gradient ``J' W r`` into
    ``grad`` (by ``index``) and writes its ``J' W J`` lower triangle (pairs ``tri_a, tri_b``)
    into ``hess`` (91 per factor, factor by factor): the numpy form of
    ``OdometryFactors.linearize`` (tests/test_core_odometry.py)."""
    n_f = index.shape[0]
    n_pairs = len(tri_a)
    n_rows, n_local = index.shape[1] - 8, index.shape[1]      # 5 rows over 13 variables
    J = np.zeros((n_rows, n_local))
    r = np.empty(n_rows)
    w = np.empty(n_rows)
    v = np.empty(n_local)
    total = 0.0
    for i in range(n_f):
        for a in range(n_local):
            v[a] = x[index[i, a]]
        d0, d1, d2 = v[3] - v[0], v[4] - v[1], v[5] - v[2]
        e0 = frames[i, 0, 0] * d0 + frames[i, 0, 1] * d1 + frames[i, 0, 2] * d2
        e1 = frames[i, 1, 0] * d0 + frames[i, 1, 1] * d1 + frames[i, 1, 2] * d2
        e2 = frames[i, 2, 0] * d0 + frames[i, 2, 1] * d1 + frames[i, 2, 2] * d2
        h = 0.5 * (v[6] + v[7])
        cos, sin = np.cos(h), np.sin(h)
        fwd, left = cos * e0 + sin * e1, -sin * e0 + cos * e1
        dist, lat, vert, turn = delta[i, 0], delta[i, 1], delta[i, 2], delta[i, 3]
        half = 0.5 * turn
        chord = np.sin(half) / half if half != 0.0 else 1.0
        turned = 0.5 * (v[7] - v[6])
        sway = 2.0 * np.sin(turned)
        r[0] = fwd - (1.0 + v[8]) * dist * chord
        r[1] = left - sway * v[9] - lat
        r[2] = e2 - v[10] * dist - vert
        r[3] = v[7] - v[6] - turn + v[11] * dt[i]
        r[4] = v[12] - phi[i] * v[10]
        chi2 = 0.0
        for j in range(n_rows):
            chi2 += r[j] * r[j] / variance[i, j]
        weight, loss = 1.0, 0.5 * chi2
        if kernel_code == 1:
            norm = np.sqrt(chi2)
            if norm > c:
                weight, loss = c / norm, c * norm - 0.5 * c * c
        elif kernel_code == 2:
            weight = c * c / (c * c + chi2)
            loss = 0.5 * c * c * np.log1p(chi2 / (c * c))
        total += loss
        for j in range(n_rows):
            w[j] = weight / variance[i, j]
        J[:, :] = 0.0
        for k in range(3):
            along = cos * frames[i, 0, k] + sin * frames[i, 1, k]
            across = -sin * frames[i, 0, k] + cos * frames[i, 1, k]
            J[0, k], J[0, 3 + k] = -along, along
            J[1, k], J[1, 3 + k] = -across, across
            J[2, k], J[2, 3 + k] = -frames[i, 2, k], frames[i, 2, k]
        J[0, 6] = J[0, 7] = 0.5 * left
        turning = np.cos(turned) * v[9]
        J[1, 6], J[1, 7] = -0.5 * fwd + turning, -0.5 * fwd - turning
        J[0, 8] = -dist * chord
        J[1, 9] = -sway
        J[2, 10] = -dist
        J[3, 6], J[3, 7], J[3, 11] = -1.0, 1.0, dt[i]
        J[4, 10], J[4, 12] = -phi[i], 1.0
        for a in range(n_local):
            g = 0.0
            for j in range(n_rows):
                g += J[j, a] * w[j] * r[j]
            grad[index[i, a]] += g
        for t in range(n_pairs):
            a, b = tri_a[t], tri_b[t]
            acc = 0.0
            for j in range(n_rows):
                acc += J[j, a] * w[j] * J[j, b]
            hess[i * n_pairs + t] = acc
    return total


@kernel
def ranges(flat: np.ndarray, base: np.ndarray, sat_t: np.ndarray, tail_t: np.ndarray,
           omega: float, c_light: float, isb_col: np.ndarray, tropo_map: np.ndarray,
           tropo_col: int, amb: np.ndarray, arc: np.ndarray, z: np.ndarray, hT: np.ndarray,
           r: np.ndarray) -> None:
    """Linearised ranges of every measurement: unit vectors into ``hT[:3]`` (the rest of
    ``h``, ``tail_t``, into ``hT[3:]``) and ``h(x) - z`` into ``r``, in the order of
    operations of the former numpy form of :meth:`StandardModel.linearize`.

    ``flat``: epoch states ``[x, y, z, clock, ...]``, a measurement's from ``base`` on;
    ``omega``, ``c_light``: the Sagnac correction ``omega (sx py - sy px) / c_light``
    (``omega = 0``: none); ``isb_col``: its offset state or -1; ``tropo_map`` /
    ``tropo_col``: mapping function and state of the zenith delay (-1: none); ``amb`` /
    ``arc``: ambiguities and each measurement's arc (phase, ``r[:, 1]``).
    """
    for m in range(hT.shape[1]):
        b = base[m]
        px, py, pz = flat[b], flat[b + 1], flat[b + 2]
        sx, sy, sz = sat_t[0, m], sat_t[1, m], sat_t[2, m]
        dx, dy, dz = px - sx, py - sy, pz - sz
        rng = np.sqrt((dx * dx + dz * dz) + dy * dy)
        h0, h1, h2 = dx / rng, dy / rng, dz / rng
        if omega != 0.0:
            rng = rng + omega * (sx * py - sy * px) / c_light
            h0 = h0 - omega * sy / c_light
            h1 = h1 + omega * sx / c_light
        hT[0, m], hT[1, m], hT[2, m] = h0, h1, h2
        for k in range(tail_t.shape[0]):
            hT[3 + k, m] = tail_t[k, m]
        rest = flat[b + 3]
        if isb_col[m] >= 0:
            rest += flat[b + isb_col[m]]
        if tropo_col >= 0:
            rest += tropo_map[m] * flat[b + tropo_col]
        pred = rng + rest
        r[m, 0] = pred - z[m, 0]
        if r.shape[1] == 2:
            r[m, 1] = (pred + amb[arc[m]]) - z[m, 1]


@kernel
def mahalanobis(e: np.ndarray, shift: np.ndarray, w00: np.ndarray, w01: np.ndarray,
                w11: np.ndarray, out: np.ndarray) -> None:
    """``out[m] = e_m' W_m e_m`` of ``e + shift`` (``shift`` with no rows: none), the closed
    form of :func:`bcead.core.noise.mahalanobis2` (``w01``, ``w11`` unused for code only)."""
    n, d = e.shape
    shifted = shift.shape[0] > 0
    for m in range(n):
        e0 = e[m, 0] + shift[m, 0] if shifted else e[m, 0]
        if d == 1:
            out[m] = w00[m] * (e0 * e0)
        else:
            e1 = e[m, 1] + shift[m, 1] if shifted else e[m, 1]
            out[m] = ((w00[m] * e0) * e0 + ((2.0 * w01[m]) * e0) * e1) + (w11[m] * e1) * e1


@kernel
def gaussian_cost(e: np.ndarray, shift: np.ndarray, w00: np.ndarray, w01: np.ndarray,
                  w11: np.ndarray) -> float:
    """``0.5 sum (e + shift)' W (e + shift)``, summed as ``np.sum`` does."""
    m2 = np.empty((1, e.shape[0]))
    mahalanobis(e, shift, w00, w01, w11, m2[0])
    return 0.5 * pairwise_sum(m2[0], 0, e.shape[0])


@kernel
def prior_cost(x: np.ndarray, n_s: int, mean0: np.ndarray, var0: np.ndarray,
               rw_var: np.ndarray, amb_mean: np.ndarray, amb_var: np.ndarray) -> float:
    """``0.5 sum r^2 / var`` of the first-epoch prior, the random walk (``rw_var``: one row
    per step) and the ambiguity priors, each term summed as ``np.sum`` does."""
    n_step = rw_var.size
    cut = n_step + n_s
    first = np.empty(n_s)
    for s in range(n_s):
        d = x[s] - mean0[s]
        first[s] = (d * d) / var0[s]
    walk = np.empty(n_step)
    flat_var = rw_var.ravel()
    for i in range(n_step):
        d = x[i + n_s] - x[i]
        walk[i] = (d * d) / flat_var[i]
    n_amb = len(amb_mean)
    amb = np.empty(n_amb)
    for a in range(n_amb):
        d = x[cut + a] - amb_mean[a]
        amb[a] = (d * d) / amb_var[a]
    total = pairwise_sum(first, 0, n_s)
    total += pairwise_sum(walk, 0, n_step)
    total += pairwise_sum(amb, 0, n_amb)
    return 0.5 * total


@kernel
def prior_gradient(x: np.ndarray, n_s: int, mean0: np.ndarray, var0: np.ndarray,
                   rw_var: np.ndarray, amb_mean: np.ndarray, amb_var: np.ndarray,
                   grad: np.ndarray) -> None:
    """Gradient of :func:`prior_cost` into ``grad``, term by term in numpy's order: the prior
    on ``0``, then minus and plus each random-walk step, then the ambiguity priors."""
    n_step = rw_var.size
    cut = n_step + n_s
    flat_var = rw_var.ravel()
    grad[:] = 0.0
    for s in range(n_s):
        grad[s] += (x[s] - mean0[s]) / var0[s]
    for i in range(n_step):
        grad[i] -= (x[i + n_s] - x[i]) / flat_var[i]
    for i in range(n_step):
        grad[i + n_s] += (x[i + n_s] - x[i]) / flat_var[i]
    for a in range(len(amb_mean)):
        grad[cut + a] += (x[cut + a] - amb_mean[a]) / amb_var[a]


@kernel
def gradient_values(sums: np.ndarray, n_s: int, amb: np.ndarray, we_phase: np.ndarray,
                    prior: np.ndarray, out: np.ndarray) -> None:
    """``out = g - prior`` with ``g`` the epoch states' ``-sums`` (rows: measured states;
    the others 0) and the ambiguities' ``-bincount(amb, we_phase)``."""
    n_m, n_e = sums.shape
    cut = n_e * n_s
    for e in range(n_e):
        for s in range(n_s):
            g = -sums[s, e] if s < n_m else 0.0
            out[e * n_s + s] = g - prior[e * n_s + s]
    n_amb = len(out) - cut
    if n_amb:
        phase = np.zeros(n_amb)
        for m in range(len(amb)):
            phase[amb[m]] += we_phase[m]
        for a in range(n_amb):
            out[cut + a] = -phase[a] - prior[cut + a]


@kernel
def largest_step(delta: np.ndarray, n_epochs: int, n_s: int) -> float:
    """``max |dp|^2`` over the epochs' position steps (``delta[:3]`` of each state; 0 for
    none; NaN if any is), each ``(dx^2 + dy^2) + dz^2`` as ``np.sum(axis=1)`` adds them."""
    top = 0.0
    for e in range(n_epochs):
        k = e * n_s
        d2 = (delta[k] * delta[k] + delta[k + 1] * delta[k + 1]) + delta[k + 2] * delta[k + 2]
        if d2 != d2:
            return d2
        top = max(top, d2)
    return top
