//! The elastic catenary ([`dscr::catenary`]) against independent computations: the elastic
//! straight cable as the weight goes to zero, the inextensible catenary in its cosh form
//! integrated numerically, the parabola's length for shallow sag, a discretised chain of
//! many straight elastic links hung under gravity (with its order of convergence), and the
//! inverse problems round-tripped and differentiated by finite differences.

use dscr::Error;
use dscr::catenary::{ElasticCatenary, EndForces, Span};
use proptest::prelude::*;

fn forces(horizontal: f64, vertical: f64) -> EndForces {
    EndForces {
        horizontal,
        vertical,
    }
}

/// The chain brute force: `links` straight elastic links of unstrained length `L0 / links`,
/// the weight `w L0 / links` of each lumped at the nodes (half of the end links' at the ends,
/// which the end effector and the exit point carry), propagated from the end effector pulled
/// by `(H, V)`: link k carries `(H, V + w (k - 1/2) L0 / links)` and stretches by Hooke. Its
/// far end `(x, h)` (m), its stretched length (m) and its lowest node's height (m).
fn chain(w: f64, ea: f64, f: EndForces, l0: f64, links: usize) -> (f64, f64, f64, f64) {
    let delta = l0 / links as f64;
    let (mut x, mut h, mut length, mut lowest) = (0.0, 0.0, 0.0, 0.0f64);
    for k in 0..links {
        let tx = f.horizontal;
        let ty = f.vertical + w * (k as f64 + 0.5) * delta;
        let t = tx.hypot(ty);
        let stretched = delta * (1.0 + t / ea);
        x += stretched * tx / t;
        h += stretched * ty / t;
        length += stretched;
        lowest = lowest.min(h);
    }
    (x, h, length, lowest)
}

#[test]
fn the_chain_converges_to_the_catenary_at_second_order() {
    for (w, ea, f, l0) in [
        (0.147, 2e5, forces(10.0, 8.0), 5.0),
        (1.0, 1e4, forces(3.0, -2.0), 7.0),
        (0.3, f64::INFINITY, forces(1.0, -1.5), 10.0),
        (5.0, 1e6, forces(50.0, 30.0), 20.0),
    ] {
        let cable = ElasticCatenary::new(w, ea).unwrap();
        let profile = cable.profile(f, l0).unwrap();
        let span = profile.span();
        let error = |links| {
            let (x, h, length, _) = chain(w, ea, f, l0, links);
            (
                (x - span.horizontal).hypot(h - span.height),
                (length - profile.stretched_length()).abs(),
            )
        };
        let (coarse, coarse_length) = error(1000);
        let (fine, fine_length) = error(2000);
        assert!(
            fine <= 1e-6 * l0,
            "{fine} m off with 2000 links ({w}, {ea})"
        );
        let order = (coarse / fine).log2();
        assert!((order - 2.0).abs() < 0.05, "order {order} ({w}, {ea})");
        // The stretched length's error is the stretch's (T / EA smaller): near round-off.
        assert!(coarse_length <= 1e-9 * l0 && fine_length <= coarse_length);
        // The lowest point, where the cable dips below the end effector.
        if let Some(lowest) = profile.lowest_point() {
            let (_, _, _, chain_lowest) = chain(w, ea, f, l0, 20000);
            assert!((lowest.height - chain_lowest).abs() < 1e-6 * l0);
            assert!(lowest.height < 0.0 && profile.is_slack());
        }
    }
}

