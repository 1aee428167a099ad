//! What the figure tests share: synthetic figures, reading a PNG back, and the demo that
//! draws every kind of figure for a look by eye.

use std::fs::File;
use std::path::Path;

use super::{
    Circle, ColourScale, HeatmapFigure, HeatmapPanel, HistogramFigure, HistogramSeries, LineFigure,
    Marker, Path3dFigure, Path3dSeries, SectionFigure, SectionPanel, Series, heatmap, histogram,
    line_plot, path3d, sections,
};

/// A decoded RGB image.
pub(super) struct Image {
    pub width: u32,
    pub height: u32,
    pixels: Vec<u8>,
}

impl Image {
    pub(super) fn pixel(&self, x: i32, y: i32) -> [u8; 3] {
        let at = 3 * (y as usize * self.width as usize + x as usize);
        [self.pixels[at], self.pixels[at + 1], self.pixels[at + 2]]
    }

    /// How many pixels have exactly this colour.
    pub(super) fn count(&self, colour: [u8; 3]) -> usize {
        self.pixels
            .chunks_exact(3)
            .filter(|p| **p == colour)
            .count()
    }

    /// How many distinct colours the image has.
    pub(super) fn colours(&self) -> usize {
        let mut colours: Vec<&[u8]> = self.pixels.chunks_exact(3).collect();
        colours.sort_unstable();
        colours.dedup();
        colours.len()
    }
}

/// Reads the 8-bit RGB PNG at `path`, failing the test on anything else.
pub(super) fn read_png(path: &Path) -> Image {
    let mut signature = [0u8; 8];
    std::io::Read::read_exact(&mut File::open(path).unwrap(), &mut signature).unwrap();
    assert_eq!(
        signature,
        *b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    let mut reader = png::Decoder::new(File::open(path).unwrap())
        .read_info()
        .unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!(
        (info.color_type, info.bit_depth),
        (png::ColorType::Rgb, png::BitDepth::Eight)
    );
    pixels.truncate(info.buffer_size());
    Image {
        width: info.width,
        height: info.height,
        pixels,
    }
}

/// The samples from `start` to `end` with `n` points.
pub(super) fn samples(start: f64, end: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| start + (end - start) * k as f64 / (n - 1) as f64)
        .collect()
}

/// `1 / (x^2 + y^2 + 0.1)`, times `scale`, over `xs` and `ys`: highest at the origin.
pub(super) fn peak(xs: &[f64], ys: &[f64], scale: f64) -> Vec<f64> {
    ys.iter()
        .flat_map(|y| xs.iter().map(move |x| scale / (x * x + y * y + 0.1)))
        .collect()
}

/// The ARAS-CAM anchors: the corners of an 8 m x 6 m rectangle.
pub(super) const ANCHORS: [(f64, f64); 4] = [(-4.0, -3.0), (4.0, -3.0), (4.0, 3.0), (-4.0, 3.0)];

/// A figure of `values.len()` panels over `xs` x `ys`.
pub(super) fn figure<'a>(
    xs: &'a [f64],
    ys: &'a [f64],
    values: &'a [Vec<f64>],
    scale: ColourScale,
    shared_scale: bool,
) -> HeatmapFigure<'a> {
    HeatmapFigure {
        title: "Kinematic sensitivity to anchor x (inf-norm), ARAS-CAM".to_owned(),
        colour_bar_label: "sigma (m of position per m of parameter error)".to_owned(),
        x_label: "x (m)".to_owned(),
        y_label: "y (m)".to_owned(),
        panels: values
            .iter()
            .enumerate()
            .map(|(k, values)| HeatmapPanel {
                title: format!("z = {} m", -0.5 - 0.5 * k as f64),
                xs,
                ys,
                values,
            })
            .collect(),
        markers: ANCHORS.to_vec(),
        scale,
        shared_scale,
        not_finite_label: crate::plot::NOT_FINITE_LABEL.to_owned(),
    }
}

