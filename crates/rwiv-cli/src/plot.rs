//! SVG figures with plotters (SVG backend only: no system fonts needed).

use plotters::prelude::*;
use rwiv_core::Simulation;
use rwiv_core::control::ControlCase;

use crate::output::{PolesReport, SweepRow};

type PlotResult = Result<String, String>;

fn err(e: impl std::fmt::Display) -> String {
    format!("plotting failed: {e}")
}

fn case_color(case: ControlCase) -> RGBColor {
    match case {
        ControlCase::None => RGBColor(200, 30, 30),
        ControlCase::Passive => RGBColor(30, 90, 200),
        ControlCase::Active => RGBColor(20, 150, 60),
        ControlCase::Devices => RGBColor(150, 60, 170),
        ControlCase::Semiactive => RGBColor(230, 140, 20),
        ControlCase::Tuned => RGBColor(20, 20, 20),
    }
}

/// The legend box of every figure: white at `opacity`, a black border, at
/// `position`.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    opacity: f64,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(opacity))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(err)
}

/// A line series' legend key: a short stroke in `color`.
fn line_key(color: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
}

/// The legend of a case; the passive damper is called optimal only when its
/// coefficient is Krenk's optimum.
fn case_label(case: ControlCase, passive_optimal: bool) -> &'static str {
    match case {
        ControlCase::None => "no control",
        ControlCase::Passive if passive_optimal => "optimal viscous damper (Krenk)",
        ControlCase::Passive => "viscous damper",
        ControlCase::Active => "active modal control",
        ControlCase::Devices => "configured devices",
        ControlCase::Semiactive => "semi-active MR damper",
        ControlCase::Tuned => "tuned fixed controller",
    }
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = (hi - lo).abs().max(1e-9);
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Peak (top, the paper's Fig. 3a) and steady (bottom: the last 25 % of each
/// record) midspan displacement against wind speed, one curve per case.
pub fn sweep_svg(rows: &[SweepRow], passive_optimal: bool) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 900)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (top, bottom) = root.split_vertically(450);
        for (area, col, caption, y_desc) in [
            (
                &top,
                2,
                "Peak midspan response vs mean wind speed",
                "peak midspan displacement [m]",
            ),
            (
                &bottom,
                3,
                "Steady midspan response (last 25 % of each record)",
                "steady midspan displacement [m]",
            ),
        ] {
            sweep_panel(area, rows, col, caption, y_desc, passive_optimal)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// One panel of [`sweep_svg`]: column `col` of the rows against wind speed.
fn sweep_panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    rows: &[SweepRow],
    col: usize,
    caption: &str,
    y_desc: &str,
    passive_optimal: bool,
) -> Result<(), String> {
    let ok: Vec<(f64, ControlCase, f64)> = rows
        .iter()
        .filter(|r| r.status() == "ok")
        .filter_map(|r| Some((r.number(0)?, r.0[1].parse().ok()?, r.number(col)?)))
        .collect();
    let (x0, x1) = ok
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let ymax = ok.iter().fold(0.0f64, |m, p| m.max(p.2));
    let (x0, x1) = if ok.is_empty() {
        (0.0, 1.0)
    } else {
        padded(x0, x1)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, 0.0..(ymax * 1.1).max(0.01))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("mean wind speed U0 [m/s]")
        .y_desc(y_desc)
        .draw()
        .map_err(err)?;
    for case in ControlCase::EVERY {
        let pts: Vec<(f64, f64)> = ok
            .iter()
            .filter(|p| p.1 == case)
            .map(|p| (p.0, p.2))
            .collect();
        if pts.is_empty() {
            continue;
        }
        let c = case_color(case);
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
            .map_err(err)?
            .label(case_label(case, passive_optimal))
            .legend(line_key(c));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
            .map_err(err)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.85)?;
    Ok(())
}

/// The poles a figure shows: near the cable modes of interest, upper half.
struct PoleSets {
    open: Vec<(f64, f64)>,
    closed: Vec<(f64, f64)>,
    controlled: Vec<(f64, f64)>,
    targets: Vec<(f64, f64)>,
}

