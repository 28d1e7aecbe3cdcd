"""The compiled semi-mixed cell search of mixedvolume.py (numba): the supports grouped, equal
supports once (S_1..S_r with multiplicities k_1..k_r, sum n), one lifting each; a fine mixed
cell of type (k_1..k_r) picks a lower k_j-simplex (k_j + 1 points) of every S_j, all minimising
<p, alpha> + w_j(p) at one inner normal alpha, their n difference vectors independent (Gao-Li's
MixedVol and DEMiCs treat repeated supports so; written here from the papers).

The pieces are cells_kernel's (the Householder elimination of one equation, the LPs of
lp_kernel, the rows of a lower edge, the relation table, the one-point test); the tree is
another: a node chooses one more point of one support. A support not started yet is started by
one of its lower edges (a, b), a < b; a started support with face {a_0 < ... < a_l} is extended
by a point c > a_l such that the face with c still fits the node. Every simplex is reached once,
its points in increasing order. Each step adds one equation <c - a_0, alpha> = w(a_0) - w(c);
the inequalities of a face are those of its first edge (a_0 minimises the support's lifted
values: the rows of the points joined to both a_0 and a_1 by lower edges bound the edge's normal
cone, and the face's cone is that cone cut by the face's equations).

Dynamic enumeration as in cells_kernel.search: at every node each candidate of every support
with room left (its edges if not started, else its extension points) that was feasible at the
parent is tested against the node (an LP), after cheap filters: for the support just started by
(a, b) a point c needs both edges (a, c) and (b, c) feasible at the parent, for one just
extended by a point p, c must have been a feasible extension at the parent and joined to p by a
lower edge; for a support not started, the relation table with the edge just chosen and the
one-point test of both ends. A node where some support has no candidate left is dead; else its
children are the candidates of the support with the fewest. An "infeasible" is said only with a
margin (lp_kernel), unsure answers keep the branch: the search can only return too many
candidate cells, never too few; the caller checks each from scratch.

One support only (r = 1): `pivot_cells` walks the regular triangulation from the first simplex
the search finds, across facets, no LP. `check_cells` checks candidate cells from scratch
(exact determinant, alpha from the cell's equations, every slack) for the caller.

Supports are given concatenated: points P (rows, n), liftings W, support j owning the rows
off[j]:off[j+1], multiplicity kk[j]; its lower edges edges[eoff[j]:eoff[j+1]] (global rows, a
point per edge from cells_kernel.lower_edges in normals).
"""

from __future__ import annotations

import numpy as np

from .cells_kernel import (
    LOOK_MAX,
    MAX_TABLE,
    _edge_rows,
    _eliminate,
    _feasible_point,
    _related,
    _to_point,
)
from .lp_kernel import FEASIBLE, INFEASIBLE, njit


@njit(cache=True)
def _test(P, W, off, edges, ne, t, idx, a0, alpha0, basis, d, R, Rh, cnt, adj, v, a1, b1,
          tpt, out):
    """Test candidate idx of support t at the node alpha0 + basis[:, :d] t (rows R[:cnt]):
    an edge (idx < ne: its equation and rows) or the point idx - ne extending the face whose
    first point is a0 (its equation only). -1: its direction lies in the span already fixed
    (no LP); else INFEASIBLE, UNSURE, or FEASIBLE with a point of the child in out."""
    n = P.shape[1]
    if idx < ne:
        cc, dd = edges[idx, 0], edges[idx, 1]
    else:
        cc, dd = a0, idx - ne
    for i in range(n):
        v[i] = P[dd, i] - P[cc, i]
    if not _eliminate(alpha0, basis, d, v, W[cc] - W[dd], a1, b1):
        return -1
    nr = cnt
    if idx < ne:
        nr = _edge_rows(P, W, off[t], off[t + 1], cc, dd, R, Rh, cnt, adj)
    res = _feasible_point(R, Rh, nr, a1, b1, d - 1, tpt)
    if res == FEASIBLE:
        for i in range(n):
            x = a1[i]
            for k in range(d - 1):
                x += b1[i, k] * tpt[k]
            out[i] = x
    return res


