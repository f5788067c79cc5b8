//! What the bar charts (stiffness, criteria) share: the category axis, the bars' labels and
//! the dashed guides across them.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::super::axis::Ticked;
use super::super::{DrawErr, FONT};

pub(super) use super::super::axis::Categories;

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
