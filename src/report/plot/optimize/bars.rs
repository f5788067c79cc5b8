//! What the bar charts (stiffness, criteria) share: the category axis, the bars' labels and
//! the dashed guides across them.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::super::axis::Ticked;
use super::super::{DrawErr, FONT};

/// A category axis: slot `i` of `n` centred at `i` (the range is -0.5..n-0.5), labelled at the
/// centres.
pub(super) struct Categories {
    linear: RangedCoordf64,
    n: usize,
}

impl Categories {
    pub(super) fn new(n: usize) -> Self {
        Categories {
            linear: (-0.5..n as f64 - 0.5).into(),
            n,
        }
    }
}

impl Ranged for Categories {
    // The names come through the mesh's formatter.
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.linear.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            (0..self.n).map(|i| i as f64).collect()
        }
    }

    fn range(&self) -> Range<f64> {
        self.linear.range()
    }
}

/// A bar's label: `text` in `size` points, centred just above the point `at` of the chart.
pub(super) fn label_at<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<Categories, Ticked>>,
    at: (f64, f64),
    text: String,
    size: u32,
) -> Result<(), DrawErr> {
    let style = TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Bottom));
    chart.draw_series(std::iter::once(
        EmptyElement::at(at) + Text::new(text, (0, -3), style),
    ))?;
    Ok(())
}

/// A horizontal dashed line across a bar chart at `y` (axis units).
pub(super) fn guide<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<Categories, Ticked>>,
    n: usize,
    y: f64,
    style: ShapeStyle,
) -> Result<(), DrawErr> {
    chart.draw_series(DashedLineSeries::new(
        [(-0.5, y), (n as f64 - 0.5, y)],
        9,
        6,
        style,
    ))?;
    Ok(())
}