@njit(cache=True)
def search(P, W, off, kk, edges, eoff, normals, max_lps, max_cells=0):
    """Depth-first search for the fine mixed cells of type kk (module docstring). Returns the
    candidate cells (cells, n + r): per support j its kk[j] + 1 global point rows, ascending,
    the supports one after another; the LPs; and stopped: True when max_lps >= 0 and more than
    max_lps LPs were solved, the search left unfinished (the cells so far returned); max_lps
    < 0: no limit. max_cells > 0: stop at that many candidate cells (stopped stays False)."""
    r = len(off) - 1
    n = P.shape[1]
    ne = len(edges)
    npt = P.shape[0]
    nc = ne + npt                 # candidates: the edges, then the points (ne + row)
    use_rel = r > 1 and ne <= MAX_TABLE
    rel = np.full((ne, ne) if use_rel else (0, 0), -1, np.int8)
    esup = np.empty(ne, np.int64)
    for j in range(r):
        esup[eoff[j]:eoff[j + 1]] = j
    adj = np.zeros((npt, npt), np.bool_)
    eidx = np.full((npt, npt), -1, np.int64)
    for e in range(ne):
        a, b = edges[e, 0], edges[e, 1]
        adj[a, b] = adj[b, a] = True
        eidx[a, b] = eidx[b, a] = e
    foff = np.zeros(r + 1, np.int64)
    kmax = 0
    for j in range(r):
        foff[j + 1] = foff[j] + kk[j] + 1
        kmax = max(kmax, kk[j])
    width = foff[r]
    R2 = np.empty((npt, n))
    Rh2 = np.empty(npt)
    work_a = np.empty((2, n))
    work_b = np.empty((2, n, n))
    cap = 64
    cells = np.empty((cap, width), np.int64)
    ncells = 0
    lps = 0
    alpha0 = np.zeros((n + 1, n))
    basis = np.zeros((n + 1, n, n))
    basis[0] = np.eye(n)
    fmask = np.zeros((n + 1, nc), np.bool_)      # fmask[D, g]: g feasible at node D
    fok = np.zeros((n + 1, nc), np.bool_)        # fpt[D, g] holds a point of node D + g
    fpt = np.zeros((n + 1, nc, n))
    fcnt = np.zeros((n + 1, r), np.int64)        # candidates per support at node D
    for j in range(r):
        fcnt[0, j] = eoff[j + 1] - eoff[j]
    for e in range(ne):
        fmask[0, e] = True
        fok[0, e] = True
        fpt[0, e] = normals[e]
    RL = np.empty((n + 1, npt, n))               # RL[D][:cnt[D]]: the rows of node D
    RhL = np.empty((n + 1, npt))
    rowok = np.zeros((n + 1, npt), np.bool_)     # rowok[D, p]: p gives a row at node D
    cnt = np.zeros(n + 1, np.int64)
    face = np.zeros((r, kmax + 1), np.int64)     # face[j, :nf[j]]: the points of support j
    nf = np.zeros(r, np.int64)
    sup = np.zeros(n, np.int64)                  # sup[L]: the support branched on at level L
    nfl = np.zeros(n, np.int64)                  # nf[sup[L]] at node L
    cand = np.zeros((n, nc), np.int64)
    ncand = np.zeros(n, np.int64)
    ptr = np.zeros(n, np.int64)
    order = np.zeros(r, np.int64)
    pmask = np.zeros((n + 1, npt), np.bool_)     # pmask[D, p]: p's cone meets node D
    pstamp = np.full((n + 1, npt), -1, np.int64)  # the node pmask[D, p] belongs to
    node = 0
    nid = np.zeros(n + 1, np.int64)
    v = np.empty(n)
    tpt = np.empty(n)
    a1 = np.empty(n)
    b1 = np.empty((n, n))
    out = np.empty(n)

    best, bs = -1, -1
    for j in range(r):
        c = fcnt[0, j]
        if best < 0 or c < best:
            best, bs = c, j
    if best <= 0:
        return cells[:0].copy(), lps, False
    sup[0] = bs
    nfl[0] = 0
    for e in range(eoff[bs], eoff[bs + 1]):
        cand[0, ncand[0]] = e
        ncand[0] += 1
    L = 0
    while L >= 0:
        if max_lps >= 0 and lps > max_lps:
            return cells[:ncells].copy(), lps, True
        s = sup[L]
        if ptr[L] >= ncand[L]:
            nf[s] = nfl[L]
            L -= 1
            continue
        f = cand[L, ptr[L]]
        ptr[L] += 1
        if f < ne:
            ea, eb = edges[f, 0], edges[f, 1]
        else:
            ea, eb = face[s, 0], f - ne
        for i in range(n):
            v[i] = P[eb, i] - P[ea, i]
        D = L + 1
        if not _eliminate(alpha0[L], basis[L], n - L, v, W[ea] - W[eb], alpha0[D], basis[D]):
            continue
        if f < ne:
            face[s, 0] = ea
            face[s, 1] = eb
            nf[s] = 2
        else:
            face[s, nfl[L]] = eb
            nf[s] = nfl[L] + 1
        if fok[L, f]:
            _to_point(alpha0[D], basis[D], n - D, fpt[L, f])
        if D == n:
            if ncells == cap:
                bigger = np.empty((2 * cap, width), np.int64)
                bigger[:cap] = cells
                cells = bigger
                cap *= 2
            for j in range(r):
                for q in range(kk[j] + 1):
                    cells[ncells, foff[j] + q] = face[j, q]
            ncells += 1
            if ncells == max_cells:
                return cells[:ncells].copy(), lps, False
            continue
        # the node's rows: for every started support, its first point against each point
        # joined by lower edges to every point of its face (the facets of the face's normal
        # cone are the faces one point larger)
        for p in range(npt):
            rowok[D, p] = rowok[L, p]
        for p in range(off[s], off[s + 1]):
            if f < ne:
                rowok[D, p] = adj[ea, p] and adj[eb, p]
            else:
                rowok[D, p] = rowok[L, p] and adj[eb, p]
        R = RL[D]
        Rh = RhL[D]
        k = 0
        for t in range(r):
            if nf[t] == 0:
                continue
            a0 = face[t, 0]
            for p in range(off[t], off[t + 1]):
                if rowok[D, p]:
                    for i in range(n):
                        R[k, i] = P[a0, i] - P[p, i]
                    Rh[k] = W[p] - W[a0]
                    k += 1
        cnt[D] = k
        node += 1
        nid[D] = node
        # the supports with room left, fewest candidates at the parent first
        m = 0
        for t in range(r):
            if nf[t] < kk[t] + 1:
                q = m
                while q > 0 and fcnt[L, order[q - 1]] > fcnt[L, t]:
                    order[q] = order[q - 1]
                    q -= 1
                order[q] = t
                m += 1
        d = n - D
        best, bs = -1, -1
        bs_look = True
        for q in range(m):
            t = order[q]
            c = 0
            if nf[t] == 0:
                # not started: its edges
                look = D == 1 or fcnt[L, t] <= LOOK_MAX
                for g in range(eoff[t], eoff[t + 1]):
                    ok = fmask[L, g]
                    fok[D, g] = False
                    edge_f = f < ne and use_rel
                    if ok and edge_f and D > 1:
                        if rel[f, g] < 0:
                            lps += 1
                            rr = _related(P, W, off, edges, normals, esup, adj, f, g, R2, Rh2,
                                          work_a, work_b)
                            rel[f, g] = rel[g, f] = 1 if rr else 0
                        ok = rel[f, g] == 1
                    known = D == 1 and edge_f and rel[f, g] >= 0
                    if ok and known:
                        ok = rel[f, g] == 1             # known already: no LP (and no point)
                    elif ok and look:
                        cc, dd = edges[g, 0], edges[g, 1]
                        if D > 1:
                            # one-point tests first: both ends' vertex cones must meet the node
                            for p in (cc, dd):
                                if pstamp[D, p] != node:
                                    pstamp[D, p] = node
                                    pok = L < 2 or pstamp[L, p] != nid[L] or pmask[L, p]
                                    if pok:
                                        nr = _edge_rows(P, W, off[t], off[t + 1], p, p, R, Rh,
                                                        cnt[D], adj)
                                        lps += 1
                                        pok = _feasible_point(R, Rh, nr, alpha0[D], basis[D],
                                                              d, tpt) != INFEASIBLE
                                    pmask[D, p] = pok
                            ok = pmask[D, cc] and pmask[D, dd]
                        if ok:
                            res = _test(P, W, off, edges, ne, t, g, 0, alpha0[D], basis[D], d,
                                        R, Rh, cnt[D], adj, v, a1, b1, tpt, out)
                            if res >= 0:
                                lps += 1
                            if res == -1 or res == INFEASIBLE:
                                ok = False
                            elif res == FEASIBLE:
                                fok[D, g] = True
                                fpt[D, g] = out
                    if D == 1 and edge_f and rel[f, g] < 0:
                        rel[f, g] = rel[g, f] = 1 if ok else 0
                    fmask[D, g] = ok
                    if ok:
                        c += 1
            else:
                # started: the points after its last one
                last = face[t, nf[t] - 1]
                need = kk[t] + 1 - nf[t]
                look = t == s or fcnt[L, t] <= LOOK_MAX
                for p in range(last + 1, off[t + 1]):
                    g = ne + p
                    fok[D, g] = False
                    if t != s:
                        ok = fmask[L, g]
                    elif f < ne:
                        e1, e2 = eidx[ea, p], eidx[eb, p]
                        ok = e1 >= 0 and e2 >= 0 and fmask[L, e1] and fmask[L, e2]
                    else:
                        ok = fmask[L, g] and adj[eb, p]
                    fmask[D, g] = ok
                    if ok:
                        c += 1
                if look and c >= need:
                    # the LPs, until too few candidates are left for the missing points
                    for p in range(last + 1, off[t + 1]):
                        g = ne + p
                        if not fmask[D, g]:
                            continue
                        res = _test(P, W, off, edges, ne, t, g, face[t, 0], alpha0[D],
                                    basis[D], d, R, Rh, cnt[D], adj, v, a1, b1, tpt, out)
                        if res >= 0:
                            lps += 1
                        if res == -1 or res == INFEASIBLE:
                            fmask[D, g] = False
                            c -= 1
                            if c < need:
                                break
                        elif res == FEASIBLE:
                            fok[D, g] = True
                            fpt[D, g] = out
            fcnt[D, t] = c
            # the candidates the rest of a cell needs: every edge of a kk[t]-simplex, or the
            # points still missing from the face (each a candidate here); the children:
            # every edge, or the points that leave enough larger ones after them
            if nf[t] == 0:
                need = kk[t] * (kk[t] + 1) // 2
                kids = c
            else:
                need = kk[t] + 1 - nf[t]
                kids = c - need + 1
            if c < need:
                best = 0
                break
            if best < 0 or kids < best:
                best, bs = kids, t
                bs_look = look
        if best > 0 and not bs_look:
            # a large support, only filtered so far: its candidates' own LPs now (the children)
            c = 0
            if nf[bs] == 0:
                lo, hi = eoff[bs], eoff[bs + 1]
            else:
                lo, hi = ne + face[bs, nf[bs] - 1] + 1, ne + off[bs + 1]
            a0 = face[bs, 0]
            for g in range(lo, hi):
                if not fmask[D, g]:
                    continue
                res = _test(P, W, off, edges, ne, bs, g, a0, alpha0[D], basis[D], d, R, Rh,
                            cnt[D], adj, v, a1, b1, tpt, out)
                if res >= 0:
                    lps += 1
                ok = res != -1 and res != INFEASIBLE
                if res == FEASIBLE:
                    fok[D, g] = True
                    fpt[D, g] = out
                fmask[D, g] = ok
                if ok:
                    c += 1
            fcnt[D, bs] = c
            if nf[bs] == 0:
                best = c if c >= kk[bs] * (kk[bs] + 1) // 2 else 0
            else:
                best = c - (kk[bs] - nf[bs])
        if best <= 0:
            continue
        L = D
        sup[L] = bs
        nfl[L] = nf[bs]
        ncand[L] = 0
        ptr[L] = 0
        if nf[bs] == 0:
            lo, hi = eoff[bs], eoff[bs + 1]
        else:
            lo, hi = ne + face[bs, nf[bs] - 1] + 1, ne + off[bs + 1]
        for g in range(lo, hi):
            if fmask[L, g]:
                cand[L, ncand[L]] = g
                ncand[L] += 1
        if nf[bs] > 0:
            ncand[L] -= kk[bs] - nf[bs]      # a next point needs the missing ones after it
    return cells[:ncells].copy(), lps, False


