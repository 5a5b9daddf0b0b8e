# Independent 40-line numpy Q4 (plane stress, 2x2 Gauss) of Cook's membrane, used to cross-check
# libfem's Q4 numbers (see docs/fem.md). Run: /usr/bin/python3 tests/fem/cook_q4_crosscheck.py
import numpy as np
def run(n, E=1.0, nu=1/3.):
    D = E/(1-nu**2)*np.array([[1,nu,0],[nu,1,0],[0,0,(1-nu)/2]])
    # nodes: bilinear map of the unit square onto the Cook quad
    P = np.array([[0,0],[48,44],[48,60],[0,44]],float)
    X = np.zeros(((n+1)*(n+1),2))
    for j in range(n+1):
        for i in range(n+1):
            s, t = i/n, j/n
            X[j*(n+1)+i] = (1-s)*(1-t)*P[0]+s*(1-t)*P[1]+s*t*P[2]+(1-s)*t*P[3]
    nd = len(X); K = np.zeros((2*nd,2*nd)); f = np.zeros(2*nd)
    g = 1/np.sqrt(3)
    for j in range(n):
        for i in range(n):
            c = [j*(n+1)+i, j*(n+1)+i+1, (j+1)*(n+1)+i+1, (j+1)*(n+1)+i]
            xe = X[c]; Ke = np.zeros((8,8))
            for xi in (-g,g):
                for eta in (-g,g):
                    dN = 0.25*np.array([[-(1-eta),-(1-xi)],[(1-eta),-(1+xi)],[(1+eta),(1+xi)],[-(1+eta),(1-xi)]])
                    J = xe.T@dN; dNdX = dN@np.linalg.inv(J)
                    B = np.zeros((3,8))
                    B[0,0::2]=dNdX[:,0]; B[1,1::2]=dNdX[:,1]; B[2,0::2]=dNdX[:,1]; B[2,1::2]=dNdX[:,0]
                    Ke += B.T@D@B*np.linalg.det(J)
            dofs = np.array([[2*a,2*a+1] for a in c]).ravel()
            K[np.ix_(dofs,dofs)] += Ke
    # traction on right edge i=n: nodes j*(n+1)+n, total 1 distributed by length (uniform)
    for j in range(n):
        a, b = j*(n+1)+n, (j+1)*(n+1)+n
        L = np.linalg.norm(X[b]-X[a])
        f[2*a+1] += L/16/2; f[2*b+1] += L/16/2
    fixed = [k for j in range(n+1) for k in (2*(j*(n+1)), 2*(j*(n+1))+1)]
    free = np.setdiff1d(np.arange(2*nd), fixed)
    u = np.zeros(2*nd); u[free] = np.linalg.solve(K[np.ix_(free,free)], f[free])
    return u[2*(nd-1)+1]
for n in (2,4,8,16): print(n, run(n))
