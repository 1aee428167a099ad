//! Plane sections of the geometric method's region (the paper's Fig. 7): which points of a
//! grid in an axis-aligned plane lie in every cable's lower half-shell, and where the shells'
//! inner and outer spheres cut the plane.

use nalgebra::Vector3;

use super::solver::Geometric;
use crate::error::{Error, Result};
use crate::robot::check_position;

/// An axis-aligned plane of the workspace: horizontal at a height `z`, or vertical at
/// `x = c` or `y = c` (m). A point of the plane has two coordinates (m), along
/// [`axes`](Self::axes): (x, y) on a horizontal plane, (x, z) on `y = c`, (y, z) on `x = c`.
///
/// # Example
///
/// ```
/// use dscr::fk::SectionPlane;
/// use nalgebra::Vector3;
///
/// let plane = SectionPlane::at_y(-0.5); // the vertical plane y = -0.5 m
/// assert_eq!(plane.axes(), [0, 2]); // its coordinates are x and z
/// assert_eq!(plane.point([1.0, -2.0]), Vector3::new(1.0, -0.5, -2.0));
/// assert_eq!(plane.coordinates(&Vector3::new(1.0, 7.0, -2.0)), [1.0, -2.0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionPlane {
    /// The axis normal to the plane.
    normal: Normal,
    /// The plane's coordinate along its normal (m).
    level: f64,
}

/// The axis normal to a [`SectionPlane`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Normal {
    X,
    Y,
    Z,
}

impl SectionPlane {
    /// The horizontal plane at height `z` (m); its coordinates are (x, y).
    pub fn at_z(z: f64) -> Self {
        Self {
            normal: Normal::Z,
            level: z,
        }
    }

    /// The vertical plane `y = y` (m); its coordinates are (x, z).
    pub fn at_y(y: f64) -> Self {
        Self {
            normal: Normal::Y,
            level: y,
        }
    }

    /// The vertical plane `x = x` (m); its coordinates are (y, z).
    pub fn at_x(x: f64) -> Self {
        Self {
            normal: Normal::X,
            level: x,
        }
    }

    /// The three planes through `point` (m) that the paper's Fig. 7 shows: horizontal, then
    /// `y = point.y`, then `x = point.x`.
    pub fn through(point: &Vector3<f64>) -> [Self; 3] {
        [
            Self::at_z(point.z),
            Self::at_y(point.y),
            Self::at_x(point.x),
        ]
    }

    /// The axis normal to the plane: 0 for x, 1 for y, 2 for z.
    pub fn normal(&self) -> usize {
        match self.normal {
            Normal::X => 0,
            Normal::Y => 1,
            Normal::Z => 2,
        }
    }

    /// The plane's coordinate along its [`normal`](Self::normal) (m): its height for a
    /// horizontal plane.
    pub fn level(&self) -> f64 {
        self.level
    }

    /// Whether the plane is horizontal (normal to z).
    pub fn is_horizontal(&self) -> bool {
        self.normal == Normal::Z
    }

    /// The axes of the plane's two coordinates, in increasing order (0 x, 1 y, 2 z).
    pub fn axes(&self) -> [usize; 2] {
        match self.normal {
            Normal::X => [1, 2],
            Normal::Y => [0, 2],
            Normal::Z => [0, 1],
        }
    }

    /// The point of the workspace (m) at plane coordinates `[u, v]` (m).
    pub fn point(&self, [u, v]: [f64; 2]) -> Vector3<f64> {
        let level = self.level;
        match self.normal {
            Normal::X => Vector3::new(level, u, v),
            Normal::Y => Vector3::new(u, level, v),
            Normal::Z => Vector3::new(u, v, level),
        }
    }

    /// The plane coordinates (m) of `point` (m) projected on the plane.
    pub fn coordinates(&self, point: &Vector3<f64>) -> [f64; 2] {
        match self.normal {
            Normal::X => [point.y, point.z],
            Normal::Y => [point.x, point.z],
            Normal::Z => [point.x, point.y],
        }
    }