impl PoleSets {
    fn of(r: &PolesReport) -> Self {
        let reach = r
            .open_loop
            .iter()
            .filter(|m| {
                r.controlled.iter().any(|c| c.index == m.index)
                    || m.re > 0.0
                    || (m.kind == rwiv_core::modal::ModeKind::Cable && m.cable_mode <= 5)
            })
            .fold(0.0f64, |acc, m| acc.max(m.natural_frequency_rad_s));
        let wmax = 2.0 * reach.max(1e-6);
        let near = |re: f64, im: f64| re.hypot(im) <= wmax && im >= -1e-12;
        PoleSets {
            open: r
                .open_loop
                .iter()
                .filter(|m| near(m.re, m.im))
                .map(|m| (m.re, m.im))
                .collect(),
            closed: r
                .closed_loop
                .iter()
                .filter(|p| near(p.re, p.im))
                .map(|p| (p.re, p.im))
                .collect(),
            controlled: r.controlled.iter().map(|m| (m.re, m.im)).collect(),
            targets: r
                .targets
                .iter()
                .filter(|z| z.im >= 0.0)
                .map(|z| (z.re, z.im))
                .collect(),
        }
    }
}

type PoleChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// Rays of constant damping ratio, `Re = -zeta |lambda|`,
/// `Im = sqrt(1 - zeta^2) |lambda|`, as far as the frame allows.
fn draw_damping_rays(chart: &mut PoleChart<'_, '_>, rx0: f64, ymax: f64) -> Result<(), String> {
    let ray_color = RGBColor(120, 120, 200);
    for (k, zeta) in [0.005f64, 0.01, 0.02, 0.05, 0.1].into_iter().enumerate() {
        let (dx, dy) = (-zeta, (1.0 - zeta * zeta).sqrt());
        let reach = (ymax * 1.1 / dy).min(if rx0 < 0.0 { -rx0 / zeta } else { 0.0 });
        if reach <= 0.0 {
            continue;
        }
        let end = (dx * reach, dy * reach);
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, 0.0), end],
                ray_color.mix(0.6).stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("zeta {zeta}"),
                // Staggered along the rays so that neighbours do not overlap.
                (
                    end.0 * (0.95 - 0.1 * k as f64),
                    end.1 * (0.95 - 0.1 * k as f64),
                ),
                ("sans-serif", 12).into_font().color(&ray_color),
            )))
            .map_err(err)?;
    }
    Ok(())
}

/// The four pole sets with their legend keys.
fn draw_poles(chart: &mut PoleChart<'_, '_>, p: &PoleSets) -> Result<(), String> {
    let grey = RGBColor(150, 150, 150);
    chart
        .draw_series(
            p.open
                .iter()
                .map(|&z| Cross::new(z, 5, grey.stroke_width(1))),
        )
        .map_err(err)?
        .label("open loop")
        .legend(move |(x, y)| Cross::new((x + 10, y), 5, grey.stroke_width(1)));
    let red = RGBColor(200, 30, 30);
    chart
        .draw_series(
            p.controlled
                .iter()
                .map(|&z| Cross::new(z, 9, red.stroke_width(3))),
        )
        .map_err(err)?
        .label("open loop, controlled mode")
        .legend(move |(x, y)| Cross::new((x + 10, y), 6, red.stroke_width(3)));
    let green = RGBColor(20, 150, 60);
    chart
        .draw_series(
            p.closed
                .iter()
                .map(|&z| Circle::new(z, 4, green.stroke_width(1))),
        )
        .map_err(err)?
        .label("closed loop on the plant")
        .legend(move |(x, y)| Circle::new((x + 10, y), 4, green.stroke_width(1)));
    chart
        .draw_series(
            p.targets
                .iter()
                .map(|&z| Circle::new(z, 9, green.stroke_width(3))),
        )
        .map_err(err)?
        .label("closed loop, target")
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, green.stroke_width(3)));
    Ok(())
}

