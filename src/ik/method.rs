//! The iteration rules of the batch solver (Haviland & Corke 2023, Part I, §4) and
//! their names on the command line.

use crate::error::{Error, Result};

/// How one iteration turns the error e (6, world axes) and the Jacobian J (6×n) into a
/// step δ (q ← q + δ). W = diag(w) weights the error, E = ½ eᵀWe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Newton–Raphson: δ = J⁻¹ e (square J: 6 joints), or δ = J⁺ e with `pinv`.
    NewtonRaphson {
        /// Use the pseudoinverse (any n, rank-deficient J allowed).
        pinv: bool,
    },
    /// Gauss–Newton: δ = (JᵀWJ)⁻¹ JᵀWe, or with the pseudoinverse of JᵀWJ.
    GaussNewton {
        /// Use the pseudoinverse of JᵀWJ.
        pinv: bool,
    },
    /// Levenberg–Marquardt, Wampler damping: δ = (JᵀWJ + λI)⁻¹ JᵀWe.
    LmWampler {
        /// λ (constant damping).
        lambda: f64,
    },
    /// Levenberg–Marquardt, Chan damping: δ = (JᵀWJ + λE·I)⁻¹ JᵀWe (vanishes at the
    /// solution, so convergence ends quadratic).
    LmChan {
        /// λ (damping per unit of E).
        lambda: f64,
    },
    /// Levenberg–Marquardt, Sugihara damping: δ = (JᵀWJ + (E + λ)I)⁻¹ JᵀWe.
    LmSugihara {
        /// λ (constant part of the damping).
        lambda: f64,
    },
    /// reachlab's: Chan damping with a restart as soon as a search stalls. A search is
    /// given up when, after `patience` iterations, E has not halved over the last
    /// `patience` iterations while still above 10⁴·tol: the start was in a local
    /// minimum's basin, and a fresh start is cheaper than 30 − k more iterations.
    LmRestart {
        /// λ (damping per unit of E), as for Chan.
        lambda: f64,
        /// Iterations without halving E before the search is abandoned.
        patience: usize,
    },
}

/// Command-line names, in the order of the table.
pub const METHODS: &[&str] = &["nr", "nr-pinv", "gn", "gn-pinv", "lm-wampler", "lm-chan", "lm-sugihara", "lm-restart"];

impl Method {
    /// The method named `name` (see [`METHODS`]); `lambda` overrides the damping of an
    /// LM method (defaults: Wampler 1e-4, Chan 0.1, Sugihara 1e-4, restart 0.1).
    pub fn parse(name: &str, lambda: Option<f64>) -> Result<Self> {
        if let Some(l) = lambda
            && !(l.is_finite() && l >= 0.0)
        {
            return Err(Error::InvalidValue {
                what: "--lambda".into(), why: format!("{l} is not a finite value ≥ 0")
            });
        }
        let l = |default: f64| lambda.unwrap_or(default);
        let method = match name {
            "nr" => Method::NewtonRaphson { pinv: false },
            "nr-pinv" => Method::NewtonRaphson { pinv: true },
            "gn" => Method::GaussNewton { pinv: false },
            "gn-pinv" => Method::GaussNewton { pinv: true },
            "lm-wampler" => Method::LmWampler { lambda: l(1e-4) },
            "lm-chan" => Method::LmChan { lambda: l(0.1) },
            "lm-sugihara" => Method::LmSugihara { lambda: l(1e-4) },
            "lm-restart" => Method::LmRestart { lambda: l(0.1), patience: 6 },
            other => {
                return Err(Error::UnknownName { kind: "IK method", name: other.into(), valid: METHODS.join(", ") });
            }
        };
        if lambda.is_some() && matches!(method, Method::NewtonRaphson { .. } | Method::GaussNewton { .. }) {
            return Err(Error::InvalidValue {
                what: "--lambda".into(),
                why: format!("{name} has no damping; --lambda applies to the lm-* methods"),
            });
        }
        Ok(method)
    }

    /// A label as in the paper's table, e.g. "LM (Chan λ=0.1)".
    pub fn label(&self) -> String {
        match *self {
            Method::NewtonRaphson { pinv } => format!("NR (pinv={})", if pinv { "True" } else { "False" }),
            Method::GaussNewton { pinv } => format!("GN (pinv={})", if pinv { "True" } else { "False" }),
            Method::LmWampler { lambda } => format!("LM (Wampler λ={lambda})"),
            Method::LmChan { lambda } => format!("LM (Chan λ={lambda})"),
            Method::LmSugihara { lambda } => format!("LM (Sugihara λ={lambda})"),
            Method::LmRestart { lambda, patience } => format!("LM-restart (Chan λ={lambda}, patience {patience})"),
        }
    }
}