/// Draws every kind of figure into /tmp/dscr-plot-demo/ to be looked at, and times the
/// paper's map (141 x 101 cells at four heights):
/// `cargo test --release -p dscr-cli plot::tests::demo -- --ignored --nocapture`.
#[test]
#[ignore = "writes /tmp/dscr-plot-demo/*.png to be looked at"]
fn demo() {
    let dir = Path::new("/tmp/dscr-plot-demo");
    std::fs::create_dir_all(dir).unwrap();

    // Something like the sensitivity over the ARAS-CAM workspace: small in the middle,
    // growing towards the anchors and the anchor plane, infinite on a line at the top.
    let xs = samples(-3.5, 3.5, 141);
    let ys = samples(-2.5, 2.5, 101);
    let heights = [-0.2, -1.0, -2.0, -3.0];
    let maps: Vec<Vec<f64>> = heights
        .iter()
        .map(|&z: &f64| {
            ys.iter()
                .flat_map(|&y| {
                    xs.iter().map(move |&x| {
                        let edge = ((x / 4.0).powi(2) + (y / 3.0).powi(2)).min(0.999);
                        if z > -0.5 && y.abs() < 0.02 && x > 1.0 {
                            f64::INFINITY
                        } else {
                            0.3 * (1.0 + 2.0 * edge) / (1.0 - edge) / (-z).powf(1.5)
                        }
                    })
                })
                .collect()
        })
        .collect();
    let mut map = figure(&xs, &ys, &maps, ColourScale::Log, true);
    for (panel, z) in map.panels.iter_mut().zip(heights) {
        panel.title = format!("z = {z} m");
    }
    let start = std::time::Instant::now();
    heatmap(&dir.join("heatmap-4-shared-log.png"), &map).unwrap();
    println!("141 x 101 x 4 heat map: {:?}", start.elapsed());

    map.scale = ColourScale::Linear;
    map.shared_scale = false;
    heatmap(&dir.join("heatmap-4-per-panel-linear.png"), &map).unwrap();

    let one = figure(&xs, &ys, &maps[1..2], ColourScale::Log, true);
    heatmap(&dir.join("heatmap-1.png"), &one).unwrap();
    let two = figure(&xs, &ys, &maps[..2], ColourScale::Log, true);
    heatmap(&dir.join("heatmap-2.png"), &two).unwrap();
    let six: Vec<Vec<f64>> = (0..6).map(|k| maps[k % 4].clone()).collect();
    let mut six = figure(&xs, &ys, &six, ColourScale::Log, true);
    six.markers.clear();
    heatmap(&dir.join("heatmap-6-no-markers.png"), &six).unwrap();

    let zs = samples(-0.01, -3.0, 300);
    let profile = |scale: f64| Series {
        label: format!("anchor set {scale}"),
        points: zs
            .iter()
            .map(|&z| (z, scale * 0.3 / (-z).powf(1.5)))
            .collect(),
    };
    let mut broken = profile(4.0);
    broken.points[100].1 = f64::NAN;
    broken.points[150].1 = f64::INFINITY;
    broken.label = "with a gap".to_owned();
    let mut lines = LineFigure {
        title: "Kinematic sensitivity (inf-norm) along x = 0 m, y = 0 m, ARAS-CAM".to_owned(),
        x_label: "z (m)".to_owned(),
        y_label: "sigma (m per m)".to_owned(),
        series: vec![profile(1.0), profile(2.0), broken],
        log_y: true,
    };
    line_plot(&dir.join("line-log.png"), &lines).unwrap();
    lines.log_y = false;
    lines.series.truncate(2);
    for series in &mut lines.series {
        series.points.retain(|p| p.0 < -0.5);
    }
    line_plot(&dir.join("line-linear.png"), &lines).unwrap();
}