@njit(cache=True)
def _int_det(m):
    """Exact determinant of a square int64 matrix (fraction-free Bareiss elimination, in place)
    and whether it is exact: False when an entry grew past 2^31 (an int64 product could
    overflow; the caller recomputes it in Python integers)."""
    n = m.shape[0]
    sign, prev = 1, 1
    lim = 1 << 31
    for k in range(n - 1):
        if m[k, k] == 0:
            sw = -1
            for i in range(k + 1, n):
                if m[i, k] != 0:
                    sw = i
                    break
            if sw < 0:
                return 0, True
            for j in range(n):
                x = m[k, j]
                m[k, j] = m[sw, j]
                m[sw, j] = x
            sign = -sign
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                x = (m[i, j] * m[k, k] - m[i, k] * m[k, j]) // prev
                if x > lim or x < -lim:
                    return 0, False
                m[i, j] = x
        prev = m[k, k]
    return sign * m[n - 1, n - 1] if n else 1, True


@njit(cache=True)
def _solve(a, b):
    """x with a x = b (a square, nonsingular; Gaussian elimination with partial pivoting; a
    and b are overwritten)."""
    n = len(b)
    for k in range(n):
        piv = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[piv, k]):
                piv = i
        if piv != k:
            for j in range(n):
                x = a[k, j]
                a[k, j] = a[piv, j]
                a[piv, j] = x
            x = b[k]
            b[k] = b[piv]
            b[piv] = x
        for i in range(k + 1, n):
            f = a[i, k] / a[k, k]
            if f != 0.0:
                for j in range(k, n):
                    a[i, j] -= f * a[k, j]
                b[i] -= f * b[k]
    x = np.empty(n)
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= a[k, j] * x[j]
        x[k] = s / a[k, k]
    return x