#[test]
fn no_weight_gives_the_elastic_straight_cable() {
    // Chord l, tension T: L0 = l / (1 + T / EA).
    let (x, h, ea, t) = (3.0, 4.0, 1e5, 250.0);
    let l = 5.0;
    let l0 = l / (1.0 + t / ea);
    for w in [0.0, 1e-14, 1e-10] {
        let cable = ElasticCatenary::new(w, ea).unwrap();
        let solved = cable
            .end_forces(
                Span {
                    horizontal: x,
                    height: h,
                },
                l0,
            )
            .unwrap();
        let tension = solved.profile.end_effector_tension();
        assert!((tension - t).abs() <= 1e-9 * t + w * l0, "w {w}: {tension}");
        assert!((solved.forces.horizontal / tension - x / l).abs() < 1e-9);
        assert!((solved.profile.stretched_length() - l).abs() < 1e-12 + w);
        // The forward model is continuous at w = 0 (no division by w anywhere).
        let at = |w: f64| {
            ElasticCatenary::new(w, ea)
                .unwrap()
                .profile(forces(150.0, 200.0), l0)
                .unwrap()
                .span()
        };
        let (zero, small) = (at(0.0), at(w));
        assert!((zero.horizontal - small.horizontal).abs() <= 1e-15 * l + l0 * w / 150.0);
        assert!((zero.height - small.height).abs() <= 1e-15 * l + l0 * w / 150.0);
    }
    let straight = ElasticCatenary::new(0.0, ea)
        .unwrap()
        .profile(forces(150.0, 200.0), l0)
        .unwrap();
    assert!((straight.span().horizontal - x).abs() < 1e-12);
    assert!((straight.span().height - h).abs() < 1e-12);
}

