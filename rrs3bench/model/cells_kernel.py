"""The compiled mixed-cell search of mixedvolume.py (numba): lower edges, relation table and the
depth-first search (dynamic enumeration with one-point tests, see `search`), every test a
feasibility LP answered by lp_kernel.phase1. No convex hulls.

Supports are given concatenated: points P (rows, n) and liftings W, support s owning the rows
off[s]:off[s+1]. An inner normal alpha lies in an affine subspace alpha = alpha0 + B t
(B n x d with orthonormal columns); fixing one more edge (a, b) adds the equation
<p_b - p_a, alpha> = w_a - w_b, which a Householder reflection eliminates (d -> d - 1). The
inequalities of a chosen edge (a, b) of support s are <p_a - p_c, alpha> <= w_c - w_a for every
other point c of s, kept in the full coordinates and projected for each test.

Every "infeasible" is said with a margin (lp_kernel); unsure answers keep the branch, so the
search can only return too many candidate cells, never too few: the caller checks each.
"""

from __future__ import annotations

import numpy as np

from .lp_kernel import FEASIBLE, INFEASIBLE, njit, phase1_point

#: LP feasibility tolerance used to keep a branch (loose: each cell found is checked again)
LP_TOL = 1e-7
#: the relation table is a (edges x edges) int8 matrix: at most this many edges (64 MB)
MAX_TABLE = 8000
#: a support with more feasible edges than this at the parent node is only filtered by the
#: relation table at a node (its edges' own LPs only when it is chosen to branch on)
LOOK_MAX = 40


@njit(cache=True)
def _eliminate(alpha0, basis, d, v, r, out_alpha0, out_basis):
    """alpha = alpha0 + basis[:, :d] t, plus the equation <v, alpha> = r: the new alpha0 and
    basis (d - 1 columns) in out_*. False when v is (numerically) in the span already fixed."""
    n = len(v)
    q = np.zeros(d)
    vn = 0.0
    for i in range(n):
        vn += v[i] * v[i]
    for k in range(d):
        s = 0.0
        for i in range(n):
            s += v[i] * basis[i, k]
        q[k] = s
    qn = np.sqrt((q * q).sum())
    if qn <= 1e-9 * max(1.0, np.sqrt(vn)):
        return False
    rhs = r
    for i in range(n):
        rhs -= v[i] * alpha0[i]
    f = rhs / (qn * qn)
    for i in range(n):
        s = alpha0[i]
        for k in range(d):
            s += basis[i, k] * q[k] * f
        out_alpha0[i] = s
    # Householder reflection H (d x d) with H e_0 parallel to q: its columns 1..d-1 span q's
    # orthogonal complement
    u = q / qn
    if u[0] >= 0:
        u[0] += 1.0
    else:
        u[0] -= 1.0
    uu = (u * u).sum()
    for i in range(n):
        bu = 0.0
        for k in range(d):
            bu += basis[i, k] * u[k]
        c = 2.0 * bu / uu
        for k in range(1, d):
            out_basis[i, k - 1] = basis[i, k] - c * u[k]
    return True


@njit(cache=True)
def _feasible(R, Rh, nrows, alpha0, basis, d):
    """Is {t : R (alpha0 + basis[:, :d] t) <= Rh} (first nrows rows) non-empty, up to the LP
    tolerance? True also when unsure."""
    return _feasible_point(R, Rh, nrows, alpha0, basis, d, np.empty(d)) != INFEASIBLE


@njit(cache=True)
def _feasible_point(R, Rh, nrows, alpha0, basis, d, t):
    """FEASIBLE (a point in t), INFEASIBLE or UNSURE for {t : R (alpha0 + basis[:, :d] t) <= Rh}
    (its first nrows rows)."""
    for k in range(d):
        t[k] = 0.0
    if nrows == 0:
        return FEASIBLE
    n = R.shape[1]
    g = np.empty((nrows, d))
    h = np.empty(nrows)
    hmax = 0.0
    gmax = 0.0
    hmin = 0.0
    for r in range(nrows):
        s = Rh[r]
        for i in range(n):
            s -= R[r, i] * alpha0[i]
        h[r] = s
        if abs(s) > hmax:
            hmax = abs(s)
        if s < hmin:
            hmin = s
    if hmin >= -1e-3 * LP_TOL * (1.0 + hmax):
        return FEASIBLE                 # t = 0 satisfies every row (up to phase I's sure_in)
    for r in range(nrows):
        nr = 0.0
        for k in range(d):
            x = 0.0
            for i in range(n):
                x += R[r, i] * basis[i, k]
            g[r, k] = x
            nr += x * x
        nr = np.sqrt(nr)
        if nr > gmax:
            gmax = nr
    if d == 0:
        tol = 10.0 * LP_TOL * (1.0 + hmax)
        for r in range(nrows):
            if h[r] < -tol:
                return INFEASIBLE
        return FEASIBLE
    scale = 1.0 + hmax / (1.0 + gmax)
    if d == 1:
        return _interval(g, h, 10.0 * LP_TOL * scale, t)
    return phase1_point(g, h, 1e-3 * LP_TOL * scale, 10.0 * LP_TOL * scale, t)