@njit(cache=True)
def check_cells(Pi, P, W, off, kk, cells):
    """Check candidate cells from scratch (the rows of `search`'s answer): per cell its
    determinant (exact; `exact` False where Bareiss could overflow int64: recompute), the inner
    normal alpha solved from its n equations, and the worst relative slack over every support's
    other points (<p - f_0, alpha> + w(p) - w(f_0), divided by 1 + the largest |lifted value|
    of that support; inf when no point is left over). Pi: the points as int64."""
    nc = len(cells)
    n = P.shape[1]
    r = len(off) - 1
    dets = np.zeros(nc, np.int64)
    exact = np.ones(nc, np.bool_)
    worst = np.full(nc, np.inf)
    alphas = np.zeros((nc, n))
    e = np.empty((n, n), np.int64)
    ef = np.empty((n, n))
    rhs = np.empty(n)
    inface = np.zeros(P.shape[0], np.bool_)
    for c in range(nc):
        k = 0
        q0 = 0
        for j in range(r):
            a0 = cells[c, q0]
            for q in range(1, kk[j] + 1):
                p = cells[c, q0 + q]
                for i in range(n):
                    e[k, i] = Pi[p, i] - Pi[a0, i]
                    ef[k, i] = P[p, i] - P[a0, i]
                rhs[k] = W[a0] - W[p]
                k += 1
            q0 += kk[j] + 1
        det, ok = _int_det(e)
        dets[c] = det
        exact[c] = ok
        if ok and det == 0:
            continue
        alpha = _solve(ef, rhs)
        alphas[c] = alpha
        q0 = 0
        for j in range(r):
            a0 = cells[c, q0]
            for q in range(kk[j] + 1):
                inface[cells[c, q0 + q]] = True
            big = 0.0
            for p in range(off[j], off[j + 1]):
                s = W[p]
                for i in range(n):
                    s += P[p, i] * alpha[i]
                big = max(big, abs(s))
            base = W[a0]
            for i in range(n):
                base += P[a0, i] * alpha[i]
            for p in range(off[j], off[j + 1]):
                if inface[p]:
                    continue
                s = W[p] - base
                for i in range(n):
                    s += P[p, i] * alpha[i]
                s /= 1.0 + big
                if s < worst[c]:
                    worst[c] = s
            for q in range(kk[j] + 1):
                inface[cells[c, q0 + q]] = False
            q0 += kk[j] + 1
    return dets, exact, alphas, worst