/// The inextensible catenary in its textbook form `y = a cosh((xi - xi0) / a)`, `a = H / w`,
/// with the slope `V / H` at the end effector (`xi = 0`): the exit point is where the arc
/// length, integrated by Simpson's rule, reaches `L0` (bisection).
fn cosh_catenary(w: f64, f: EndForces, l0: f64) -> (f64, f64) {
    let a = f.horizontal / w;
    let xi0 = -a * (f.vertical / f.horizontal).asinh();
    let y = |xi: f64| a * ((xi - xi0) / a).cosh();
    let arc = |end: f64| {
        let n = 4000;
        let step = end / n as f64;
        let ds = |xi: f64| (1.0 + ((xi - xi0) / a).sinh().powi(2)).sqrt();
        let mut sum = ds(0.0) + ds(end);
        for k in 1..n {
            sum += ds(k as f64 * step) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * step / 3.0
    };
    let (mut lo, mut hi) = (0.0, l0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if arc(mid) < l0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x = 0.5 * (lo + hi);
    (x, y(x) - y(0.0))
}

#[test]
fn infinite_stiffness_gives_the_inextensible_catenary() {
    for (w, f, l0) in [
        (0.147, forces(10.0, 8.0), 5.0),
        (1.0, forces(3.0, -2.0), 7.0),
        (2.0, forces(1.0, -6.0), 10.0),
    ] {
        let (x, h) = cosh_catenary(w, f, l0);
        let rigid = ElasticCatenary::new(w, f64::INFINITY).unwrap();
        let span = rigid.profile(f, l0).unwrap().span();
        assert!((span.horizontal - x).abs() < 1e-10 * l0, "{span:?} vs {x}");
        assert!((span.height - h).abs() < 1e-10 * l0, "{span:?} vs {h}");
        // A stiff cable approaches it at the rate 1 / EA.
        let stiff = ElasticCatenary::new(w, 1e12)
            .unwrap()
            .profile(f, l0)
            .unwrap();
        assert!((stiff.span().horizontal - x).abs() < 1e-9 * l0);
        assert_eq!(rigid.profile(f, l0).unwrap().stretched_length(), l0);
    }
}

#[test]
fn shallow_sag_has_the_parabolas_length() {
    // A level span (h = 0, V = -w L0 / 2 by symmetry), sag f: the parabola's length is
    // x (1 + 8/3 (f/x)^2 - 32/5 (f/x)^4 + ...), the catenary's agrees to O(x (f/x)^4), and its
    // sag is w x^2 / (8 H) to O(f (f/x)^2).
    let (w, l0) = (0.5, 10.0);
    let cable = ElasticCatenary::new(w, f64::INFINITY).unwrap();
    for h_force in [50.0, 500.0, 5000.0] {
        let profile = cable.profile(forces(h_force, -0.5 * w * l0), l0).unwrap();
        let span = profile.span();
        assert!(span.height.abs() < 1e-13 * l0);
        let lowest = profile.lowest_point().unwrap();
        assert!(
            (lowest.arc - 0.5 * l0).abs() < 1e-12
                && (lowest.horizontal - 0.5 * span.horizontal).abs() < 1e-12
        );
        let x = span.horizontal;
        let sag = -lowest.height;
        let n = sag / x;
        let parabola = x * (1.0 + 8.0 / 3.0 * n * n);
        assert!(
            (l0 - parabola).abs() <= 10.0 * x * n.powi(4),
            "{h_force}: n {n}"
        );
        assert!((sag - w * x * x / (8.0 * h_force)).abs() <= sag * n * n * 10.0);
    }
}

#[test]
fn the_tangent_and_tensions_follow_the_end_forces() {
    let cable = ElasticCatenary::new(0.8, 5e4).unwrap();
    let f = forces(12.0, -3.0);
    let profile = cable.profile(f, 6.0).unwrap();
    let va = -3.0 + 0.8 * 6.0;
    assert!((profile.exit_tension() - 12f64.hypot(va)).abs() < 1e-12);
    assert!((profile.end_effector_tension() - 12f64.hypot(3.0)).abs() < 1e-12);
    let [th, tv] = profile.exit_tangent();
    assert!((th.hypot(tv) - 1.0).abs() < 1e-15 && (tv / th - va / 12.0).abs() < 1e-14);
    // The tangent at the exit point is the chain's last link's direction.
    let (x1, h1, _, _) = chain(0.8, 5e4, f, 6.0, 100_000);
    let (x0, h0, _, _) = chain(0.8, 5e4, f, 6.0 * (1.0 - 1e-5), 99_999);
    let slope = (h1 - h0) / (x1 - x0);
    assert!((slope - va / 12.0).abs() < 1e-3);
}

#[test]
fn bad_values_are_errors_that_say_so() {
    let message = |e: Error| e.to_string();
    assert_eq!(
        message(ElasticCatenary::new(-1.0, 1e5).unwrap_err()),
        "weight = -1 must be a finite weight >= 0 N/m"
    );
    assert_eq!(
        message(ElasticCatenary::new(0.1, 0.0).unwrap_err()),
        "ea = 0 must be a stiffness > 0 N (inf for an inextensible cable)"
    );
    let rigid = ElasticCatenary::new(0.1, f64::INFINITY).unwrap();
    let span = Span {
        horizontal: 3.0,
        height: 4.0,
    };
    assert_eq!(
        message(rigid.end_forces(span, 4.5).unwrap_err()),
        "the cable cannot reach: its unstrained length 4.5 m is not longer than the chord 5 m, and an inextensible cable (ea = inf) does not stretch"
    );
    assert_eq!(
        message(
            ElasticCatenary::new(0.0, 1e5)
                .unwrap()
                .end_forces(span, 5.5)
                .unwrap_err()
        ),
        "a weightless cable of unstrained length 5.5 m is slack over the chord 5 m: no tension holds it straight"
    );
    let vertical = Span {
        horizontal: 0.0,
        height: 4.0,
    };
    assert!(matches!(
        rigid.end_forces(vertical, 5.0),
        Err(Error::VerticalCable { horizontal: 0.0 })
    ));
    assert!(matches!(
        rigid.hang_with_horizontal_force(vertical, 5.0),
        Err(Error::VerticalCable { .. })
    ));
    assert_eq!(
        message(rigid.profile(forces(0.0, 1.0), 5.0).unwrap_err()),
        "horizontal force = 0 must be a finite force > 0 N"
    );
}

fn cable_and_span() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    // weight (N/m), log10 EA (inf above 7.5), x, h (m)
    (0.0..2.0f64, 4.0..8.0f64, 0.2..30.0f64, -5.0..30.0f64)
}

proptest! {
    /// Forward then back: the forces that give a span are found again from it.
    #[test]
    fn end_forces_invert_the_profile(
        (w, log_ea, _, _) in cable_and_span(),
        h_force in 0.5..500.0f64,
        v_force in -200.0..500.0f64,
        l0 in 0.5..40.0f64,
    ) {
        let ea = if log_ea > 7.5 { f64::INFINITY } else { 10f64.powf(log_ea) };
        prop_assume!(w > 0.0 || ea.is_finite());
        let cable = ElasticCatenary::new(w, ea).unwrap();
        let profile = cable.profile(forces(h_force, v_force), l0).unwrap();
        let span = profile.span();
        prop_assume!(span.horizontal > 1e-3 * l0);
        let solved = cable.end_forces(span, l0).unwrap();
        let scale = profile.exit_tension() + profile.end_effector_tension();
        // Conditioning: a length error of round-off moves the forces by it times the
        // stiffness, which is large for stiff, taut cables.
        let k = profile.jacobian().forces().try_inverse().unwrap().norm();
        let tol = 1e-12 * scale + 1e-13 * k * (l0 + span.chord());
        prop_assert!((solved.forces.horizontal - h_force).abs() <= tol, "{solved:?} {tol}");
        prop_assert!((solved.forces.vertical - v_force).abs() <= tol, "{solved:?} {tol}");
    }

    /// The cable hung with a given H reaches its span, and its derivatives match differences.
    #[test]
    fn hanging_with_a_horizontal_force_reaches_the_span(
        (w, log_ea, x, h) in cable_and_span(),
        h_force in 0.5..500.0f64,
    ) {
        let ea = if log_ea > 7.5 { f64::INFINITY } else { 10f64.powf(log_ea) };
        prop_assume!(w * x / h_force < 20.0);
        let cable = ElasticCatenary::new(w, ea).unwrap();
        let span = Span { horizontal: x, height: h };
        let hung = cable.hang_with_horizontal_force(span, h_force).unwrap();
        let reached = hung.profile.span();
        let scale = x + h.abs() + hung.profile.unstrained_length();
        prop_assert!((reached.horizontal - x).abs() <= 1e-13 * scale);
        prop_assert!((reached.height - h).abs() <= 1e-13 * scale);
        let step = 1e-6 * h_force;
        let at = |hf: f64| cable.hang_with_horizontal_force(span, hf).unwrap().profile;
        let (up, down) = (at(h_force + step), at(h_force - step));
        let dv = (up.forces().vertical - down.forces().vertical) / (2.0 * step);
        let dl = (up.unstrained_length() - down.unstrained_length()) / (2.0 * step);
        prop_assert!((dv - hung.d_vertical).abs() <= 1e-5 * (dv.abs() + 1e-3), "{dv} {}", hung.d_vertical);
        prop_assert!((dl - hung.d_unstrained_length).abs() <= 1e-5 * dl.abs() + 1e-12 * scale / step, "{dl} {}", hung.d_unstrained_length);
    }
}

#[test]
fn a_nearly_vertical_cable_is_solved_or_an_error_never_nan() {
    for (w, ea) in [(0.15, 2e5), (0.15, f64::INFINITY), (0.0, 2e5)] {
        let cable = ElasticCatenary::new(w, ea).unwrap();
        for x in [1e-3, 1e-6, 1e-8, 3e-9, 1e-12, 0.0] {
            let span = Span {
                horizontal: x,
                height: 4.0,
            };
            for l0 in [3.999, 4.0005, 4.1] {
                match cable.end_forces(span, l0) {
                    Ok(solved) => {
                        let back = solved.profile.span();
                        assert!(
                            solved.forces.horizontal > 0.0 && solved.forces.vertical.is_finite()
                        );
                        assert!(
                            (back.horizontal - x).abs() <= 1e-12
                                && (back.height - 4.0).abs() <= 1e-12,
                            "{x} {l0}: {back:?}"
                        );
                    }
                    Err(Error::VerticalCable { .. }) => assert!(x <= 4e-9, "{x}"),
                    Err(Error::CableCannotReach { .. }) => assert!(!ea.is_finite() && l0 <= 4.0),
                    Err(Error::SlackCable { .. }) => assert!(w == 0.0 && l0 >= 4.0),
                    Err(e) => panic!("{x} {l0} {w} {ea}: {e}"),
                }
                if let Ok(hung) = cable.hang_with_horizontal_force(span, 1.0) {
                    assert!(hung.profile.unstrained_length().is_finite());
                    assert!(hung.d_vertical.is_finite());
                }
            }
        }
    }
}
