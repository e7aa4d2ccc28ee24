//! Problems with exact solutions, used to measure orders, stability limits and costs.

use crate::sparsity::SparsityPattern;
use crate::system::{Partition, SemiDiscreteSystem};

/// A constant-coefficient linear system dx/dt = A x (A dense, row-major), optionally
/// partitioned for leapfrog.
#[derive(Clone, Debug)]
pub struct LinearSystem {
    pub n: usize,
    pub a: Vec<f64>,
    pub partition: Option<Partition>,
}

impl LinearSystem {
    pub fn new(n: usize, a: Vec<f64>) -> Self {
        assert_eq!(a.len(), n * n, "A must be n×n");
        Self {
            n,
            a,
            partition: None,
        }
    }

    /// The real 2×2 form of the complex scalar test equation y' = λ y, λ = re + i·im.
    pub fn complex_scalar(re: f64, im: f64) -> Self {
        Self::new(2, vec![re, -im, im, re])
    }

    /// The harmonic oscillator q' = v, v' = −ω² q, partitioned (drift q, kick v).
    pub fn oscillator(omega: f64) -> Self {
        let mut s = Self::new(2, vec![0.0, 1.0, -omega * omega, 0.0]);
        s.partition = Some(Partition {
            drift: 0..1,
            velocity: 1..2,
        });
        s
    }

    /// First-order upwind advection (speed `c > 0`) plus central diffusion (`nu`) on `cells`
    /// periodic cells of width 1/cells: a circulant (normal) matrix, so its spectrum alone
    /// decides stability.
    pub fn upwind_advection_diffusion(cells: usize, c: f64, nu: f64) -> Self {
        let dx = 1.0 / cells as f64;
        let mut a = vec![0.0; cells * cells];
        for i in 0..cells {
            let left = (i + cells - 1) % cells;
            let right = (i + 1) % cells;
            a[i * cells + i] += -c / dx - 2.0 * nu / (dx * dx);
            a[i * cells + left] += c / dx + nu / (dx * dx);
            a[i * cells + right] += nu / (dx * dx);
        }
        Self::new(cells, a)
    }

    /// A periodic chain of `masses` unit masses joined by springs of stiffness k:
    /// q_i'' = k (q_{i+1} − 2 q_i + q_{i−1}), partitioned for leapfrog. Its first-order
    /// eigenvalues are ±i·2√k·|sin(πm/masses)|.
    pub fn spring_chain(masses: usize, k: f64) -> Self {
        let n = 2 * masses;
        let mut a = vec![0.0; n * n];
        for i in 0..masses {
            a[i * n + masses + i] = 1.0;
            let row = (masses + i) * n;
            a[row + i] += -2.0 * k;
            a[row + (i + 1) % masses] += k;
            a[row + (i + masses - 1) % masses] += k;
        }
        let mut s = Self::new(n, a);
        s.partition = Some(Partition {
            drift: 0..masses,
            velocity: masses..n,
        });
        s
    }

    /// A model of the low-Mach limit: a slow oscillator (s, c), s' = c, c' = −s, driving
    /// `modes` fast damped ones, q_m'' + 2ζω_m q_m' + ω_m² (q_m − s) = 0 with ω_m = m·ω
    /// (state [s, c, q_1, q_1', …]). The fast modes follow the slow state (q_m ≈ s); their
    /// eigenvalues −ζω_m ± iω_m√(1 − ζ²) lie at the angle arccos ζ from the negative real
    /// axis. Start it with [`Self::driven_oscillators_start`].
    pub fn driven_oscillators(omega: f64, zeta: f64, modes: usize) -> Self {
        let n = 2 + 2 * modes;
        let mut a = vec![0.0; n * n];
        a[1] = 1.0;
        a[n] = -1.0;
        for m in 0..modes {
            let w = omega * (m + 1) as f64;
            let (q, p) = (2 + 2 * m, 3 + 2 * m);
            a[q * n + p] = 1.0;
            a[p * n + q] = -w * w;
            a[p * n + p] = -2.0 * zeta * w;
            a[p * n] = w * w;
        }
        Self::new(n, a)
    }