    /// The signed distance (m) from the plane to `point` (m), along its normal.
    pub fn distance(&self, point: &Vector3<f64>) -> f64 {
        let along = match self.normal {
            Normal::X => point.x,
            Normal::Y => point.y,
            Normal::Z => point.z,
        };
        along - self.level
    }
}

/// Which sphere of a cable's shell `l_i - R <= |P - A_i| <= l_i + R` a circle comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShellSphere {
    /// The inner sphere, of radius `l_i - R` (m).
    Inner,
    /// The outer sphere, of radius `l_i + R` (m).
    Outer,
}

/// Where one sphere of a cable's shell cuts a [`SectionPlane`]: the circle of radius
/// `sqrt(r^2 - d^2)` about the anchor's projection, `r` the sphere's radius and `d` the
/// anchor's distance from the plane (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellCircle {
    /// The cable, from 1.
    pub cable: usize,
    /// The sphere cut.
    pub sphere: ShellSphere,
    /// The centre in plane coordinates (m): the nominal anchor projected on the plane.
    pub centre: [f64; 2],
    /// The radius (m), > 0.
    pub radius: f64,
}

/// A plane section of the region [`Geometric::section`] computes: a grid of cell centres
/// over a window of the plane, each marked in or out of the region, and the circles where
/// the cables' shells cut the plane.
///
/// # Example
///
/// ```
/// use dscr::fk::{ForwardKinematics, Geometric, SectionPlane};
/// use nalgebra::Vector3;
///
/// let robot = dscr::robots::aras_cam();
/// let lengths = robot.inverse_kinematics(&Vector3::new(0.5, -0.5, -2.0))?;
/// let geometric = Geometric::new(&robot)?.with_home_correction(false);
/// let region = geometric.solve(&lengths)?.region.expect("a region");
/// let plane = SectionPlane::at_z(region.centroid.z);
/// let window = [
///     plane.coordinates(&region.min).map(|c| c - 0.1),
///     plane.coordinates(&region.max).map(|c| c + 0.1),
/// ];
/// let section = geometric.section(&lengths, &plane, window, 101)?;
/// assert_eq!(section.inside.len(), 101 * 101);
/// assert!(section.inside.contains(&true) && section.inside.contains(&false));
/// // Two circles a cable (inner and outer sphere): all four cables reach the plane.
/// assert_eq!(section.circles.len(), 8);
/// # Ok::<(), dscr::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// The plane cut.
    pub plane: SectionPlane,
    /// The cell centres along the plane's first coordinate (m), increasing: `resolution`
    /// cells of equal width across the window.
    pub us: Vec<f64>,
    /// The cell centres along the plane's second coordinate (m), increasing.
    pub vs: Vec<f64>,
    /// Whether each cell centre lies in the region ([`Geometric::contains`]), row by row:
    /// `inside[iv * us.len() + iu]` for the point `(us[iu], vs[iv])`.
    pub inside: Vec<bool>,
    /// The circles where the cables' spheres cut the plane, cable by cable, each cable's
    /// inner sphere before its outer one; a sphere that does not reach the plane (or an inner
    /// sphere of radius `l_i - R <= 0`) has none.
    pub circles: Vec<ShellCircle>,
}

impl Section {
    /// Every cell centre (m) with whether it lies in the region, row by row as in
    /// [`inside`](Self::inside).
    pub fn cells(&self) -> impl Iterator<Item = (Vector3<f64>, bool)> + '_ {
        self.vs
            .iter()
            .flat_map(move |&v| self.us.iter().map(move |&u| self.plane.point([u, v])))
            .zip(self.inside.iter().copied())
    }
}

impl Geometric {
    /// The most cells per axis a [`section`](Self::section) has.
    pub const MAX_SECTION_RESOLUTION: usize = 4096;