@njit(cache=True)
def _interval(g, h, sure_out, t):
    """phase1_point in one dimension: {t : g t <= h} is an interval [lo, hi] (rows scaled to
    unit norm); INFEASIBLE only when lo - hi > sure_out, which bounds phase I's least sum of
    violations from below (so never where phase1 would keep the branch)."""
    lo, hi = -np.inf, np.inf
    for r in range(len(h)):
        x = g[r, 0]
        if abs(x) <= 1e-12:
            if h[r] < -sure_out:
                return INFEASIBLE
            continue
        q = h[r] / abs(x)
        if x > 0:
            hi = min(hi, q)
        else:
            lo = max(lo, -q)
    if lo - hi > sure_out:
        return INFEASIBLE
    if np.isfinite(lo) and np.isfinite(hi):
        t[0] = 0.5 * (lo + hi)
    elif np.isfinite(lo):
        t[0] = lo
    elif np.isfinite(hi):
        t[0] = hi
    else:
        t[0] = 0.0
    return FEASIBLE


@njit(cache=True)
def _edge_rows(P, W, lo, hi, a, b, R, Rh, start, adj):
    """Append the inequalities of edge (a, b) (global rows) of the support lo:hi at row start;
    returns the new row count (a == b: those of the point a, "a minimises the lifted
    values"). With adj (points x points, True on the lower edges) only the
    points c with lower edges to both a and b: the facets of the normal cone of an edge are the
    lower 2-faces through it, and a point of such a face off the edge's line is joined to both
    ends by edges of that face (all its pairs are lower pairs in the sense of lower_edges).
    adj of shape (0, 0): every point."""
    n = P.shape[1]
    k = start
    every = adj.shape[0] == 0
    for c in range(lo, hi):
        if c == a or c == b:
            continue
        if not every and not (adj[a, c] and adj[b, c]):
            continue
        for i in range(n):
            R[k, i] = P[a, i] - P[c, i]
        Rh[k] = W[c] - W[a]
        k += 1
    return k


@njit(cache=True)
def lower_edges(P, W, off, max_lps):
    """The lower edges of every lifted support: (edges (E, 2) global point rows, eoff (n+1,)
    with support s owning edges eoff[s]:eoff[s+1], per edge an inner normal alpha that fits
    it (E, n) (up to the LP tolerance), the number of LPs, stopped). max_lps >= 0: stop
    (stopped True, the edges incomplete) as soon as more than max_lps LPs were solved; < 0:
    no limit."""
    ns = len(off) - 1
    n = P.shape[1]
    total = 0
    for s in range(ns):
        m = off[s + 1] - off[s]
        total += m * (m - 1) // 2
    edges = np.empty((total, 2), np.int64)
    eoff = np.zeros(ns + 1, np.int64)
    R = np.empty((P.shape[0], n))
    Rh = np.empty(P.shape[0])
    zero = np.zeros(n)
    eye = np.eye(n)
    a0 = np.empty(n)
    b0 = np.empty((n, n))
    v = np.empty(n)
    noadj = np.zeros((0, 0), np.bool_)
    tpt = np.empty(n)
    normals = np.empty((total, n))
    k = 0
    lps = 0
    for s in range(ns):
        lo, hi = off[s], off[s + 1]
        for a in range(lo, hi):
            start = zero                # then the normal of a's last edge (a warm start)
            for b in range(a + 1, hi):
                for i in range(n):
                    v[i] = P[b, i] - P[a, i]
                if not _eliminate(start, eye, n, v, W[a] - W[b], a0, b0):
                    continue
                nr = _edge_rows(P, W, lo, hi, a, b, R, Rh, 0, noadj)
                if nr > 0:
                    lps += 1
                    if max_lps >= 0 and lps > max_lps:
                        return edges[:k].copy(), eoff, normals[:k].copy(), lps, True
                res = _feasible_point(R, Rh, nr, a0, b0, n - 1, tpt)
                if res != INFEASIBLE:
                    edges[k, 0] = a
                    edges[k, 1] = b
                    for i in range(n):
                        x = a0[i]
                        if res == FEASIBLE:
                            for j in range(n - 1):
                                x += b0[i, j] * tpt[j]
                        normals[k, i] = x
                    if res == FEASIBLE:
                        start = normals[k]
                    k += 1
        eoff[s + 1] = k
    return edges[:k].copy(), eoff, normals[:k].copy(), lps, False


