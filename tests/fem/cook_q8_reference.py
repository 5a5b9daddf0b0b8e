#!/usr/bin/env python3
"""Cook's membrane, plane strain, Q8 and Q4 (2x2 Gauss points), written independently of libfem:
the full-precision reference of tests/fem/test_fem_cook.cpp (CalculiX, which agrees to its 7
printed digits, cannot resolve a change of 1e-7).

Mesh: the bilinear map of an n x n grid onto (0,0), (48,44), (48,60), (0,44) (what gmsh's
transfinite surface gives for these straight, evenly divided edges); Q8 mid-side nodes at the
mid-points of the straight element edges. Left edge clamped, uniform vertical traction 1/16 on
the right edge as consistent nodal loads. E = 1, nu = 1/3. Prints the tip u_y(48, 60).

  /usr/bin/python3 tests/fem/cook_q8_reference.py [N ...]     (numpy and scipy)
"""
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

CORNERS = np.array([[0.0, 0.0], [48.0, 44.0], [48.0, 60.0], [0.0, 44.0]])
E, NU = 1.0, 1.0 / 3.0
# Plane strain elasticity, Voigt (xx, yy, 2xy).
D = E / ((1 + NU) * (1 - 2 * NU)) * np.array(
    [[1 - NU, NU, 0.0], [NU, 1 - NU, 0.0], [0.0, 0.0, (1 - 2 * NU) / 2]])
G = 1.0 / np.sqrt(3.0)
GAUSS = [(-G, -G), (G, -G), (-G, G), (G, G)]  # weights 1


def point(s, t):
    a, b, c, d = CORNERS
    return (1 - s) * (1 - t) * a + s * (1 - t) * b + s * t * c + (1 - s) * t * d


def q8_derivatives(xi, eta):
    """dN/dxi, dN/deta of the 8-node serendipity quad (corners, then mid-sides 12, 23, 34, 41)."""
    xs = [-1, 1, 1, -1, 0, 1, 0, -1]
    ys = [-1, -1, 1, 1, -1, 0, 1, 0]
    d = np.zeros((8, 2))
    for a in range(8):
        x0, y0 = xs[a], ys[a]
        if a < 4:  # N = (1 + x0 xi)(1 + y0 eta)(x0 xi + y0 eta - 1) / 4
            d[a, 0] = 0.25 * x0 * (1 + y0 * eta) * (2 * x0 * xi + y0 * eta)
            d[a, 1] = 0.25 * y0 * (1 + x0 * xi) * (x0 * xi + 2 * y0 * eta)
        elif x0 == 0:  # N = (1 - xi^2)(1 + y0 eta) / 2
            d[a, 0] = -xi * (1 + y0 * eta)
            d[a, 1] = 0.5 * y0 * (1 - xi * xi)
        else:  # N = (1 + x0 xi)(1 - eta^2) / 2
            d[a, 0] = 0.5 * x0 * (1 - eta * eta)
            d[a, 1] = -eta * (1 + x0 * xi)
    return d


def q4_derivatives(xi, eta):
    return 0.25 * np.array([[-(1 - eta), -(1 - xi)], [1 - eta, -(1 + xi)],
                            [1 + eta, 1 + xi], [-(1 + eta), 1 - xi]])


def tip_displacement(n, quadratic):
    m = 2 * n if quadratic else n
    ids = {}
    coords = []
    for j in range(m + 1):
        for i in range(m + 1):
            if quadratic and i % 2 and j % 2:
                continue
            ids[(i, j)] = len(coords)
            coords.append(point(i / m, j / m))
    X = np.array(coords)
    rows, cols, vals = [], [], []
    step = 2 if quadratic else 1
    for j in range(0, m, step):
        for i in range(0, m, step):
            s = step
            nodes = [(i, j), (i + s, j), (i + s, j + s), (i, j + s)]
            if quadratic:
                nodes += [(i + 1, j), (i + 2, j + 1), (i + 1, j + 2), (i, j + 1)]
            conn = [ids[k] for k in nodes]
            xe = X[conn]
            ke = np.zeros((2 * len(conn), 2 * len(conn)))
            for xi, eta in GAUSS:
                dn = q8_derivatives(xi, eta) if quadratic else q4_derivatives(xi, eta)
                J = xe.T @ dn  # dx/dxi
                dndx = dn @ np.linalg.inv(J)
                B = np.zeros((3, 2 * len(conn)))
                B[0, 0::2] = dndx[:, 0]
                B[1, 1::2] = dndx[:, 1]
                B[2, 0::2] = dndx[:, 1]
                B[2, 1::2] = dndx[:, 0]
                ke += B.T @ D @ B * np.linalg.det(J)
            dofs = np.array([[2 * a, 2 * a + 1] for a in conn]).ravel()
            rows.append(np.repeat(dofs, len(dofs)))
            cols.append(np.tile(dofs, len(dofs)))
            vals.append(ke.ravel())
    ndof = 2 * len(X)
    K = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(ndof, ndof))
    f = np.zeros(ndof)
    edge = 16.0 / n
    weights = ((0, 1 / 6), (1, 2 / 3), (2, 1 / 6)) if quadratic else ((0, 0.5), (1, 0.5))
    for j in range(0, m, step):
        for k, w in weights:
            f[2 * ids[(m, j + k)] + 1] += w * edge / 16.0
    fixed = {2 * ids[(0, j)] + c for j in range(m + 1) if (0, j) in ids for c in (0, 1)}
    free = np.array([d for d in range(ndof) if d not in fixed])
    u = np.zeros(ndof)
    u[free] = spl.spsolve(K[free][:, free].tocsc(), f[free])
    return u[2 * ids[(m, m)] + 1]


def main():
    ns = [int(a) for a in sys.argv[1:]] or [2, 4, 8, 16, 32, 64]
    for name, quadratic in (("Q8", True), ("Q4", False)):
        for n in ns:
            print(f"{name} {n} {tip_displacement(n, quadratic):.15g}")


if __name__ == "__main__":
    main()