    /// The section of the region for `readings` (m) by `plane`, over the window from
    /// `window[0]` to `window[1]` (plane coordinates, m) cut into `resolution` x
    /// `resolution` equal cells: whether each cell's centre lies in the region, and the
    /// circles where every cable's inner and outer spheres cut the plane (see [`Section`]).
    /// The shells are straight: with pulleys, pass [`Geometric::shell_readings`].
    ///
    /// Fails on readings [`contains`](Self::contains) rejects, a window corner that is not
    /// finite or beyond [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE), a window empty along either
    /// coordinate, and a resolution of 0 or above
    /// [`MAX_SECTION_RESOLUTION`](Self::MAX_SECTION_RESOLUTION).
    pub fn section(
        &self,
        readings: &[f64],
        plane: &SectionPlane,
        window: [[f64; 2]; 2],
        resolution: usize,
    ) -> Result<Section> {
        let g = &self.geometry;
        g.check(readings)?;
        if !(1..=Self::MAX_SECTION_RESOLUTION).contains(&resolution) {
            return Err(Error::SectionResolution {
                resolution,
                max: Self::MAX_SECTION_RESOLUTION,
            });
        }
        for corner in window {
            check_position("section window corner", &plane.point(corner))?;
        }
        let [[u0, v0], [u1, v1]] = window;
        if !(u0 < u1 && v0 < v1) {
            return Err(Error::EmptySectionWindow {
                min: [u0, v0],
                max: [u1, v1],
            });
        }
        let centres = |low: f64, high: f64| -> Vec<f64> {
            (0..resolution)
                .map(|i| low + (high - low) * (i as f64 + 0.5) / resolution as f64)
                .collect()
        };
        let (us, vs) = (centres(u0, u1), centres(v0, v1));
        let inside = vs
            .iter()
            .flat_map(|&v| us.iter().map(move |&u| [u, v]))
            .map(|uv| g.in_lower_shells(&(plane.point(uv) - g.origin), readings, self.radius))
            .collect();
        Ok(Section {
            plane: *plane,
            us,
            vs,
            inside,
            circles: self.shell_circles(readings, plane),
        })
    }