@njit(cache=True)
def _related(P, W, off, edges, normals, esup, adj, e, f, R, Rh, work_a, work_b):
    """Do edges e and f (of different supports) fit one inner normal? (an LP, started from
    the normal found for e)"""
    n = P.shape[1]
    a1, a2 = work_a[0], work_a[1]
    b1, b2 = work_b[0], work_b[1]
    v = np.empty(n)
    a, b = edges[e, 0], edges[e, 1]
    for i in range(n):
        v[i] = P[b, i] - P[a, i]
    _eliminate(normals[e], np.eye(n), n, v, W[a] - W[b], a1, b1)
    c, dd = edges[f, 0], edges[f, 1]
    for i in range(n):
        v[i] = P[dd, i] - P[c, i]
    if not _eliminate(a1, b1, n - 1, v, W[c] - W[dd], a2, b2):
        return False
    s, t = esup[e], esup[f]
    n1 = _edge_rows(P, W, off[s], off[s + 1], a, b, R, Rh, 0, adj)
    n2 = _edge_rows(P, W, off[t], off[t + 1], c, dd, R, Rh, n1, adj)
    return _feasible(R, Rh, n2, a2, b2, n - 2)


@njit(cache=True)
def _to_point(alpha0, basis, d, p):
    """Move alpha0 (in place) to the projection of p onto {alpha0 + basis[:, :d] t}."""
    n = len(alpha0)
    for k in range(d):
        s = 0.0
        for i in range(n):
            s += basis[i, k] * (p[i] - alpha0[i])
        for i in range(n):
            alpha0[i] += basis[i, k] * s


