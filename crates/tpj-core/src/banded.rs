//! Small symmetric banded solvers: Jacobi (diagonal) scaling followed by a banded Cholesky
//! factorization (positive definite matrices: the spline systems) or a banded LDL^T
//! without pivoting (quasi-definite matrices: the Newton systems of the interior-point
//! method, a positive definite block and a negative definite one), O(n p^2) time and
//! O(n p) memory for half-bandwidth p.
//!
//! The scaling makes the factorizations insensitive to the very different magnitudes of
//! the rows (the spline system mixes 1/h and 1/h^3 entries for chords h of any size; a
//! Newton system mixes 1 / slack^2 over many orders of magnitude).

/// A symmetric matrix of size `n` with half-bandwidth `p` (A(i, j) = 0 for |i - j| > p),
/// lower band stored row by row: `band[i * (p + 1) + d]` is A(i, i - d).
#[derive(Debug, Clone)]
pub(crate) struct SymBand {
    n: usize,
    p: usize,
    band: Vec<f64>,
}

/// The Cholesky factor of a [`SymBand`] after Jacobi scaling: D A D = L L^T with
/// D = diag(1 / sqrt(A(i, i))).
#[derive(Debug, Clone)]
pub(crate) struct BandCholesky {
    n: usize,
    p: usize,
    /// D(i, i).
    scale: Vec<f64>,
    /// L in the same band layout as [`SymBand::band`].
    lower: Vec<f64>,
}

impl SymBand {
    /// An all-zero `n x n` matrix with half-bandwidth `p`.
    pub(crate) fn zeros(n: usize, p: usize) -> SymBand {
        SymBand {
            n,
            p,
            band: vec![0.0; n * (p + 1)],
        }
    }

    /// Adds `value` to A(i, j) (and so to A(j, i)). Panics when |i - j| > p.
    pub(crate) fn add(&mut self, i: usize, j: usize, value: f64) {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        assert!(r - c <= self.p, "entry ({i}, {j}) is outside the band");
        self.band[r * (self.p + 1) + (r - c)] += value;
    }

    /// Sets every entry to 0.
    pub(crate) fn clear(&mut self) {
        self.band.fill(0.0);
    }

    /// A(i, j) (0 outside the band).
    pub(crate) fn get(&self, i: usize, j: usize) -> f64 {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        if r - c > self.p {
            0.0
        } else {
            self.band[r * (self.p + 1) + (r - c)]
        }
    }

    /// y = A x.
    pub(crate) fn multiply(&self, x: &[f64], y: &mut [f64]) {
        let w = self.p + 1;
        y.fill(0.0);
        for i in 0..self.n {
            y[i] += self.band[i * w] * x[i];
            for d in 1..w.min(i + 1) {
                let a = self.band[i * w + d];
                y[i] += a * x[i - d];
                y[i - d] += a * x[i];
            }
        }
    }

