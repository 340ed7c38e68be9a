//! Small dense linear algebra on row-major slices, allocation-free: what one IK
//! iteration needs for n ≤ [`MAX_DOF`] joints.

/// Most joints a chain may have for the batch solver.
pub const MAX_DOF: usize = 16;

/// Solves A x = b in place (b becomes x) for a symmetric positive definite n×n `a`
/// (row-major, overwritten by its Cholesky factor). False if A is not positive definite,
/// and then `b` is left unchanged.
pub fn cholesky_solve(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    if !cholesky_factor(a, n) {
        return false;
    }
    cholesky_substitute(a, n, b);
    true
}

/// Overwrites the lower triangle of the symmetric positive definite n×n `a` (row-major)
/// with L, A = L Lᵀ. False if A is not positive definite.
pub fn cholesky_factor(a: &mut [f64], n: usize) -> bool {
    cholesky_factor_above(a, n, 0.0)
}

/// [`cholesky_factor`], failing also where a pivot (the square of a diagonal entry of L)
/// is at most `min_pivot`: numerically singular, not only indefinite.
pub fn cholesky_factor_above(a: &mut [f64], n: usize, min_pivot: f64) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= min_pivot || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Solves L Lᵀ x = b in place for the factor `l` from [`cholesky_factor`].
pub fn cholesky_substitute(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// Solves A x = b in place for a general n×n `a` (overwritten) by Gaussian elimination
/// with partial pivoting. False if A is singular to working precision.
pub fn lu_solve(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    let scale = a[..n * n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let tiny = scale * f64::EPSILON * n as f64;
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs())).unwrap_or(col);
        let big_enough = a[pivot * n + col].abs() > tiny; // false for NaN too
        if !big_enough {
            return false;
        }
        if pivot != col {
            for k in 0..n {
                a.swap(pivot * n + k, col * n + k);
            }
            b.swap(pivot, col);
        }
        let p = a[col * n + col];
        for i in col + 1..n {
            let f = a[i * n + col] / p;
            if f != 0.0 {
                for k in col..n {
                    a[i * n + k] -= f * a[col * n + k];
                }
                b[i] -= f * b[col];
            }
        }
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    true
}

/// x = A⁺ b for a symmetric positive semidefinite n×n `a` (overwritten) by the cyclic
/// Jacobi eigenvalue method: A = V Λ Vᵀ, A⁺ = V Λ⁺ Vᵀ with eigenvalues below
/// n·ε·λ_max treated as zero (the rank cut of `numpy.linalg.pinv` for A). `v` is n×n
/// scratch; `b` becomes x.
pub fn sym_pinv_solve(a: &mut [f64], n: usize, b: &mut [f64], v: &mut [f64]) {
    v[..n * n].fill(0.0);
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _sweep in 0..30 {
        let off: f64 = (0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))).map(|(i, j)| a[i * n + j].powi(2)).sum();
        let diag: f64 = (0..n).map(|i| a[i * n + i].powi(2)).sum();
        if off <= 1e-30 * diag || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let lmax = (0..n).map(|i| a[i * n + i].abs()).fold(0.0, f64::max);
    let cut = lmax * n as f64 * f64::EPSILON;
    // y = Λ⁺ Vᵀ b, then x = V y.
    let mut y = [0.0; MAX_DOF];
    for (k, yk) in y.iter_mut().enumerate().take(n) {
        let lambda = a[k * n + k];
        if lambda > cut {
            *yk = (0..n).map(|i| v[i * n + k] * b[i]).sum::<f64>() / lambda;
        }
    }
    for (i, bi) in b.iter_mut().enumerate().take(n) {
        *bi = (0..n).map(|k| v[i * n + k] * y[k]).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn random(n: usize, m: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        DMatrix::from_fn(n, m, |_, _| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 2000) as f64 / 1000.0 - 1.0
        })
    }

    fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
        m.transpose().as_slice().to_vec()
    }

    #[test]
    fn the_solvers_agree_with_nalgebra() {
        for (n, seed) in [(1, 1), (6, 2), (7, 3), (13, 4)] {
            let j = random(6.max(n), n, seed);
            let spd = j.transpose() * &j + DMatrix::identity(n, n) * 1e-3;
            let b = random(n, 1, seed + 10);
            let expected = spd.clone().cholesky().unwrap().solve(&b);
            let mut x = b.as_slice().to_vec();
            assert!(cholesky_solve(&mut row_major(&spd), n, &mut x));
            assert!((DMatrix::from_column_slice(n, 1, &x) - &expected).norm() < 1e-9 * expected.norm().max(1.0));
            let general = random(n, n, seed + 20);
            let expected = general.clone().lu().solve(&b).unwrap();
            let mut x = b.as_slice().to_vec();
            assert!(lu_solve(&mut row_major(&general), n, &mut x));
            assert!((DMatrix::from_column_slice(n, 1, &x) - &expected).norm() < 1e-8 * expected.norm().max(1.0));
        }
        // Pseudoinverse of a rank-deficient JᵀJ (6×7 J has rank ≤ 6).
        let j = random(6, 7, 5);
        let a = j.transpose() * &j;
        let b = random(7, 1, 6);
        let expected = a.clone().pseudo_inverse(1e-10).unwrap() * &b;
        let (mut x, mut v) = (b.as_slice().to_vec(), vec![0.0; 49]);
        sym_pinv_solve(&mut row_major(&a), 7, &mut x, &mut v);
        assert!((DMatrix::from_column_slice(7, 1, &x) - &expected).norm() < 1e-8 * expected.norm(), "{x:?}");
        assert!(!lu_solve(&mut [1.0, 2.0, 2.0, 4.0], 2, &mut [1.0, 1.0]), "a singular matrix solved");
        assert!(!cholesky_solve(&mut [1.0, 2.0, 2.0, 1.0], 2, &mut [1.0, 1.0]), "an indefinite one solved");
    }
}