@njit(cache=True)
def _inverse(a):
    """(a^-1, det a) for a square float matrix (Gauss-Jordan, partial pivoting); det 0 (and
    the inverse unset) when a pivot vanishes."""
    n = a.shape[0]
    m = a.copy()
    inv = np.eye(n)
    det = 1.0
    for k in range(n):
        piv = k
        for i in range(k + 1, n):
            if abs(m[i, k]) > abs(m[piv, k]):
                piv = i
        if m[piv, k] == 0.0:
            return inv, 0.0
        if piv != k:
            for j in range(n):
                x = m[k, j]
                m[k, j] = m[piv, j]
                m[piv, j] = x
                x = inv[k, j]
                inv[k, j] = inv[piv, j]
                inv[piv, j] = x
            det = -det
        p = m[k, k]
        det *= p
        for j in range(n):
            m[k, j] /= p
            inv[k, j] /= p
        for i in range(n):
            if i != k:
                f = m[i, k]
                if f != 0.0:
                    for j in range(n):
                        m[i, j] -= f * m[k, j]
                        inv[i, j] -= f * inv[k, j]
    return inv, det


@njit(cache=True)
def _slot(table, cells, row, h):
    """The slot of row in the open-addressing table (hash h): its cell's, or the empty one
    where it belongs."""
    mask = len(table) - 1
    i = h & mask
    width = len(row)
    while True:
        c = table[i]
        if c < 0:
            return i
        same = True
        for q in range(width):
            if cells[c, q] != row[q]:
                same = False
                break
        if same:
            return i
        i = (i + 1) & mask