/// Open- and closed-loop poles in the complex plane (paper Fig. 3b): every
/// eigenvalue with |lambda| within twice the highest controlled (or unstable,
/// or fifth cable) mode, the controlled ones marked, and rays of constant
/// damping ratio.
pub fn poles_svg(r: &PolesReport) -> PlotResult {
    let p = PoleSets::of(r);
    let all: Vec<&(f64, f64)> = p.open.iter().chain(&p.closed).collect();
    let (rx0, rx1) = all
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), z| (a.min(z.0), b.max(z.0)));
    let ymax = all.iter().fold(0.0f64, |m, z| m.max(z.1));
    let (rx0, rx1) = padded(rx0, rx1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 620)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Open- and closed-loop poles, U0 = {} m/s", r.wind_speed_mps),
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(rx0..rx1, 0.0..ymax * 1.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("real part [1/s]")
            .y_desc("imaginary part [rad/s]")
            .draw()
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, 0.0), (0.0, ymax * 1.1)],
                BLACK.mix(0.5),
            ))
            .map_err(err)?;
        draw_damping_rays(&mut chart, rx0, ymax)?;
        draw_poles(&mut chart, &p)?;
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 0.85)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Min/max per bin: at most ~4000 points per curve, the envelope kept.
fn decimated(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let n = t.len();
    let bin = n.div_ceil(2000).max(1);
    let mut pts = Vec::with_capacity(2 * n / bin + 2);
    for (tc, yc) in t.chunks(bin).zip(y.chunks(bin)) {
        let (imin, imax) = (0..yc.len()).fold((0, 0), |(a, b), i| {
            (
                if yc[i] < yc[a] { i } else { a },
                if yc[i] > yc[b] { i } else { b },
            )
        });
        let (i0, i1) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        pts.push((tc[i0], yc[i0]));
        if i1 != i0 {
            pts.push((tc[i1], yc[i1]));
        }
    }
    pts
}

/// A panel of [`timeseries_svg`]: where, what, the axis label and the
/// series it reads.
type Panel<'a, 'b> = (
    &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    &'a str,
    &'a str,
    &'a dyn Fn(&Simulation) -> &[f64],
);

/// Midspan displacement and the control force against time (paper Fig. 4)
/// for one or several cases at one wind speed, overlaid (one colour per case).
pub fn timeseries_svg(runs: &[(ControlCase, &Simulation)], title: &str) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 760)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (top, bottom) = root.split_vertically(390);
        let t1 = runs
            .iter()
            .filter_map(|(_, s)| s.t.last().copied())
            .fold(1e-9, f64::max);
        let absmax = |f: &dyn Fn(&Simulation) -> &[f64]| {
            runs.iter()
                .flat_map(|(_, s)| f(s).iter())
                .fold(0.0f64, |m, x| m.max(x.abs()))
                .max(1e-9)
        };
        let panels: [Panel<'_, '_>; 2] = [
            (
                &top,
                "midspan displacement",
                "u(L/2) - u_static [m]",
                &|s: &Simulation| &s.midspan[..],
            ),
            (
                &bottom,
                "force on the cable",
                "force [N]",
                &|s: &Simulation| &s.force[..],
            ),
        ];
        for (area, what, ydesc, get) in panels {
            let ym = absmax(get) * 1.1;
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{title}: {what}"), ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(75)
                .build_cartesian_2d(0.0..t1, -ym..ym)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("time [s]")
                .y_desc(ydesc)
                .draw()
                .map_err(err)?;
            for (case, sim) in runs {
                let c = case_color(*case);
                chart
                    .draw_series(LineSeries::new(decimated(&sim.t, get(sim)), c))
                    .map_err(err)?
                    .label(case.name())
                    .legend(line_key(c));
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.85)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// A labelled, coloured line.
type Curve<'a> = (&'a str, RGBColor, Vec<(f64, f64)>);

