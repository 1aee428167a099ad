use dscr::fk::{FkOptions, Method};
fn main() {
    bench_path();
    let pulley = dscr::winch::Pulley::new(0.03, [0.0, 0.0, 1.0]).unwrap();
    let robot = dscr::robots::aras_cam().with_pulleys(Some(pulley)).unwrap();
    let poses = dscr::testing::random_poses(&robot, 1000, 0x0d5c_0001);
    for m in [Method::Nonlinear, Method::LeastSquares] {
        let s = m.solver(&robot, FkOptions::for_robot(&robot)).unwrap();
        let mut it = 0u32; let mut hist = std::collections::BTreeMap::new();
        let mut worst: f64 = 0.0;
        for p in &poses {
            let l = robot.inverse_kinematics(p).unwrap();
            let sol = s.solve(&l).unwrap();
            it += sol.iterations; *hist.entry(sol.iterations).or_insert(0) += 1;
            worst = worst.max((sol.position - p).norm());
        }
        println!("{m}: mean iterations {} hist {:?} worst {worst:e}", it as f64 / 1000.0, hist);
    }
}
#[allow(dead_code)]
fn bench_path() {
    let pulley = dscr::winch::Pulley::new(0.03, [0.0, 0.0, 1.0]).unwrap();
    let mut acc = 0.0;
    let t = std::time::Instant::now();
    let n = 10_000_000;
    for k in 0..n {
        let p = nalgebra::Vector3::new(3.0 + 1e-9 * k as f64, 2.0, -2.5);
        acc += pulley.path(std::hint::black_box(&p)).unwrap().length;
    }
    println!("path: {:.1} ns ({acc})", t.elapsed().as_nanos() as f64 / n as f64);
    let t = std::time::Instant::now();
    for k in 0..n {
        let p = nalgebra::Vector3::new(3.0 + 1e-9 * k as f64, 2.0, -2.5);
        acc += std::hint::black_box(&p).norm();
    }
    println!("norm: {:.1} ns ({acc})", t.elapsed().as_nanos() as f64 / n as f64);
    let t = std::time::Instant::now();
    for k in 0..n {
        let x = 3.0 + 1e-9 * k as f64;
        acc += std::hint::black_box(x).atan2(2.0);
    }
    println!("atan2: {:.1} ns ({acc})", t.elapsed().as_nanos() as f64 / n as f64);
}
