"""Lowest eigenpairs of K x = omega^2 M x with SLEPc (shift-and-invert, direct LU)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["lowest_modes"]


def _petsc(A: sp.spmatrix):
    from petsc4py import PETSc
    A = sp.csr_matrix(A)
    if not A.has_sorted_indices:
        A.sort_indices()
    return PETSc.Mat().createAIJ(size=A.shape, csr=(A.indptr.astype(PETSc.IntType),
                                                    A.indices.astype(PETSc.IntType), A.data))


def lowest_modes(K: sp.spmatrix, M: sp.spmatrix, *, count: int, shift: float = 0.0,
                 tol: float = 1e-12, solver_switch: int = 150_000
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The ``count`` eigenvalues omega^2 nearest ``shift`` (and above it) with their vectors.

    Parameters
    ----------
    K, M : (n, n) symmetric sparse; M positive definite.
    count : number of eigenpairs.
    shift : sigma of the shift-and-invert transform (rad^2/s^2); below the wanted ones.
    tol : relative residual tolerance.
    solver_switch : size from which the shift-inverted system is factorised by MUMPS
        instead of PETSc's own sparse Cholesky (AMD ordering).

    Returns
    -------
    omega2 : (count,) ascending; vectors : (n, count) M-orthonormal.
    """
    from petsc4py import PETSc
    from slepc4py import SLEPc

    A, B = _petsc(K), _petsc(M)
    eps = SLEPc.EPS().create(PETSc.COMM_SELF)
    eps.setOperators(A, B)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
    eps.setDimensions(count, max(2 * count + 4, 8))
    eps.setTolerances(tol, 500)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_REAL)
    eps.setTarget(shift)
    st = eps.getST()
    st.setType(SLEPc.ST.Type.SINVERT)
    st.setShift(shift)
    ksp = st.getKSP()
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("cholesky")
    if K.shape[0] < solver_switch:  # small systems: PETSc's own factorisation, less set-up
        pc.setFactorSolverType("petsc")
        pc.setFactorOrdering("amd")
    else:
        pc.setFactorSolverType("mumps")
    eps.solve()
    nconv = eps.getConverged()
    if nconv < count:
        raise RuntimeError(f"SLEPc converged {nconv} of {count} eigenpairs")
    vr = A.createVecRight()
    vals, vecs = [], []
    for i in range(nconv):
        vals.append(eps.getEigenpair(i, vr).real)
        vecs.append(vr.getArray().copy())
    for obj in (eps, A, B, vr):
        obj.destroy()
    vals, vecs = np.array(vals), np.array(vecs).T
    order = np.argsort(vals)[:count]
    vals, vecs = vals[order], vecs[:, order]
    # M-orthonormalise (SLEPc's vectors are B-orthogonal up to its tolerance)
    G = vecs.T @ (M @ vecs)
    L = np.linalg.cholesky(0.5 * (G + G.T))
    vecs = np.linalg.solve(L, vecs.T).T
    return vals, vecs