@njit(cache=True)
def search(P, W, off, edges, eoff, normals, max_lps):
    """Depth-first search over one edge per support (dynamic enumeration): at every node, every
    edge of every unchosen support that was feasible at the parent node (and is related to the
    edge just chosen) is tested against the node (an LP); a node where some support has no
    feasible edge left is dead, otherwise its children are the feasible edges of the support
    with the fewest. A child's LP was solved at its parent: its point is the child's origin (a
    warm start for the child's own tests). Returns the candidate cells (cells, n): per support
    the global index of its edge; the LPs; and stopped: True when max_lps >= 0 and more than
    max_lps LPs were solved, the search left unfinished (the cells found so far returned);
    max_lps < 0: no limit.

    An edge infeasible at a node is infeasible at every node below it (their inner normals
    are a subset), so the feasible sets only shrink going down. Before an edge's LP, the
    one-point test (MixedVol's): both its ends must be able to minimise the support's lifted
    values at some inner normal of the node (an LP per point and node, inherited the same way;
    a point not tested at a node counts as unknown below it). Related: the relation table
    rel[e, f] (edges e and f of two supports fit one inner normal), filled as the search asks
    for it (-1: not known yet), one LP per entry, a cheap first filter shared by all nodes;
    with more than MAX_TABLE edges in all there is no table (its bytes)."""
    ns = len(off) - 1
    n = P.shape[1]
    ne = len(edges)
    use_rel = ne <= MAX_TABLE
    rel = np.full((ne, ne) if use_rel else (0, 0), -1, np.int8)
    esup = np.empty(ne, np.int64)
    for s in range(ns):
        esup[eoff[s]:eoff[s + 1]] = s
    adj = np.zeros((P.shape[0], P.shape[0]), np.bool_)
    for e in range(ne):
        adj[edges[e, 0], edges[e, 1]] = True
        adj[edges[e, 1], edges[e, 0]] = True
    R2 = np.empty((P.shape[0], n))
    Rh2 = np.empty(P.shape[0])
    work_a = np.empty((2, n))
    work_b = np.empty((2, n, n))
    cap = 64
    cells = np.empty((cap, ns), np.int64)
    ncells = 0
    lps = 0
    alpha0 = np.zeros((ns + 1, n))
    basis = np.zeros((ns + 1, n, n))
    basis[0] = np.eye(n)
    fmask = np.zeros((ns + 1, ne), np.bool_)     # fmask[D, g]: g feasible at the node of depth D
    fmask[0, :] = True
    fok = np.zeros((ns + 1, ne), np.bool_)       # fpt[D, g] holds a point of node D + g
    fpt = np.zeros((ns + 1, ne, n))
    fcnt = np.zeros((ns + 1, ns), np.int64)      # feasible edges per support at depth D
    ftest = np.zeros((ns + 1, ne), np.bool_)     # fmask[D, g] comes from node D's own LPs
    for s in range(ns):
        fcnt[0, s] = eoff[s + 1] - eoff[s]
    for e in range(ne):
        fok[0, e] = True
        fpt[0, e] = normals[e]
    R = np.empty((P.shape[0], n))
    Rh = np.empty(P.shape[0])
    cnt = np.zeros(ns + 1, np.int64)
    sup = np.zeros(ns, np.int64)
    chosen = np.zeros(ns, np.int64)       # chosen[s]: the edge of support s
    used = np.zeros(ns, np.bool_)
    cand = np.zeros((ns, ne), np.int64)
    ncand = np.zeros(ns, np.int64)
    ptr = np.zeros(ns, np.int64)
    order = np.zeros(ns, np.int64)
    pmask = np.zeros((ns + 1, P.shape[0]), np.bool_)    # pmask[D, p]: p's cone meets node D
    pmask[0, :] = True
    pstamp = np.full((ns + 1, P.shape[0]), -1, np.int64)  # the node pmask[D, p] belongs to
    node = 0
    nid = np.zeros(ns + 1, np.int64)      # nid[D]: the id of the current node of depth D
    v = np.empty(n)
    tpt = np.empty(n)
    a1 = np.empty(n)
    b1 = np.empty((n, n))

    # level 0: the support with the fewest edges
    best, bs = -1, -1
    for s in range(ns):
        c = fcnt[0, s]
        if best < 0 or c < best:
            best, bs = c, s
    if best <= 0:
        return cells[:0].copy(), lps, False
    sup[0] = bs
    used[bs] = True
    for e in range(eoff[bs], eoff[bs + 1]):
        cand[0, ncand[0]] = e
        ncand[0] += 1
    L = 0
    while L >= 0:
        if max_lps >= 0 and lps > max_lps:
            return cells[:ncells].copy(), lps, True
        if ptr[L] >= ncand[L]:
            used[sup[L]] = False
            L -= 1
            continue
        f = cand[L, ptr[L]]
        ptr[L] += 1
        s = sup[L]
        a, b = edges[f, 0], edges[f, 1]
        for i in range(n):
            v[i] = P[b, i] - P[a, i]
        D = L + 1
        if not _eliminate(alpha0[L], basis[L], n - L, v, W[a] - W[b], alpha0[D], basis[D]):
            continue
        cnt[D] = _edge_rows(P, W, off[s], off[s + 1], a, b, R, Rh, cnt[L], adj)
        if fok[L, f]:
            _to_point(alpha0[D], basis[D], n - D, fpt[L, f])
        chosen[s] = f
        if D == ns:
            if ncells == cap:
                bigger = np.empty((2 * cap, ns), np.int64)
                bigger[:cap] = cells
                cells = bigger
                cap *= 2
            for q in range(ns):
                cells[ncells, q] = chosen[q]
            ncells += 1
            continue
        # the unchosen supports, fewest feasible edges at the parent first (a dead node is
        # found sooner)
        node += 1
        nid[D] = node
        m = 0
        for t in range(ns):
            if not used[t]:
                q = m
                while q > 0 and fcnt[L, order[q - 1]] > fcnt[L, t]:
                    order[q] = order[q - 1]
                    q -= 1
                order[q] = t
                m += 1
        best, bs = -1, -1
        for q in range(m):
            t = order[q]
            c = 0
            look = D == 1 or fcnt[L, t] <= LOOK_MAX     # else only the relation table, now
            for g in range(eoff[t], eoff[t + 1]):
                ok = fmask[L, g]
                fok[D, g] = False
                ftest[D, g] = look
                if ok and use_rel and D > 1:
                    if rel[f, g] < 0:
                        lps += 1
                        r = _related(P, W, off, edges, normals, esup, adj, f, g, R2, Rh2,
                                     work_a, work_b)
                        rel[f, g] = rel[g, f] = 1 if r else 0
                    ok = rel[f, g] == 1
                if ok and D == 1 and use_rel and rel[f, g] >= 0:
                    ok = rel[f, g] == 1             # known already: no LP (and no point)
                elif ok and look:
                    cc, dd = edges[g, 0], edges[g, 1]
                    if D > 1:
                        # one-point tests first: both ends' vertex cones must meet the node
                        for p in (cc, dd):
                            if pstamp[D, p] != node:
                                pstamp[D, p] = node
                                # known at the parent only if tested there (else: unknown)
                                pok = L < 2 or pstamp[L, p] != nid[L] or pmask[L, p]
                                if pok:
                                    nr = _edge_rows(P, W, off[t], off[t + 1], p, p, R, Rh,
                                                     cnt[D], adj)
                                    lps += 1
                                    pok = _feasible_point(R, Rh, nr, alpha0[D], basis[D],
                                                          n - D, tpt) != INFEASIBLE
                                pmask[D, p] = pok
                        ok = pmask[D, cc] and pmask[D, dd]
                if ok and look and not (D == 1 and use_rel and rel[f, g] >= 0):
                    for i in range(n):
                        v[i] = P[dd, i] - P[cc, i]
                    if _eliminate(alpha0[D], basis[D], n - D, v, W[cc] - W[dd], a1, b1):
                        nr = _edge_rows(P, W, off[t], off[t + 1], cc, dd, R, Rh, cnt[D], adj)
                        lps += 1
                        res = _feasible_point(R, Rh, nr, a1, b1, n - D - 1, tpt)
                        if res == INFEASIBLE:
                            ok = False
                        elif res == FEASIBLE:
                            fok[D, g] = True
                            for i in range(n):
                                x = a1[i]
                                for k in range(n - D - 1):
                                    x += b1[i, k] * tpt[k]
                                fpt[D, g, i] = x
                    else:
                        ok = False      # its direction is in the span of the chosen edges'
                if D == 1 and use_rel and rel[f, g] < 0:
                    rel[f, g] = rel[g, f] = 1 if ok else 0
                fmask[D, g] = ok
                if ok:
                    c += 1
            fcnt[D, t] = c
            if best < 0 or c < best:
                best, bs = c, t
            if c == 0:
                break
        if best > 0 and fcnt[L, bs] > LOOK_MAX and D > 1:
            # a large support, only filtered so far: its edges' own LPs now (the children)
            c = 0
            for g in range(eoff[bs], eoff[bs + 1]):
                if not fmask[D, g]:
                    continue
                cc, dd = edges[g, 0], edges[g, 1]
                ok = False
                for i in range(n):
                    v[i] = P[dd, i] - P[cc, i]
                if _eliminate(alpha0[D], basis[D], n - D, v, W[cc] - W[dd], a1, b1):
                    nr = _edge_rows(P, W, off[bs], off[bs + 1], cc, dd, R, Rh, cnt[D], adj)
                    lps += 1
                    res = _feasible_point(R, Rh, nr, a1, b1, n - D - 1, tpt)
                    ok = res != INFEASIBLE
                    if res == FEASIBLE:
                        fok[D, g] = True
                        for i in range(n):
                            x = a1[i]
                            for k in range(n - D - 1):
                                x += b1[i, k] * tpt[k]
                            fpt[D, g, i] = x
                fmask[D, g] = ok
                if ok:
                    c += 1
            fcnt[D, bs] = c
            best = c
        if best <= 0:
            continue
        L = D
        sup[L] = bs
        used[bs] = True
        ncand[L] = 0
        ptr[L] = 0
        for g in range(eoff[bs], eoff[bs + 1]):
            if fmask[L, g]:
                cand[L, ncand[L]] = g
                ncand[L] += 1
    return cells[:ncells].copy(), lps, False
