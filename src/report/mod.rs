//! Reports: a small markdown writer and figures drawn with plotters (SVG and PNG).
//!
//! A report is a directory holding `report.md`, one SVG + PNG per figure and the CSV data
//! behind every figure. The markdown embeds each figure's PNG with its caption and links the
//! SVG and the CSV, so a reader of the rendered page sees the figure and can find its numbers.

pub mod dissipation;
pub mod figure;
pub mod markdown;

pub use figure::{Axis, Figure, Marker, Panel, Series, Style};
pub use markdown::Markdown;
