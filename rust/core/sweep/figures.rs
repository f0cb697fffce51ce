//! The figure table: every figure a Monte-Carlo run reports, declared once.
//!
//! A row names the figure, its unit, whether it is reported per sensor channel
//! or per wheel, how a ride over several speeds combines it, whether the
//! spectral (expectation) path gives it, and which value of a run it reads.
//! The study lays its arrays out by this table, the binding exports it, and
//! every list of figures in the Python package is read from it.

use crate::comfort::ComfortFigures;
use crate::road_holding::WheelHolding;

/// Which value of a run a figure reads, and hence where it is reported.
#[derive(Debug, Clone, Copy)]
pub enum Source {
    /// One value per requested sensor channel, from its comfort figures.
    Channel(fn(&ComfortFigures) -> f64),
    /// One value per wheel (front, rear), from its road-holding figures.
    Wheel(fn(&WheelHolding) -> f64),
}

/// How the values of one realisation at several speeds combine into the figure
/// of a ride that spends time share `w_s` at speed `s` (docs in
/// `escooter_rs.sensitivity.outputs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OverSpeeds {
    /// `sqrt(Σ w_s x_s²)`: an RMS of a stationary signal (mean squares add over time).
    Rms,
    /// `Σ w_s x_s`: a share of time.
    Mean,
    /// `(Σ w_s x_s⁴ T_ride / T_s)^(1/4)`: a fourth-power dose, which adds over time.
    Dose4,
    /// The largest value over the speeds ridden (the ride meets the worst one).
    Max,
    /// The least value over the speeds ridden.
    Min,
}

impl OverSpeeds {
    /// The rule's name as the binding exports it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Rms => "rms",
            Self::Mean => "mean",
            Self::Dose4 => "dose4",
            Self::Max => "max",
            Self::Min => "min",
        }
    }
}

/// One row of the figure table.
#[derive(Debug, Clone, Copy)]
pub struct Figure {
    /// Name, with its unit as the package spells names (`a_w_ms2`).
    pub name: &'static str,
    /// Unit as printed in tables and dataset attributes.
    pub unit: &'static str,
    /// Per channel or per wheel, and the value it reads.
    pub source: Source,
    /// How a ride over several speeds combines it.
    pub over_speeds: OverSpeeds,
    /// Whether the spectral / linearised path gives it (as an expectation).
    pub spectral: bool,
}

impl Figure {
    /// Whether it is reported per sensor channel (else per wheel).
    #[must_use]
    pub fn per_channel(&self) -> bool {
        matches!(self.source, Source::Channel(_))
    }
}

/// Every figure of a Monte-Carlo run, channel figures first, in the order the
/// study reports them.
pub const FIGURES: &[Figure] = &[
    Figure { name: "a_w_ms2", unit: "m/s²", source: Source::Channel(|c| c.a_w_ms2), over_speeds: OverSpeeds::Rms, spectral: true },
    Figure { name: "mtvv_ms2", unit: "m/s²", source: Source::Channel(|c| c.mtvv_ms2), over_speeds: OverSpeeds::Max, spectral: false },
    Figure {
        name: "vdv_ms175",
        unit: "m/s^1.75",
        source: Source::Channel(|c| c.vdv_ms175),
        over_speeds: OverSpeeds::Dose4,
        spectral: false,
    },
    Figure { name: "crest_factor", unit: "1", source: Source::Channel(|c| c.crest_factor), over_speeds: OverSpeeds::Max, spectral: false },
    Figure { name: "dlc", unit: "1", source: Source::Wheel(|h| h.dynamic_load_coefficient), over_speeds: OverSpeeds::Rms, spectral: true },
    Figure {
        name: "contact_loss_share",
        unit: "1",
        source: Source::Wheel(|h| h.contact_loss_share),
        over_speeds: OverSpeeds::Mean,
        spectral: true,
    },
    Figure { name: "min_force_n", unit: "N", source: Source::Wheel(|h| h.min_force_n), over_speeds: OverSpeeds::Min, spectral: false },
];

/// The figures reported per sensor channel, in table order.
pub fn channel_figures() -> impl Iterator<Item = &'static Figure> {
    FIGURES.iter().filter(|f| f.per_channel())
}

/// The figures reported per wheel, in table order.
pub fn wheel_figures() -> impl Iterator<Item = &'static Figure> {
    FIGURES.iter().filter(|f| !f.per_channel())
}
