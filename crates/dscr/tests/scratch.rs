use nalgebra::*;
use dscr::fk::*;
#[test]
fn scratch() {
    let a = [[1.0,0.0,0.0], [-0.4999999999999998,0.5196152422706632,0.0], [-0.5000000000000004,-0.519615242270663,0.]];
    let p = Vector3::new(0.0,0.0,-0.07937253933193775);
    let robot = dscr::Robot::from_anchors("x", &a).unwrap();
    let l = robot.inverse_kinematics(&p).unwrap();
    let s = LeastSquares::new(&robot).unwrap().solve(&l).unwrap();
    println!("{s:?}");
    let m = {
    let rows: Vec<Vector3<f64>> = robot.anchors().map(|a| (s.position-a).normalize()).collect();
    let j = Matrix3::from_fn(|r,c| rows[r][c]);
    j.transpose()*j };
    let p1 = m[(0, 1)].powi(2) + m[(0, 2)].powi(2) + m[(1, 2)].powi(2);
    let q = m.trace() / 3.0;
    let p2 = (m[(0, 0)] - q).powi(2) + (m[(1, 1)] - q).powi(2) + (m[(2, 2)] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let b = (m - Matrix3::from_diagonal_element(q)) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let largest = q + 2.0 * p * phi.cos();
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    println!("{smallest} {largest} {}", (largest/smallest).sqrt());
}