    /// The circles where the spheres of checked `readings`' shells cut `plane`.
    fn shell_circles(&self, readings: &[f64], plane: &SectionPlane) -> Vec<ShellCircle> {
        let g = &self.geometry;
        let mut circles = Vec::with_capacity(2 * g.cable_count());
        for (i, (relative, length)) in g.anchors.iter().zip(g.lengths(readings)).enumerate() {
            let anchor = relative + g.origin;
            let d = -plane.distance(&anchor);
            for (r, sphere) in [
                (length - self.radius, ShellSphere::Inner),
                (length + self.radius, ShellSphere::Outer),
            ] {
                if r > 0.0 && r * r > d * d {
                    circles.push(ShellCircle {
                        cable: i + 1,
                        sphere,
                        centre: plane.coordinates(&anchor),
                        radius: (r * r - d * d).sqrt(),
                    });
                }
            }
        }
        circles
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::ForwardKinematics;

    fn aras_cam_at(truth: Vector3<f64>) -> (Geometric, Vec<f64>) {
        let robot = crate::robots::aras_cam();
        let lengths = robot.inverse_kinematics(&truth).unwrap();
        let geometric = Geometric::new(&robot).unwrap().with_home_correction(false);
        (geometric, lengths)
    }

    #[test]
    fn every_cell_the_section_puts_inside_is_in_the_region_and_so_is_none_outside() {
        let (geometric, lengths) = aras_cam_at(Vector3::new(0.8, -0.4, -1.9));
        let region = geometric.solve(&lengths).unwrap().region.unwrap();
        for plane in SectionPlane::through(&region.centroid) {
            let window = [
                plane.coordinates(&region.min).map(|c| c - 0.05),
                plane.coordinates(&region.max).map(|c| c + 0.05),
            ];
            let section = geometric.section(&lengths, &plane, window, 61).unwrap();
            assert_eq!((section.us.len(), section.vs.len()), (61, 61));
            assert!(section.inside.contains(&true), "{plane:?}");
            assert!(section.inside.contains(&false), "{plane:?}");
            assert_eq!(section.cells().count(), 61 * 61);
            for (k, (p, inside)) in section.cells().enumerate() {
                assert_eq!(p, plane.point([section.us[k % 61], section.vs[k / 61]]));
                assert_eq!(plane.distance(&p), 0.0);
                assert_eq!(geometric.contains(&lengths, &p).unwrap(), inside, "{p:?}");
                if inside {
                    assert!((0..3).all(|k| region.min[k] <= p[k] && p[k] <= region.max[k]));
                }
            }
            // Cell centres, half a cell in from the window's edges.
            let half = 0.5 * (window[1][0] - window[0][0]) / 61.0;
            assert!((section.us[0] - (window[0][0] + half)).abs() < 1e-12);
            assert!((section.us[60] - (window[1][0] - half)).abs() < 1e-12);
        }
    }

    #[test]
    fn circle_radii_are_the_spheres_cut_by_the_plane() {
        let (geometric, lengths) = aras_cam_at(Vector3::new(0.5, 1.0, -2.0));
        let r = geometric.anchor_radius();
        let anchors = crate::robots::aras_cam().anchors().collect::<Vec<_>>();
        let plane = SectionPlane::at_x(0.3);
        let section = geometric
            .section(&lengths, &plane, [[0.0, -2.5], [2.0, -1.5]], 3)
            .unwrap();
        assert_eq!(section.circles.len(), 8);
        for (k, circle) in section.circles.iter().enumerate() {
            let cable = k / 2 + 1;
            let (sphere, l) = if k % 2 == 0 {
                (ShellSphere::Inner, lengths[cable - 1] - r)
            } else {
                (ShellSphere::Outer, lengths[cable - 1] + r)
            };
            let a = anchors[cable - 1];
            let d = 0.3 - a.x;
            assert_eq!((circle.cable, circle.sphere), (cable, sphere));
            assert_eq!(circle.centre, [a.y, a.z]);
            assert!(
                (circle.radius - (l * l - d * d).sqrt()).abs() < 1e-12,
                "{circle:?}"
            );
        }
        // A plane beyond an inner sphere's reach cuts only the outer ones; one beyond both,
        // nothing.
        let far = lengths.iter().cloned().fold(0.0, f64::max);
        let just_outer = SectionPlane::at_z(-far);
        let section = geometric
            .section(&lengths, &just_outer, [[-1.0, -1.0], [1.0, 1.0]], 2)
            .unwrap();
        assert!(
            section
                .circles
                .iter()
                .all(|c| c.sphere == ShellSphere::Outer)
        );
        assert!(!section.circles.is_empty());
        let beyond = SectionPlane::at_z(-far - 2.0 * r);
        let section = geometric
            .section(&lengths, &beyond, [[-1.0, -1.0], [1.0, 1.0]], 2)
            .unwrap();
        assert!(section.circles.is_empty());
        assert!(!section.inside.contains(&true));
    }

    #[test]
    fn bad_sections_are_errors_that_name_the_problem() {
        let (geometric, lengths) = aras_cam_at(Vector3::new(0.0, 0.0, -2.0));
        let plane = SectionPlane::at_z(-2.0);
        let window = [[-1.0, -1.0], [1.0, 1.0]];
        let message = |readings: &[f64], window, resolution| {
            geometric
                .section(readings, &plane, window, resolution)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            message(&lengths, window, 0),
            "section resolution 0 must be from 1 to 4096 cells per axis"
        );
        assert_eq!(
            message(&lengths, window, 4097),
            "section resolution 4097 must be from 1 to 4096 cells per axis"
        );
        assert_eq!(
            message(&lengths, [[1.0, -1.0], [1.0, 1.0]], 10),
            "the section window from [1.0, -1.0] to [1.0, 1.0] (m) is empty: each coordinate needs min < max"
        );
        assert_eq!(
            message(&lengths, [[-1.0, f64::NAN], [1.0, 1.0]], 10),
            Error::NonFinitePosition {
                what: "section window corner",
                position: [-1.0, f64::NAN, -2.0],
            }
            .to_string()
        );
        assert_eq!(
            message(&lengths[..3], window, 10),
            "expected 4 cable lengths, got 3"
        );
    }
}
