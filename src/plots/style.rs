//! The project's figure style: one font family, fixed sizes, a colour-blind-safe
//! palette (Okabe & Ito 2008) and a distinct marker for the paper's values.
//!
//! SVG text is written as `<text>` with a generic family name, so no font files
//! are read and the output does not depend on the machine.

use plotters::style::RGBColor;

/// Font family written into every `<text>` element.
pub const FONT: &str = "sans-serif";
/// Title size in px.
pub const TITLE_SIZE: u32 = 20;
/// Axis-label size in px.
pub const AXIS_LABEL_SIZE: u32 = 16;
/// Tick-label size in px.
pub const TICK_SIZE: u32 = 13;
/// Legend and annotation size in px.
pub const LEGEND_SIZE: u32 = 13;
/// Default size of one panel in px (width, height).
pub const PANEL_SIZE: (u32, u32) = (720, 480);
/// Line width of data series in px.
pub const LINE_WIDTH: u32 = 2;
/// Radius of scatter markers in px.
pub const MARKER_SIZE: u32 = 4;
/// Size of the paper-value marker (a black cross) in px.
pub const PAPER_MARKER_SIZE: u32 = 7;

/// Okabe–Ito palette (colour-blind safe), without black, in the order series take it.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(230, 159, 0),   // orange
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(240, 228, 66),  // yellow
];

/// Colour of paper-value overlays.
pub const PAPER_COLOUR: RGBColor = RGBColor(0, 0, 0);
/// Colour of grid lines.
pub const GRID_COLOUR: RGBColor = RGBColor(225, 225, 225);

/// The i-th palette colour (cycling).
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}