@njit(cache=True)
def _hash(row):
    h = np.int64(1469598103934665603)
    for q in range(len(row)):
        h = (h ^ row[q]) * np.int64(1099511628211)
    return h & np.int64(0x7FFFFFFFFFFFFFFF)


@njit(cache=True)
def pivot_cells(P, W, start, max_work, tie):
    """One support (multiplicity n): the cells of type (n) are the n-simplices of the regular
    triangulation the lifting induces, found from one of them (start, n + 1 point rows) by
    pivoting across facets, no LP: dropping vertex v, the inner normal moves along the ray
    keeping the other n points tied and lifting v, and the first point c to tie with them
    (the least ratio of its slack to its rate) makes the neighbour simplex; no such c: a facet
    on the boundary. The dual graph of a triangulation of a polytope is connected, so every
    simplex is reached.

    Every simplex reached is checked on arrival (alpha solved from its n equations: every
    other point's relative slack > tie) and so is every pivot (the rates' signs exact: det
    times a rate is an integer; no two least ratios within tie): else `ambiguous` (the
    lifting is not generic; nothing is to be used). Returns (cells (c, n + 1) sorted rows,
    work: the pivots, one per facet, stopped: more than max_work >= 0 pivots, ambiguous)."""
    m, n = P.shape
    w1 = n + 1
    cap = 1024
    cells = np.empty((cap, w1), np.int64)
    row = np.sort(start.copy())
    cells[0] = row
    nc = 1
    tsize = 4096
    table = np.full(tsize, -1, np.int64)
    table[_slot(table, cells, row, _hash(row))] = 0
    work = 0
    e = np.empty((n, n))
    slack = np.empty(m)
    incell = np.zeros(m, np.bool_)
    dirv = np.empty(n)
    new = np.empty(w1, np.int64)
    head = 0
    while head < nc:
        cell = cells[head].copy()
        head += 1
        c0 = cell[0]
        rhs = np.empty(n)
        for k in range(n):
            p = cell[k + 1]
            for i in range(n):
                e[k, i] = P[p, i] - P[c0, i]
            rhs[k] = W[c0] - W[p]
        inv, det = _inverse(e)
        idet = np.round(abs(det))
        if idet < 0.5 or abs(abs(det) - idet) > 1e-6 * idet:
            return cells[:nc].copy(), work, False, True
        alpha = inv @ rhs
        big = 0.0
        for p in range(m):
            s = W[p]
            for i in range(n):
                s += P[p, i] * alpha[i]
            slack[p] = s
            big = max(big, abs(s))
        base = slack[c0]
        for q in range(w1):
            incell[cell[q]] = True
        for p in range(m):
            slack[p] -= base
            if not incell[p] and slack[p] <= tie * (1.0 + big):
                return cells[:nc].copy(), work, False, True
        for j in range(w1):
            work += 1
            if max_work >= 0 and work > max_work:
                return cells[:nc].copy(), work, True, False
            # the ray: <q - ref, dir> = 0 for the kept points q, and v's value grows
            if j >= 1:
                for i in range(n):
                    dirv[i] = inv[i, j - 1]
                ref = c0
            else:
                for i in range(n):
                    s = 0.0
                    for k in range(n):
                        s -= inv[i, k]
                    dirv[i] = s
                ref = cell[1]
            best, second, bp = np.inf, np.inf, -1
            for p in range(m):
                if incell[p]:
                    continue
                rate = 0.0
                for i in range(n):
                    rate += (P[p, i] - P[ref, i]) * dirv[i]
                kd = rate * idet
                ki = np.round(kd)
                if abs(kd - ki) > 1e-6 * (1.0 + abs(kd)):
                    return cells[:nc].copy(), work, False, True
                if ki >= 0:
                    continue
                tau = slack[p] / (-ki / idet)
                if tau < best:
                    second = best
                    best, bp = tau, p
                elif tau < second:
                    second = tau
            if bp < 0:
                continue                    # a facet on the boundary
            if second - best <= tie * (1.0 + big):
                return cells[:nc].copy(), work, False, True
            # the neighbour: cell with its j-th point replaced by bp, sorted
            k = 0
            placed = False
            for q in range(w1):
                if q == j:
                    continue
                if not placed and bp < cell[q]:
                    new[k] = bp
                    k += 1
                    placed = True
                new[k] = cell[q]
                k += 1
            if not placed:
                new[k] = bp
            h = _hash(new)
            sl = _slot(table, cells, new, h)
            if table[sl] >= 0:
                continue
            if nc == cap:
                bigger = np.empty((2 * cap, w1), np.int64)
                bigger[:cap] = cells
                cells = bigger
                cap *= 2
            cells[nc] = new
            table[sl] = nc
            nc += 1
            if 2 * nc > tsize:
                tsize *= 4
                table = np.full(tsize, -1, np.int64)
                for c in range(nc):
                    table[_slot(table, cells, cells[c], _hash(cells[c]))] = c
        for q in range(w1):
            incell[cell[q]] = False
    return cells[:nc].copy(), work, False, False