    /// The start on the slow manifold of [`Self::driven_oscillators`]: s = 0, c = 1 and every
    /// q_m = s, q_m' = s' (so s(t) = sin t and the fast modes carry O(1/ω²) only).
    pub fn driven_oscillators_start(modes: usize) -> Vec<f64> {
        let mut x = vec![0.0; 2 + 2 * modes];
        x[1] = 1.0;
        for m in 0..modes {
            x[3 + 2 * m] = 1.0;
        }
        x
    }
}

impl SemiDiscreteSystem for LinearSystem {
    fn len(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        for (row, out) in self.a.chunks_exact(self.n).zip(dxdt.iter_mut()) {
            *out = row.iter().zip(x).map(|(a, b)| a * b).sum();
        }
    }
    fn jacobian_vector_product(&mut self, t: f64, _x: &[f64], v: &[f64], jv: &mut [f64]) -> bool {
        self.rhs(t, v, jv);
        true
    }
    fn sparsity(&self) -> Option<SparsityPattern> {
        let n = self.n;
        let entries = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|&(i, j)| self.a[i * n + j] != 0.0);
        SparsityPattern::from_entries(n, entries).ok()
    }
    fn partition(&self) -> Option<Partition> {
        self.partition.clone()
    }
}

/// The logistic equation x' = x (1 − x), exact x(t) = x0 eᵗ / (1 − x0 + x0 eᵗ): a nonlinear
/// scalar ODE.
pub struct Logistic;

impl Logistic {
    pub fn exact(x0: f64, t: f64) -> f64 {
        x0 * t.exp() / (1.0 - x0 + x0 * t.exp())
    }
}

impl SemiDiscreteSystem for Logistic {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        dxdt[0] = x[0] * (1.0 - x[0]);
    }
}

/// A stiff linear system x' = Q D Qᵀ x with D = diag(−λ_k), λ_k log-spaced from 1 to
/// `stiffness`, and Q = I − 2wwᵀ a Householder reflection (so A is dense, not diagonal).
/// Exact solution x(t) = Q e^{Dt} Qᵀ x0.
pub struct StiffLinear {
    pub system: LinearSystem,
    pub rates: Vec<f64>,
    w: Vec<f64>,
}

impl StiffLinear {
    pub fn new(n: usize, stiffness: f64) -> Self {
        let rates: Vec<f64> = (0..n)
            .map(|k| stiffness.powf(k as f64 / (n - 1) as f64))
            .collect();
        let raw: Vec<f64> = (0..n).map(|k| 1.0 + (k as f64 * 0.7).sin()).collect();
        let norm = raw.iter().map(|v| v * v).sum::<f64>().sqrt();
        let w: Vec<f64> = raw.iter().map(|v| v / norm).collect();
        let q = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 } - 2.0 * w[i] * w[j];
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n).map(|k| -q(i, k) * rates[k] * q(j, k)).sum();
            }
        }
        Self {
            system: LinearSystem::new(n, a),
            rates,
            w,
        }
    }

    fn reflect(&self, x: &[f64]) -> Vec<f64> {
        let d: f64 = self.w.iter().zip(x).map(|(a, b)| a * b).sum();
        x.iter()
            .zip(&self.w)
            .map(|(xi, wi)| xi - 2.0 * d * wi)
            .collect()
    }

    pub fn exact(&self, x0: &[f64], t: f64) -> Vec<f64> {
        let modal = self.reflect(x0);
        let decayed: Vec<f64> = modal
            .iter()
            .zip(&self.rates)
            .map(|(m, r)| m * (-r * t).exp())
            .collect();
        self.reflect(&decayed)
    }
}