/// Draws the paper's Fig. 7 for the ARAS-CAM into /tmp/dscr-plot-demo/sections.png, to be
/// looked at: the shells of four cables whose true anchors lie up to 0.2 m from the nominal
/// ones, cut through the centroid of their intersection:
/// `cargo test --release -p dscr-cli plot::tests::sections_demo -- --ignored`.
#[test]
#[ignore = "writes /tmp/dscr-plot-demo/sections.png to be looked at"]
fn sections_demo() {
    type P = [f64; 3];
    let distance =
        |a: P, b: P| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    let anchors: [P; 4] = [
        [-4.0, -3.0, 0.0],
        [-4.0, 3.0, 0.0],
        [4.0, 3.0, 0.0],
        [4.0, -3.0, 0.0],
    ];
    let offsets: [P; 4] = [
        [0.12, -0.08, 0.05],
        [-0.1, 0.15, -0.06],
        [0.05, 0.1, 0.12],
        [-0.15, -0.05, 0.1],
    ];
    let radius = 0.25;
    let truth: P = [0.9, -0.6, -2.2];
    let lengths: Vec<f64> = anchors
        .iter()
        .zip(offsets)
        .map(|(a, o)| distance(truth, [a[0] + o[0], a[1] + o[1], a[2] + o[2]]))
        .collect();
    let inside = |p: P| {
        p[2] < 0.0
            && anchors
                .iter()
                .zip(&lengths)
                .all(|(a, l)| (l - radius..=l + radius).contains(&distance(p, *a)))
    };
    // The region's bounding box from a coarse sampling, its centroid from a fine one.
    let boxed = |low: P, high: P, step: f64| {
        let n = |k: usize| ((high[k] - low[k]) / step).ceil() as usize;
        let mut points = Vec::new();
        for i in 0..=n(0) {
            for j in 0..=n(1) {
                for k in 0..=n(2) {
                    let p = [
                        low[0] + step * i as f64,
                        low[1] + step * j as f64,
                        low[2] + step * k as f64,
                    ];
                    if inside(p) {
                        points.push(p);
                    }
                }
            }
        }
        points
    };
    let coarse = boxed(
        [truth[0] - 2.0, truth[1] - 2.0, truth[2] - 2.0],
        [truth[0] + 2.0, truth[1] + 2.0, truth[2] + 2.0],
        0.04,
    );
    let (mut low, mut high) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &coarse {
        for k in 0..3 {
            low[k] = low[k].min(p[k] - 0.04);
            high[k] = high[k].max(p[k] + 0.04);
        }
    }
    let fine = boxed(low, high, 0.01);
    let mut centroid = [0.0; 3];
    for p in &fine {
        for k in 0..3 {
            centroid[k] += p[k] / fine.len() as f64;
        }
    }

    let margin = 0.25 * (0..3).map(|k| high[k] - low[k]).fold(0.0, f64::max);
    let names = ["x", "y", "z"];
    let planes = [(0, 1, 2), (0, 2, 1), (1, 2, 0)];
    let grids: Vec<(Vec<f64>, Vec<f64>, Vec<bool>)> = planes
        .iter()
        .map(|&(a, b, _)| {
            let xs = samples(low[a] - margin, high[a] + margin, 200);
            let ys = samples(low[b] - margin, high[b] + margin, 200);
            let mask = ys
                .iter()
                .flat_map(|&v| {
                    xs.iter().map(move |&u| {
                        let mut p = centroid;
                        p[a] = u;
                        p[b] = v;
                        p
                    })
                })
                .map(&inside)
                .collect();
            (xs, ys, mask)
        })
        .collect();
    let panels = || -> Vec<SectionPanel> {
        planes
            .iter()
            .zip(&grids)
            .map(|(&(a, b, fixed), (xs, ys, mask))| {
                let level = centroid[fixed];
                let circles = anchors
                    .iter()
                    .zip(&lengths)
                    .enumerate()
                    .flat_map(|(i, (anchor, l))| {
                        let d = level - anchor[fixed];
                        [(l - radius, true), (l + radius, false)]
                            .into_iter()
                            .filter(move |(r, _)| r * r > d * d)
                            .map(move |(r, inner)| Circle {
                                centre: (anchor[a], anchor[b]),
                                radius: (r * r - d * d).sqrt(),
                                cable: i + 1,
                                inner,
                            })
                    })
                    .collect();
                let kind = if fixed == 2 { "horizontal" } else { "vertical" };
                SectionPanel {
                    title: format!("{kind} section {} = {level:.3} m", names[fixed]),
                    x_label: format!("{} (m)", names[a]),
                    y_label: format!("{} (m)", names[b]),
                    xs,
                    ys,
                    inside: mask,
                    circles,
                    markers: vec![
                        Marker {
                            at: (centroid[a], centroid[b]),
                            label: "centroid".to_owned(),
                        },
                        Marker {
                            at: (truth[a], truth[b]),
                            label: "truth".to_owned(),
                        },
                    ],
                    rectangle: Some(((low[a], low[b]), (high[a], high[b]))),
                    view: (
                        (low[a] - margin, low[b] - margin),
                        (high[a] + margin, high[b] + margin),
                    ),
                }
            })
            .collect()
    };
    let figure = SectionFigure {
        title: "Intersection of the uncertainty shells (R = 0.25 m), ARAS-CAM".to_owned(),
        panels: panels(),
        cable_count: 4,
    };
    let dir = Path::new("/tmp/dscr-plot-demo");
    std::fs::create_dir_all(dir).unwrap();
    let start = std::time::Instant::now();
    sections(&dir.join("sections.png"), &figure).unwrap();
    println!("sections: {:?}, box {low:?} to {high:?}", start.elapsed());
    for n in [1, 2] {
        let few = SectionFigure {
            panels: panels().into_iter().skip(3 - n).collect(),
            title: format!("{n} of the sections"),
            cable_count: 4,
        };
        sections(&dir.join(format!("sections-{n}.png")), &few).unwrap();
    }
}

/// A number in -0.5..0.5 that looks random, the same for the same `k` and `seed`.
pub(super) fn jitter(k: usize, seed: f64) -> f64 {
    let t = ((k as f64 * 12.9898 + seed * 78.233).sin() * 43758.5453).fract();
    t.abs() - 0.5
}

/// About a normal sample of `n` values with mean `mean` and deviation `deviation`: the sums
/// of four jitters, scaled.
pub(super) fn normalish(n: usize, mean: f64, deviation: f64, seed: f64) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let sum: f64 = (0..4).map(|j| jitter(4 * k + j, seed)).sum();
            // Four uniforms on -0.5..0.5 have a variance of 1/3.
            mean + deviation * sum * 3f64.sqrt()
        })
        .collect()
}