/// Damping ratio of a mode against the damper coefficient (log axis): the FE
/// model, the exact taut string and Krenk's asymptote, optima marked.
pub fn damper_svg(curve: &rwiv_core::damper_curve::DamperCurve) -> PlotResult {
    let pts = &curve.points;
    let (c0, c1) = (
        pts.first().map_or(1.0, |p| p.coefficient),
        pts.last().map_or(10.0, |p| p.coefficient),
    );
    let ymax = pts
        .iter()
        .flat_map(|p| {
            [
                p.fe_damping_ratio,
                p.krenk_damping_ratio,
                p.exact_damping_ratio.unwrap_or(0.0),
            ]
        })
        .fold(0.0f64, f64::max)
        .max(1e-6)
        * 1.15;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let how = if curve.with_wind {
            ", with wind and rivulet"
        } else {
            ", cable alone"
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Mode {} damping vs damper coefficient (a = {:.3} m{how})",
                    curve.mode, curve.support_distance_m,
                ),
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d((c0..c1).log_scale(), 0.0..ymax)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("damper coefficient c [N s/m]")
            .y_desc("damping ratio [-]")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err)?;
        for (k, (label, color, line)) in damper_curves(pts).into_iter().enumerate() {
            let width = if k == 0 { 6 } else { 2 };
            chart
                .draw_series(LineSeries::new(line, color.stroke_width(width)))
                .map_err(err)?
                .label(label)
                .legend(line_key(color));
        }
        chart.draw_series(optimum_dots(curve)).map_err(err)?;
        // The MR damper's equivalent points (FE damping with its spring).
        let inside = |m: &&rwiv_core::damper_curve::EquivalentPoint| {
            (c0..=c1).contains(&m.coefficient) && m.fe_damping_ratio <= ymax
        };
        let colors = [RGBColor(200, 120, 0), RGBColor(200, 0, 120)];
        let shown = curve.mr.iter().zip(colors).filter(|(m, _)| inside(m));
        for (m, color) in shown {
            chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    (m.coefficient, m.fe_damping_ratio),
                    7,
                    color.filled(),
                )))
                .map_err(err)?
                .label(format!("{} (c_eq, with k_eq)", m.label))
                .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, color.filled()));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.8)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// A dot at each optimum (FE, exact where found, Krenk).
fn optimum_dots(
    curve: &rwiv_core::damper_curve::DamperCurve,
) -> impl Iterator<Item = Circle<(f64, f64), i32>> {
    [
        Some(curve.fe_optimum),
        curve.exact_optimum,
        Some(curve.krenk_optimum),
    ]
    .into_iter()
    .flatten()
    .filter(|o| o.coefficient.is_finite())
    .map(|o| Circle::new((o.coefficient, o.damping_ratio), 4, BLACK.filled()))
}

/// The FE, exact and Krenk curves of a damper curve's points.
fn damper_curves(pts: &[rwiv_core::damper_curve::CurvePoint]) -> [Curve<'static>; 3] {
    [
        (
            "FE model (wide line, drawn beneath the exact one)",
            RGBColor(120, 170, 240),
            pts.iter()
                .map(|p| (p.coefficient, p.fe_damping_ratio))
                .collect(),
        ),
        (
            "exact taut string",
            RGBColor(20, 20, 20),
            pts.iter()
                .filter_map(|p| p.exact_damping_ratio.map(|z| (p.coefficient, z)))
                .collect(),
        ),
        (
            "Krenk's asymptote",
            RGBColor(200, 30, 30),
            pts.iter()
                .map(|p| (p.coefficient, p.krenk_damping_ratio))
                .collect(),
        ),
    ]
}

