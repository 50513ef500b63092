//! How the plots look: the palette and line styles that keep up to 12 series apart, the legend
//! drawn beside the data (never on it), axis ranges fitted to the data, and tick labels
//! formatted for their scale.
//!
//! Palette: Okabe & Ito's colour-blind-safe set ("Color Universal Design", 2008) without its
//! yellow (too pale on white), six colours, each solid and then dashed: twelve series that stay
//! apart in colour, and in line style where colour vision or a grey print fails.

use plotters::coord::Shift;
use plotters::prelude::*;

/// Six of Okabe & Ito's colours, in their order.
pub const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
];

/// Grey of obstacles, bands and grids.
pub const GREY: RGBColor = RGBColor(120, 120, 120);

/// A line's look.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    pub colour: RGBColor,
    pub width: u32,
    pub dashed: bool,
}

impl Stroke {
    pub const fn solid(colour: RGBColor, width: u32) -> Self {
        Self { colour, width, dashed: false }
    }
    pub const fn dashed(colour: RGBColor, width: u32) -> Self {
        Self { colour, width, dashed: true }
    }
}

/// The style of series `i` of a plot: six colours solid, then the same six dashed.
pub fn series_stroke(i: usize) -> Stroke {
    let colour = COLOURS[i % COLOURS.len()];
    Stroke { colour, width: 2, dashed: (i / COLOURS.len()) % 2 == 1 }
}

/// What a legend entry shows.
#[derive(Clone, Debug, PartialEq)]
pub enum Swatch {
    Line(Stroke),
    /// A filled disc.
    Marker(RGBColor),
    /// A ring (an unfilled circle).
    Ring(RGBColor),
    /// A shaded interval.
    Band(RGBColor),
}

/// One legend line.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub label: String,
    pub swatch: Swatch,
}

impl Entry {
    pub fn line(label: impl Into<String>, stroke: Stroke) -> Self {
        Self { label: label.into(), swatch: Swatch::Line(stroke) }
    }
}

pub type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Font size of legends and tick labels, px.
pub const LABEL_PX: u32 = 14;
/// Width of one character of the label font, px (DejaVu Sans at 14 px averages about 8).
const CHAR_PX: u32 = 8;

/// The width a legend with `entries` needs, px.
pub fn legend_width(entries: &[Entry]) -> u32 {
    let longest = entries.iter().map(|e| e.label.chars().count() as u32).max().unwrap_or(0);
    if entries.is_empty() {
        0
    } else {
        48 + longest * CHAR_PX
    }
}

/// Splits `area` into the data's part (left) and a legend column `width` px wide (right, see
/// [`legend_width`]), and draws the legend there, `top_px` below the column's top.
pub fn with_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    width: u32,
    top_px: i32,
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    if width == 0 || entries.is_empty() {
        return Ok(area.clone());
    }
    let (w, _) = area.dim_in_pixel();
    let (data, legend) = area.split_horizontally(w.saturating_sub(width) as i32);
    draw_legend(&legend, entries, top_px)?;
    Ok(data)
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    top_px: i32,
) -> DrawResult<DB> {
    let font = ("sans-serif", LABEL_PX).into_font().color(&BLACK);
    for (k, entry) in entries.iter().enumerate() {
        let y = top_px + 10 + 20 * k as i32;
        let (x0, x1) = (4, 32);
        match entry.swatch {
            Swatch::Line(stroke) => {
                let style = ShapeStyle::from(stroke.colour).stroke_width(stroke.width);
                if stroke.dashed {
                    for x in (x0..x1).step_by(10) {
                        area.draw(&PathElement::new(vec![(x, y), ((x + 6).min(x1), y)], style))?;
                    }
                } else {
                    area.draw(&PathElement::new(vec![(x0, y), (x1, y)], style))?;
                }
            }
            Swatch::Marker(colour) => area.draw(&Circle::new((18, y), 5, colour.filled()))?,
            Swatch::Ring(colour) => area.draw(&Circle::new((18, y), 6, colour.stroke_width(3)))?,
            Swatch::Band(colour) => {
                area.draw(&Rectangle::new([(x0, y - 6), (x1, y + 6)], colour.mix(0.35).filled()))?
            }
        }
        area.draw(&Text::new(entry.label.clone(), (x1 + 8, y - 8), font.clone()))?;
    }
    Ok(())
}