/// `n` points of a spiral through the ARAS-CAM workspace: three turns outwards from the
/// middle, going down from z = -1 m to -2.5 m.
pub(super) fn helix(n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let t = k as f64 / (n - 1).max(1) as f64;
            let angle = 3.0 * std::f64::consts::TAU * t;
            let radius = 0.3 + 2.2 * t;
            [
                radius * angle.cos(),
                0.75 * radius * angle.sin(),
                -1.0 - 1.5 * t,
            ]
        })
        .collect()
}

/// The spiral and three methods' estimates of it, method k off by noise of `noise` (m) and
/// by `k` times `offset` (m) in y and z, with the ARAS-CAM anchors.
pub(super) fn path_figure(noise: f64, offset: f64) -> Path3dFigure {
    let truth = helix(240);
    let methods = ["conventional", "least squares", "nonlinear"];
    let mut series = vec![Path3dSeries {
        label: "true path".to_owned(),
        points: truth.clone(),
        line: true,
    }];
    for (m, name) in methods.iter().enumerate() {
        let scale = noise * (3 - m) as f64;
        series.push(Path3dSeries {
            label: (*name).to_owned(),
            points: truth
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let seed = m as f64 + 1.0;
                    [
                        p[0] + scale * jitter(3 * k, seed),
                        p[1] + scale * jitter(3 * k + 1, seed) + offset * (m + 1) as f64,
                        p[2] + scale * jitter(3 * k + 2, seed) + offset * (m + 1) as f64,
                    ]
                })
                .step_by(2)
                .collect(),
            line: false,
        });
    }
    Path3dFigure {
        title: "Spiral path and forward-kinematics estimates, ARAS-CAM".to_owned(),
        series,
        anchors: ANCHORS.iter().map(|&(x, y)| [x, y, 0.0]).collect(),
    }
}

/// Three methods' mean errors per trial, in mm.
pub(super) fn histogram_figure(bins: usize) -> HistogramFigure {
    HistogramFigure {
        title: "Mean position error per trial, 200 trials, ARAS-CAM".to_owned(),
        x_label: "mean error per trial (mm)".to_owned(),
        series: vec![
            HistogramSeries {
                label: "conventional".to_owned(),
                values: normalish(200, 42.0, 8.0, 1.0),
            },
            HistogramSeries {
                label: "least squares".to_owned(),
                values: normalish(200, 30.0, 6.0, 2.0),
            },
            HistogramSeries {
                label: "nonlinear".to_owned(),
                values: normalish(200, 18.0, 4.0, 3.0),
            },
        ],
        bins,
    }
}

/// Draws the paper's Fig. 8 (a spiral path and its estimates, the histogram of the mean
/// errors) into /tmp/dscr-plot-demo/, to be looked at:
/// `cargo test -p dscr-cli plot::tests::simulate_demo -- --ignored`.
#[test]
#[ignore = "writes /tmp/dscr-plot-demo/path3d*.png and histogram*.png to be looked at"]
fn simulate_demo() {
    let dir = Path::new("/tmp/dscr-plot-demo");
    std::fs::create_dir_all(dir).unwrap();
    path3d(&dir.join("path3d.png"), &path_figure(0.03, 0.0)).unwrap();
    let mut wide = path_figure(0.08, 0.0);
    wide.title = "Estimates with large errors".to_owned();
    path3d(&dir.join("path3d-noisy.png"), &wide).unwrap();
    // A robot longer in y than in x, with anchors at two heights.
    let mut long = path_figure(0.03, 0.0);
    long.title = "A long, narrow workspace".to_owned();
    for series in &mut long.series {
        for p in &mut series.points {
            *p = [0.5 * p[1], 1.5 * p[0], p[2] - 1.0];
        }
    }
    for (k, anchor) in long.anchors.iter_mut().enumerate() {
        *anchor = [
            0.5 * anchor[1],
            1.5 * anchor[0],
            if k % 2 == 0 { 0.0 } else { -0.8 },
        ];
    }
    path3d(&dir.join("path3d-long.png"), &long).unwrap();
    histogram(&dir.join("histogram.png"), &histogram_figure(30)).unwrap();
    let mut many = histogram_figure(40);
    for k in 0..3 {
        let mut more = normalish(200, 25.0 + 10.0 * k as f64, 9.0, 4.0 + k as f64);
        more.truncate(50);
        many.series.push(HistogramSeries {
            label: format!("method {}", k + 4),
            values: more,
        });
    }
    histogram(&dir.join("histogram-6.png"), &many).unwrap();
    let mut one = histogram_figure(12);
    one.series.truncate(1);
    histogram(&dir.join("histogram-1.png"), &one).unwrap();
}