/// Damping ratio of the tracked cable modes against wind speed, the unstable
/// bands shaded (the stability diagram).
pub fn stability_svg(d: &rwiv_core::stability::StabilityDiagram) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let u = &d.wind_speeds;
        let (x0, x1) = (u[0], u[u.len() - 1]);
        let (lo, hi) = d
            .modes
            .iter()
            .flat_map(|m| m.damping_ratio.iter().copied())
            .fold((0.0f64, 0.0f64), |(a, b), z| (a.min(z), b.max(z)));
        let (lo, hi) = padded(lo.max(-1.0), hi.min(1.0));
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Damping of the cable modes vs mean wind speed ({})", d.case),
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("mean wind speed U0 [m/s]")
            .y_desc("damping ratio [-] (negative: unstable)")
            .y_label_formatter(&|v| format!("{:.2}", v + 0.0))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(d.bands.iter().map(|b| {
                Rectangle::new(
                    [(b.from_mps, lo), (b.to_mps, hi)],
                    RGBColor(250, 215, 215).filled(),
                )
            }))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK))
            .map_err(err)?;
        let colors = [
            RGBColor(200, 30, 30),
            RGBColor(30, 90, 200),
            RGBColor(20, 150, 60),
            RGBColor(150, 60, 180),
            RGBColor(230, 140, 20),
        ];
        for (k, m) in d.modes.iter().enumerate() {
            let color = colors[k % colors.len()];
            chart
                .draw_series(LineSeries::new(
                    u.iter().copied().zip(m.damping_ratio.iter().copied()),
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(format!("cable mode {}", m.cable_mode))
                .legend(line_key(color));
        }
        draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 0.8)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The largest real part over wind speed x yaw as a heat map (red unstable,
/// blue stable, white at zero).
pub fn yaw_map_svg(speeds: &[f64], yaws: &[f64], max_re: &[f64], case: ControlCase) -> PlotResult {
    real_part_map_svg(speeds, yaws, max_re, &case.to_string(), "yaw beta [deg]")
}

/// The tuned controller's closed loop on the full plants over (wind speed,
/// sigma): `grid.max_real_part_per_s` as a map.
pub fn tune_map_svg(grid: &rwiv_core::tune::GridCheck) -> PlotResult {
    let (u, s) = (&grid.wind_speeds_mps, &grid.sigmas_rad_s);
    // Row-major over sigma, then wind (the map's layout).
    let flat: Vec<f64> = (0..s.len())
        .flat_map(|j| (0..u.len()).map(move |i| (i, j)))
        .map(|(i, j)| grid.max_real_part_per_s[i][j])
        .collect();
    real_part_map_svg(
        u,
        s,
        &flat,
        "tuned controller, full plants",
        "rivulet velocity std sigma [rad/s]",
    )
}

/// A map of the largest real part over wind speed (x) and `ys` (y),
/// `max_re` row-major over `ys`.
fn real_part_map_svg(
    speeds: &[f64],
    yaws: &[f64],
    max_re: &[f64],
    case: &str,
    y_desc: &str,
) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let half = |v: &[f64]| {
            if v.len() > 1 {
                0.5 * (v[1] - v[0])
            } else {
                0.5
            }
        };
        let (hu, hb) = (half(speeds), half(yaws));
        // Unstable cells scaled by the largest real part, stable ones by the
        // most negative: both shades stay visible.
        let pos = max_re.iter().fold(1e-12f64, |m, &r| m.max(r));
        let neg = max_re.iter().fold(1e-12f64, |m, &r| m.max(-r));
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Largest real part of the eigenvalues ({case}): red > 0 (up to {pos:.3} 1/s), blue < 0"
                ),
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (speeds[0] - hu)..(speeds[speeds.len() - 1] + hu),
                (yaws[0] - hb)..(yaws[yaws.len() - 1] + hb),
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("mean wind speed U0 [m/s]")
            .y_desc(y_desc)
            .draw()
            .map_err(err)?;
        let cells = yaws
            .iter()
            .enumerate()
            .flat_map(|(i, &b)| speeds.iter().enumerate().map(move |(j, &u)| (i, j, u, b)));
        chart
            .draw_series(cells.map(|(i, j, u, b)| {
                let v = max_re[i * speeds.len() + j];
                let r = if v > 0.0 { v / pos } else { v / neg }.clamp(-1.0, 1.0);
                let fade = |x: f64| (255.0 * (1.0 - x.abs())) as u8;
                let color = if r > 0.0 {
                    RGBColor(255, fade(r), fade(r))
                } else {
                    RGBColor(fade(r), fade(r), 255)
                };
                Rectangle::new([(u - hu, b - hb), (u + hu, b + hb)], color.filled())
            }))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The stroke test's loops: force against displacement (left) and against
/// velocity (right), one curve per command, over the last cycle.
pub fn device_svg(test: &rwiv_core::control::DeviceTest) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let panels = root.split_evenly((1, 2));
        let fmax = test
            .runs
            .iter()
            .flat_map(|r| r.force_n.iter())
            .fold(1.0f64, |m, f| m.max(f.abs()))
            * 1.1;
        let colors = [
            RGBColor(30, 90, 200),
            RGBColor(230, 140, 20),
            RGBColor(200, 30, 30),
        ];
        for (k, panel) in panels.iter().enumerate() {
            let (label, xmax) = if k == 0 {
                ("displacement x [m]", test.amplitude_m * 1.1)
            } else {
                (
                    "velocity x' [m/s]",
                    test.amplitude_m * 2.0 * std::f64::consts::PI * test.frequency_hz * 1.1,
                )
            };
            let mut chart = ChartBuilder::on(panel)
                .caption(
                    format!(
                        "MR damper ({}): force against {}",
                        test.model,
                        &label[..label.find(' ').unwrap_or(0)]
                    ),
                    ("sans-serif", 20),
                )
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(-xmax..xmax, -fmax..fmax)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(label)
                .y_desc("force F [N]")
                .draw()
                .map_err(err)?;
            for (j, r) in test.runs.iter().enumerate() {
                let n = r.t_s.len();
                let cycle = (n - 1) / cycles_of(test, r).max(1);
                let first = n - 1 - cycle;
                let xs = if k == 0 { &r.x_m } else { &r.x_dot_mps };
                let color = colors[j % colors.len()];
                chart
                    .draw_series(LineSeries::new(
                        (first..n).map(|i| (xs[i], r.force_n[i])),
                        color.stroke_width(2),
                    ))
                    .map_err(err)?
                    .label(format!("{:.3} V", r.command_v))
                    .legend(line_key(color));
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 0.8)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The number of cycles in a run's history.
fn cycles_of(test: &rwiv_core::control::DeviceTest, r: &rwiv_core::control::StrokeRun) -> usize {
    let t_end = r.t_s.last().copied().unwrap_or(0.0);
    (t_end * test.frequency_hz).round() as usize
}

/// The cables' lengths and a value per cable, as points.
fn by_length(
    cables: &[&rwiv_core::bridge::CableAssessment],
    f: impl Fn(&rwiv_core::bridge::CableAssessment) -> Option<f64>,
) -> Vec<(f64, f64)> {
    cables
        .iter()
        .filter_map(|c| Some((c.cable.length, f(c).filter(|v| v.is_finite())?)))
        .collect()
}

/// The length axis of the bridge figures, padded.
fn length_range(cables: &[&rwiv_core::bridge::CableAssessment]) -> (f64, f64) {
    let (lo, hi) = cables.iter().fold((f64::INFINITY, 0.0f64), |(a, b), c| {
        (a.min(c.cable.length), b.max(c.cable.length))
    });
    if cables.is_empty() {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(10.0);
    (lo - pad, hi + pad)
}

/// PTI Scruton number of mode 1 against cable length: bare, with the
/// designed damper, with the optimal one; the thresholds as lines.
pub fn bridge_scruton_svg(cables: &[&rwiv_core::bridge::CableAssessment]) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (x0, x1) = length_range(cables);
        let sets = [
            (
                "bare cable",
                RGBColor(200, 30, 30),
                by_length(cables, |c| Some(c.bare.scruton_pti[0])),
            ),
            (
                "designed damper",
                RGBColor(30, 90, 200),
                by_length(cables, |c| Some(c.designed.scruton_pti[0])),
            ),
            (
                "optimal damper (mode 1)",
                RGBColor(20, 150, 60),
                by_length(cables, |c| Some(c.optimal.scruton_pti[0])),
            ),
        ];
        let hi = sets
            .iter()
            .flat_map(|s| s.2.iter().map(|p| p.1))
            .fold(12.0f64, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "PTI Scruton number m zeta / (rho D^2), mode 1, against cable length",
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, 0.0..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("cable length L [m]")
            .y_desc("Sc (PTI) [-]")
            .draw()
            .map_err(err)?;
        for (t, label, color) in [
            (10.0, "PTI threshold 10 (plain)", RGBColor(0, 0, 0)),
            (
                5.0,
                "PTI threshold 5 (helical, dimpled)",
                RGBColor(150, 150, 150),
            ),
        ] {
            chart
                .draw_series(LineSeries::new([(x0, t), (x1, t)], color.stroke_width(2)))
                .map_err(err)?
                .label(label)
                .legend(line_key(color));
        }
        for (label, color, pts) in sets {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.85)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The designed damper's coefficient against cable length (log scale), and
/// the exact optimum of mode 1 for comparison.
pub fn bridge_coefficient_svg(cables: &[&rwiv_core::bridge::CableAssessment]) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (x0, x1) = length_range(cables);
        let design = by_length(cables, |c| {
            Some(c.designed.coefficient_ns_m).filter(|&v| {
                v > 0.0 && c.design_status != rwiv_core::bridge::DesignStatus::Unreachable
            })
        });
        let optimal = by_length(cables, |c| Some(c.optimal.coefficient_ns_m));
        let (lo, hi) = design
            .iter()
            .chain(&optimal)
            .fold((f64::INFINITY, 0.0f64), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let (lo, hi) = if lo.is_finite() {
            (lo / 2.0, hi * 2.0)
        } else {
            (1e3, 1e6)
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Damper coefficient that meets the PTI threshold, against cable length",
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, (lo..hi).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("cable length L [m]")
            .y_desc("c [N s/m]")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(err)?;
        let blue = RGBColor(30, 90, 200);
        let green = RGBColor(20, 150, 60);
        chart
            .draw_series(design.iter().map(|&p| Circle::new(p, 4, blue.filled())))
            .map_err(err)?
            .label("required (first k modes at the threshold)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.filled()));
        chart
            .draw_series(
                optimal
                    .iter()
                    .map(|&p| Cross::new(p, 4, green.stroke_width(2))),
            )
            .map_err(err)?
            .label("exact optimum of mode 1 at the cable's damper position")
            .legend(move |(x, y)| Cross::new((x + 10, y), 4, green.stroke_width(2)));
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 0.85)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The linear model's galloping bands against cable length: a bar per band,
/// the bare cable and with the designed damper side by side.
pub fn bridge_bands_svg(
    cables: &[&rwiv_core::bridge::CableAssessment],
    speeds: (f64, f64),
) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (x0, x1) = length_range(cables);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Galloping bands of the linear model (max Re > 0), against cable length",
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, speeds.0..speeds.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("cable length L [m]")
            .y_desc("mean wind speed U0 [m/s]")
            .draw()
            .map_err(err)?;
        let w = 0.004 * (x1 - x0);
        for (label, color, shift, pick) in [
            ("bare cable", RGBColor(200, 30, 30), -w, 0usize),
            ("with the designed damper", RGBColor(30, 90, 200), w, 1),
        ] {
            let bars: Vec<Rectangle<(f64, f64)>> = cables
                .iter()
                .flat_map(|c| {
                    let state = if pick == 0 { &c.bare } else { &c.designed };
                    let l = c.cable.length + shift;
                    state
                        .verdict
                        .iter()
                        .flat_map(|v| v.bands.iter())
                        .map(move |b| {
                            Rectangle::new([(l - w, b.from_mps), (l + w, b.to_mps)], color.filled())
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            chart
                .draw_series(bars)
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x + 5, y - 5), (x + 15, y + 5)], color.filled())
                });
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.85)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
