//! Which states the model compensation and the regressor are evaluated on: the measured ones
//! (the paper's ARC) or the desired trajectory (Bin Yao, "Desired compensation adaptive robust
//! control", ASME IMECE 1998; docs/derivation.md §16).
//!
//! Every channel's κ = ẍ_d − k_p (x_2 − ẋ_d) splits into the desired part κ_d = ẍ_d (the
//! channel reference's second derivative: g + z̈_d, ẍ5d, ẍ9d, ψ̈_d) and the difference
//! κ − κ_d = −k_p (e − k_p e_1), linear in the channel's two errors. The desired form uses
//! u_a = κ_d/θ̂ as compensation and regressor, so measurement noise no longer enters the
//! regressor through ẋ, and dominates the difference by extra feedback in the robust term: the
//! nonlinear damping k_n |e| e/θ̂ bounds its effect for any gains (a transient bound with a
//! final error set by ε and k_n), the linear k_s e/θ̂ restores asymptotic tracking once
//! ρ (k + k_s) > k_p, ρ = θ_min/θ_max (V_s = ½ k_p² e_1² + ½ e²).

use super::ChannelTerms;
use crate::math::abs;

/// The names of the regressor choices, by index: the value an [`super::ArcGains`]
/// `regressor` row holds is the index (0.0 measured, 1.0 desired).
pub const REGRESSORS: &[&str] = &["measured", "desired"];

/// Where the model compensation and the regressor are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Regressor {
    /// On the measured states (the paper's ARC; the default).
    #[default]
    Measured,
    /// On the desired trajectory and the estimates only (desired-compensation ARC).
    Desired,
}

impl Regressor {
    /// The value of the `regressor` row that selects it (its index in [`REGRESSORS`]).
    pub const fn code(self) -> f64 {
        match self {
            Regressor::Measured => 0.0,
            Regressor::Desired => 1.0,
        }
    }

    /// The choice a validated `regressor` row holds (anything but the desired code reads as
    /// measured).
    pub fn from_code(code: f64) -> Self {
        if code == Regressor::Desired.code() {
            Regressor::Desired
        } else {
            Regressor::Measured
        }
    }

    /// Its name in [`REGRESSORS`].
    pub const fn name(self) -> &'static str {
        match self {
            Regressor::Measured => "measured",
            Regressor::Desired => "desired",
        }
    }
}

/// The desired-compensation law of one channel: u_a = κ_d/θ̂ (compensation and regressor),
/// h = span |u_a|, u = u_a − k e/θ̂ − (h²/(4ε) + k_s + k_n |e|) e/θ̂. The k_s and k_n parts sit
/// in the robust term: they dominate the difference κ − κ_d (docs/derivation.md §16).
#[allow(clippy::too_many_arguments)] // one channel's gains, as the derivation names them
pub(super) fn desired_channel(
    known_desired: f64,
    e: f64,
    k: f64,
    ks: f64,
    kn: f64,
    eps: f64,
    theta_hat: f64,
    span: f64,
) -> ChannelTerms {
    let model = known_desired / theta_hat;
    let h = span * abs(model);
    ChannelTerms {
        model,
        stabilizing: -k * e / theta_hat,
        robust: -((h * h) / (4.0 * eps) + ks + kn * abs(e)) * e / theta_hat,
    }
}