/// A range fitted to finite values with `pad` of its span on each side; a constant or empty
/// series gets a small span around its value.
pub fn fit(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(1.0) {
        let half = (lo.abs() * 0.05).max(1e-3);
        return (lo - half, hi + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// A "nice" tick step (1, 2 or 5 × 10^k) giving about `n` intervals over `span`.
pub fn nice_step(span: f64, n: f64) -> f64 {
    let raw = (span / n.max(1.0)).abs().max(f64::MIN_POSITIVE);
    let magnitude = 10f64.powf(raw.log10().floor());
    let fraction = raw / magnitude;
    let nice = if fraction <= 1.0 {
        1.0
    } else if fraction <= 2.0 {
        2.0
    } else if fraction <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * magnitude
}

/// A tick label for `v` on an axis whose ticks are `step` apart: as many decimals as the step
/// needs and no more, and never "-0".
pub fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.abs().log10() - 1e-9).ceil().max(0.0) as usize;
    let rounded = if v.abs() < step.abs() * 1e-6 { 0.0 } else { v };
    let text = format!("{rounded:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// A length axis's unit for data up to `max_abs_m`: millimetres below 0.1 m, else metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LengthUnit {
    pub per_m: f64,
    pub name: &'static str,
}

pub fn length_unit(max_abs_m: f64) -> LengthUnit {
    if max_abs_m.is_finite() && max_abs_m < 0.1 {
        LengthUnit { per_m: 1000.0, name: "mm" }
    } else {
        LengthUnit { per_m: 1.0, name: "m" }
    }
}

/// The largest |v| of finite values (0 if none).
pub fn max_abs(values: impl Iterator<Item = f64>) -> f64 {
    values.filter(|v| v.is_finite()).fold(0.0, |m, v| m.max(v.abs()))
}

/// The width the tick labels of a y axis over `range` need, plus its title, px.
pub fn y_label_area(range: (f64, f64), ticks: f64) -> u32 {
    let step = nice_step(range.1 - range.0, ticks);
    let widest = [range.0, range.1, 0.5 * (range.0 + range.1)]
        .iter()
        .map(|v| tick_label((v / step).round() * step, step).chars().count() as u32)
        .max()
        .unwrap_or(1);
    30 + widest * CHAR_PX
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twelve_series_have_twelve_distinct_looks() {
        let looks: Vec<Stroke> = (0..12).map(series_stroke).collect();
        for i in 0..12 {
            for j in 0..i {
                assert_ne!(looks[i], looks[j], "series {i} and {j}");
            }
        }
    }

    #[test]
    fn steps_are_one_two_five() {
        assert_eq!(nice_step(1.0, 5.0), 0.2);
        assert_eq!(nice_step(8.0, 5.0), 2.0);
        assert!((nice_step(0.0035, 5.0) - 0.001).abs() < 1e-15);
        assert_eq!(nice_step(60.0, 6.0), 10.0);
    }

    #[test]
    fn labels_have_the_decimals_their_step_needs_and_no_negative_zero() {
        assert_eq!(tick_label(2.5, 0.5), "2.5");
        assert_eq!(tick_label(2.0, 0.5), "2.0");
        assert_eq!(tick_label(-1e-17, 0.5), "0.0");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(40.0, 20.0), "40");
        assert_eq!(tick_label(0.0025, 0.0005), "0.0025");
        assert_eq!(tick_label(0.002, 0.0005), "0.0020");
    }

    #[test]
    fn millimetre_errors_are_drawn_in_millimetres() {
        assert_eq!(length_unit(0.008).name, "mm");
        assert_eq!(length_unit(1.7).name, "m");
    }

    #[test]
    fn fitted_ranges_hold_the_data_with_their_padding() {
        let (lo, hi) = fit([1.0, 3.0, f64::NAN].into_iter(), 0.05);
        assert!((lo - 0.9).abs() < 1e-12 && (hi - 3.1).abs() < 1e-12);
        let (lo, hi) = fit([2.0, 2.0].into_iter(), 0.05);
        assert!(lo < 2.0 && hi > 2.0);
        assert_eq!(fit(std::iter::empty(), 0.05), (0.0, 1.0));
    }
}