    /// The LDL^T factorization without pivoting, after Jacobi scaling by 1 / sqrt(|A(i, i)|)
    /// (1 where A(i, i) = 0). It exists for every quasi-definite matrix (a positive
    /// definite and a negative definite diagonal block in any symmetric ordering). Fails
    /// with the index of the first pivot that is zero or not finite.
    pub(crate) fn ldlt(&self) -> Result<BandLdlt, usize> {
        let (n, p) = (self.n, self.p);
        let w = p + 1;
        let scale: Vec<f64> = (0..n)
            .map(|i| {
                let d = self.band[i * w].abs();
                if d > 0.0 && d.is_finite() {
                    1.0 / d.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        let mut lower = self.band.clone();
        for i in 0..n {
            for d in 0..w.min(i + 1) {
                lower[i * w + d] *= scale[i] * scale[i - d];
            }
        }
        let mut diag = vec![0.0; n];
        // Row-oriented: L(i, j) for j = i - p .. i, then D(i, i).
        for i in 0..n {
            let first = i.saturating_sub(p);
            for j in first..i {
                let mut sum = lower[i * w + (i - j)];
                for k in first.max(j.saturating_sub(p))..j {
                    sum -= lower[i * w + (i - k)] * lower[j * w + (j - k)] * diag[k];
                }
                lower[i * w + (i - j)] = sum / diag[j];
            }
            let mut d = lower[i * w];
            for k in first..i {
                let l = lower[i * w + (i - k)];
                d -= l * l * diag[k];
            }
            if d == 0.0 || !d.is_finite() {
                return Err(i);
            }
            diag[i] = d;
        }
        Ok(BandLdlt {
            n,
            p,
            scale,
            lower,
            diag,
        })
    }

    /// Factors the matrix. Fails with the index of the first pivot that is not positive
    /// (the matrix is not positive definite, or is numerically singular).
    pub(crate) fn factor(self) -> Result<BandCholesky, usize> {
        let (n, p) = (self.n, self.p);
        let w = p + 1;
        let mut scale = vec![0.0; n];
        for (i, d) in scale.iter_mut().enumerate() {
            let diag = self.band[i * w];
            if !(diag.is_finite() && diag > 0.0) {
                return Err(i);
            }
            *d = 1.0 / diag.sqrt();
        }
        let mut lower = self.band;
        for i in 0..n {
            for d in 0..w.min(i + 1) {
                lower[i * w + d] *= scale[i] * scale[i - d];
            }
        }
        // Row-oriented Cholesky: L(i, j) for j = i - p ..= i.
        for i in 0..n {
            let first = i.saturating_sub(p);
            for j in first..=i {
                let mut sum = lower[i * w + (i - j)];
                for k in first.max(j.saturating_sub(p))..j {
                    sum -= lower[i * w + (i - k)] * lower[j * w + (j - k)];
                }
                if j == i {
                    if sum.is_nan() || sum <= 0.0 {
                        return Err(i);
                    }
                    lower[i * w] = sum.sqrt();
                } else {
                    lower[i * w + (i - j)] = sum / lower[j * w];
                }
            }
        }
        Ok(BandCholesky { n, p, scale, lower })
    }
}

impl BandCholesky {
    /// Solves A x = b in place (`b` becomes x). `b` has length n.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let (n, p, w) = (self.n, self.p, self.p + 1);
        debug_assert_eq!(b.len(), n);
        for (bi, d) in b.iter_mut().zip(&self.scale) {
            *bi *= d;
        }
        // L y = b.
        for i in 0..n {
            let dot: f64 = (i.saturating_sub(p)..i)
                .map(|k| self.lower[i * w + (i - k)] * b[k])
                .sum();
            b[i] = (b[i] - dot) / self.lower[i * w];
        }
        // L^T x = y.
        for i in (0..n).rev() {
            let dot: f64 = (i + 1..n.min(i + w))
                .map(|k| self.lower[k * w + (k - i)] * b[k])
                .sum();
            b[i] = (b[i] - dot) / self.lower[i * w];
        }
        for (bi, d) in b.iter_mut().zip(&self.scale) {
            *bi *= d;
        }
    }
}

/// The LDL^T factor of a [`SymBand`] after Jacobi scaling: D A D = L Δ L^T with
/// D = diag(1 / sqrt(|A(i, i)|)), L unit lower triangular.
#[derive(Debug, Clone)]
pub(crate) struct BandLdlt {
    n: usize,
    p: usize,
    scale: Vec<f64>,
    /// L below the diagonal, in the band layout (the diagonal entries are unused).
    lower: Vec<f64>,
    /// Δ.
    diag: Vec<f64>,
}

impl BandLdlt {
    /// Solves A x = b in place (`b` becomes x). `b` has length n.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let (n, p, w) = (self.n, self.p, self.p + 1);
        debug_assert_eq!(b.len(), n);
        for (bi, d) in b.iter_mut().zip(&self.scale) {
            *bi *= d;
        }
        for i in 0..n {
            let dot: f64 = (i.saturating_sub(p)..i)
                .map(|k| self.lower[i * w + (i - k)] * b[k])
                .sum();
            b[i] -= dot;
        }
        for (bi, d) in b.iter_mut().zip(&self.diag) {
            *bi /= d;
        }
        for i in (0..n).rev() {
            let dot: f64 = (i + 1..n.min(i + w))
                .map(|k| self.lower[k * w + (k - i)] * b[k])
                .sum();
            b[i] -= dot;
        }
        for (bi, d) in b.iter_mut().zip(&self.scale) {
            *bi *= d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A x = b for a pentadiagonal SPD matrix with wildly different row scales.
    #[test]
    fn solves_badly_scaled_spd_band() {
        let n = 9;
        let p = 2;
        // A(i, j) = c(|i - j|) sqrt(w_i w_j) with weights 1e-4 .. 1e5: D C D with C SPD.
        let weight = |i: usize| 10f64.powi((i as i32 % 4) * 3 - 4);
        let entry = |i: usize, j: usize| {
            let c = [6.0, -2.0, 1.0].get(i.abs_diff(j)).copied().unwrap_or(0.0);
            c * (weight(i) * weight(j)).sqrt()
        };
        let mut a = SymBand::zeros(n, p);
        for i in 0..n {
            for j in i.saturating_sub(p)..=i {
                a.add(i, j, entry(i, j));
            }
        }
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 + 1.0).sin()).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| entry(i, j) * x_true[j]).sum())
            .collect();
        a.factor().unwrap().solve(&mut b);
        for (x, t) in b.iter().zip(&x_true) {
            assert!((x - t).abs() < 1e-10, "{x} vs {t}");
        }
    }

    #[test]
    fn rejects_indefinite() {
        let mut a = SymBand::zeros(2, 1);
        a.add(0, 0, 1.0);
        a.add(1, 1, 1.0);
        a.add(1, 0, 2.0);
        assert_eq!(a.factor().unwrap_err(), 1);
    }

    /// The LDL^T solves a quasi-definite system (a positive block and a negative one,
    /// interleaved as in the interior-point method's KKT layout, rows scaled 1e-4 .. 1e5)
    /// to rounding, checked by the residual.
    #[test]
    fn ldlt_solves_a_badly_scaled_quasi_definite_system() {
        let (n, p) = (60, 4);
        let mut a = SymBand::zeros(n, p);
        let mut seed = 12345_u64;
        let mut random = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let weight = |i: usize| 10f64.powi((i as i32 % 4) * 3 - 4);
        for i in 0..n {
            for j in i.saturating_sub(p)..i {
                a.add(i, j, random() * (weight(i) * weight(j)).sqrt());
            }
            // Every third unknown is a multiplier: a negative diagonal.
            let d = (3.0 + random()) * weight(i);
            a.add(i, i, if i % 3 == 2 { -d } else { d });
        }
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 + 1.0).sin()).collect();
        let mut b = vec![0.0; n];
        a.multiply(&x_true, &mut b);
        a.ldlt().unwrap().solve(&mut b);
        for (x, t) in b.iter().zip(&x_true) {
            assert!((x - t).abs() < 1e-9, "{x} vs {t}");
        }
    }
}
