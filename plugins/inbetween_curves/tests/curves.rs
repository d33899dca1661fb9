//! Integration tests: closed forms, pass-through, continuity, finite differences, totality (proptest).

use bevy_math::Vec2;
use inbetween_curves::arclen::{arclen_range, arclen_reference};
use inbetween_curves::bezier::split_points;
use inbetween_curves::prelude::*;
use inbetween_curves::spline::cardinal_segments;
use inbetween_curves::value::{catmull_rom_scalar, hermite_scalar};
use proptest::prelude::*;

/// Small deterministic generator (splitmix64) for seeded inputs.
struct Rng(u64);
impl Rng {
    fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
    fn point(&mut self) -> Vec2 {
        Vec2::new(self.next_f32(), self.next_f32())
    }
    fn cubic(&mut self) -> CubicBez {
        CubicBez::new(self.point(), self.point(), self.point(), self.point())
    }
}

fn close(a: Vec2, b: Vec2, eps: f32) -> bool {
    (a - b).length() <= eps
}

// ---- closed forms ----

#[test]
fn straight_line_length_and_inverse() {
    let line = LineBez::new(Vec2::new(1.0, 2.0), Vec2::new(4.0, 6.0)).to_cubic();
    assert!((line.arclen(1e-9) - 5.0).abs() < 1e-6);
    for i in 0..=10 {
        let s = i as f64 * 0.5;
        let t = line.inv_arclen(s, 1e-9);
        assert!((t - i as f32 / 10.0).abs() < 1e-6, "s={s} t={t}");
    }
}

#[test]
fn parabola_length_closed_form() {
    // y = x^2 on [0, 1] as a quadratic Bezier: x(t) = t. Length = (2 sqrt 5 + asinh 2) / 4.
    let q = QuadBez::new(Vec2::ZERO, Vec2::new(0.5, 0.0), Vec2::new(1.0, 1.0));
    let exact = (2.0 * 5f64.sqrt() + 2f64.asinh()) / 4.0;
    let c = q.to_cubic();
    assert!((c.arclen(1e-9) - exact).abs() < 1e-6 * exact);
    assert!((arclen_reference(&c, 64) - exact).abs() < 1e-7);
    // Half-way in x: integral_0^0.5 sqrt(1 + 4x^2) dx = (sqrt 2 + asinh 1) / 4, as a range query.
    let half = (2f64.sqrt() + 1f64.asinh()) / 4.0;
    assert!((arclen_range(&c, 0.0, 0.5, 1e-9) - half).abs() < 1e-6);
}

#[test]
fn quarter_circle_approximation() {
    let k = 0.552_284_8_f32;
    let c = CubicBez::new(Vec2::X, Vec2::new(1.0, k), Vec2::new(k, 1.0), Vec2::Y);
    let len = c.arclen(1e-9);
    println!("quarter circle length {len}");
    assert!(
        (len - std::f64::consts::FRAC_PI_2).abs() < 3e-4,
        "len {len}"
    ); // the approximation is 1.4e-4 long
    for i in 0..=16 {
        let r = c.eval(i as f32 / 16.0).length();
        assert!((r - 1.0).abs() < 3e-4, "radius {r}");
    }
}

#[test]
fn arclen_accuracy_on_random_cubics() {
    let mut rng = Rng(7);
    let mut worst = 0.0f64;
    for _ in 0..300 {
        let c = rng.cubic();
        let reference = arclen_reference(&c, 2048);
        let got = c.arclen(1e-6);
        worst = worst.max((got - reference).abs() / reference.max(1e-300));
    }
    assert!(worst < 1e-6, "worst relative error {worst}");
}

#[test]
fn arclen_accuracy_near_cusps() {
    // A family approaching (and at e = 0 reaching) a cusp, B' = 0 at t = 1/2, and a collinear curve that
    // reverses (an exact kink of |B'|): the a priori rule choice must stay within the accuracy.
    let mut curves: Vec<CubicBez> = (0..40)
        .map(|i| {
            let e = if i == 0 {
                0.0
            } else {
                10f32.powf(-(i as f32) / 5.0)
            };
            CubicBez::new(
                Vec2::ZERO,
                Vec2::new(1.0, 1.0 + e),
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 0.3 * e),
            )
        })
        .collect();
    curves.push(CubicBez::new(
        Vec2::ZERO,
        Vec2::new(2.0, 0.0),
        Vec2::new(-1.0, 0.0),
        Vec2::new(1.0, 0.0),
    ));
    for c in &curves {
        let reference = arclen_reference(c, 8192);
        for acc in [1e-4, 1e-6, 1e-9] {
            let got = c.arclen(acc);
            let err = (got - reference).abs() / reference;
            assert!(
                err <= acc.max(1e-10),
                "{c:?} at {acc}: relative error {err}"
            );
        }
        let len = c.arclen(1e-10);
        for i in 0..=16 {
            let s = len * i as f64 / 16.0;
            let t = c.inv_arclen(s, 1e-6);
            let back = arclen_range(c, 0.0, t as f64, 1e-10);
            assert!((back - s).abs() <= 1e-6 * len, "{c:?}: s {s} back {back}");
        }
    }
}

#[test]
fn inverse_arclen_error_distribution_against_reference() {
    // The benchmark's measure on 4,000 random cubics and fractions: error |L(0, t) - s| / L against the
    // high-order reference (8-point rule on 1,024 pieces). At 1e-6: p99 below 5e-7 (measured 1.5e-7) and
    // max below 1e-6 (measured 3.3e-7), so a weaker rule choice or Taylor bound fails here.
    let mut rng = Rng(42);
    let mut errs: Vec<f64> = (0..4000)
        .map(|_| {
            let c = rng.cubic();
            let f = rng.next_f32() as f64;
            let len = arclen_reference(&c, 1024);
            let s = f * len;
            let t = c.inv_arclen(s, 1e-6);
            (arclen_range(&c, 0.0, t as f64, 1e-12) - s).abs() / len
        })
        .collect();
    errs.sort_by(f64::total_cmp);
    let (p99, max) = (errs[errs.len() * 99 / 100], errs[errs.len() - 1]);
    println!("inverse error / length: p99 {p99:.2e} max {max:.2e}");
    assert!(p99 <= 5e-7, "p99 {p99}");
    assert!(max <= 1e-6, "max {max}");
}

#[test]
fn inverse_arclen_accuracy_and_monotone() {
    let mut rng = Rng(11);
    for _ in 0..100 {
        let c = rng.cubic();
        let len = c.arclen(1e-10);
        let mut prev = 0.0f32;
        for i in 0..=20 {
            let s = len * i as f64 / 20.0;
            let t = c.inv_arclen(s, 1e-6);
            let back = arclen_range(&c, 0.0, t as f64, 1e-10);
            assert!(
                (back - s).abs() <= 2e-6 * len,
                "s {s} back {back} len {len}"
            );
            assert!(t >= prev - 1e-6);
            prev = t;
        }
    }
}

#[test]
fn inverse_arclen_accuracies_ends_and_degenerate_curves() {
    // Other accuracies (the answer is an f32, so below about 1e-7 of the length its rounding dominates).
    let mut rng = Rng(23);
    for _ in 0..200 {
        let c = rng.cubic();
        let len = c.arclen(1e-12);
        for acc in [1e-2, 1e-4, 1e-9] {
            for i in 0..=8 {
                let s = len * i as f64 / 8.0;
                let t = c.inv_arclen(s, acc);
                let back = arclen_range(&c, 0.0, t as f64, 1e-12);
                assert!(
                    (back - s).abs() <= acc.max(2e-7) * len,
                    "{c:?} acc {acc}: s {s} back {back} len {len}"
                );
            }
        }
        // At, beyond and before the ends.
        assert_eq!(c.inv_arclen(len * (1.0 + 1e-3), 1e-6), 1.0);
        assert_eq!(c.inv_arclen(f64::INFINITY, 1e-6), 1.0);
        assert_eq!(c.inv_arclen(1e300, 1e-6), 1.0);
        assert_eq!(c.inv_arclen(-1.0, 1e-6), 0.0);
        assert_eq!(c.inv_arclen(f64::NAN, 1e-6), 0.0);
        assert!(c.inv_arclen(len, 1e-6) >= 1.0 - 1e-3);
    }
    // Scale invariance down to tiny and up to huge finite coordinates (the profile, whose non-finite sum
    // flags non-finite points, cannot overflow for finite f32 ones). At unit scale the quadratures take f32
    // square roots, at the others (length outside 2^-30 to 2^30) f64 ones: both meet the accuracy.
    for _ in 0..20 {
        let c = rng.cubic();
        let len = c.arclen(1e-12);
        for scale in [1e-30f32, 1e-15, 1e15, 1e30, 3e37] {
            let big = CubicBez::new(c.p0 * scale, c.p1 * scale, c.p2 * scale, c.p3 * scale);
            let big_len = big.arclen(1e-12);
            for f in [0.1, 0.5, 0.9] {
                let (t, u) = (
                    c.inv_arclen(f * len, 1e-6),
                    big.inv_arclen(f * big_len, 1e-6),
                );
                assert!((t - u).abs() <= 1e-5, "{c:?} x {scale}: {t} vs {u}");
                let back = arclen_range(&c, 0.0, t as f64, 1e-12);
                assert!(
                    (back - f * len).abs() <= 1e-6 * len,
                    "{c:?}: {back} vs {}",
                    f * len
                );
                let back = arclen_range(&big, 0.0, u as f64, 1e-12);
                assert!(
                    (back - f * big_len).abs() <= 1e-6 * big_len,
                    "{c:?} x {scale}: {back} vs {}",
                    f * big_len
                );
            }
        }
    }
    // A point: 0 for s <= 0, 1 otherwise.
    let p = Vec2::new(0.3, 0.7);
    let point = CubicBez::new(p, p, p, p);
    assert_eq!(point.inv_arclen(0.0, 1e-6), 0.0);
    assert_eq!(point.inv_arclen(1e-3, 1e-6), 1.0);
    // Coincident handles (zero speed at both ends), a line traversed back and forth (two exact cusps), a
    // line with its handles on the ends, and a tiny curve.
    let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.5));
    for c in [
        CubicBez::new(a, a, b, b),
        CubicBez::new(
            a,
            Vec2::new(2.0, 0.0),
            Vec2::new(-1.0, 0.0),
            Vec2::new(1.0, 0.0),
        ),
        CubicBez::new(a, a, a, b),
        CubicBez::new(
            a,
            Vec2::new(1e-6, 0.0),
            Vec2::new(0.0, 1e-6),
            Vec2::new(1e-6, 1e-6),
        ),
    ] {
        let len = c.arclen(1e-12);
        let mut prev = 0.0f32;
        for i in 0..=32 {
            let s = len * i as f64 / 32.0;
            let t = c.inv_arclen(s, 1e-6);
            let back = arclen_range(&c, 0.0, t as f64, 1e-12);
            assert!(
                (back - s).abs() <= 1e-6 * len,
                "{c:?}: s {s} back {back} len {len}"
            );
            assert!(t >= prev - 1e-6, "{c:?}: t {t} after {prev}");
            prev = t;
        }
    }
}

// ---- Bezier basics ----

#[test]
fn bernstein_matches_de_casteljau_and_general_degree() {
    let mut rng = Rng(3);
    for _ in 0..50 {
        let c = rng.cubic();
        for i in 0..=10 {
            let t = i as f32 / 10.0;
            let a = c.eval(t);
            assert!(close(a, c.eval_de_casteljau(t), 1e-5));
            assert!(close(
                a,
                de_casteljau(&c.points(), t).unwrap_or(Vec2::NAN),
                1e-5
            ));
            assert!(close(a, c.to_poly().eval(t), 1e-5));
        }
    }
    assert_eq!(de_casteljau(&[], 0.5), None);
    let many: Vec<Vec2> = (0..20).map(|i| Vec2::new(i as f32, 0.0)).collect();
    assert!(close(
        de_casteljau(&many, 0.5).unwrap_or(Vec2::NAN),
        Vec2::new(9.5, 0.0),
        1e-4
    ));
    let (l, r) = split_points(&many, 0.5);
    assert_eq!(l.len(), 20);
    assert!(close(*l.last().unwrap_or(&Vec2::NAN), r[0], 1e-5));
}

#[test]
fn cubic_poly_eval_accuracy_and_clamp() {
    // The power form (even/odd Estrin split in f32) against the Bernstein form in f64, and its clamp: t outside
    // [0, 1] is clamped, NaN counts as 0.
    let mut rng = Rng(11);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let c = rng.cubic();
        let p = c.to_poly();
        for i in 0..=64 {
            let t = i as f64 / 64.0;
            let u = 1.0 - t;
            let [p0, p1, p2, p3] = c.points().map(|v| (v.x as f64, v.y as f64));
            let bx = u * u * u * p0.0
                + 3.0 * u * u * t * p1.0
                + 3.0 * u * t * t * p2.0
                + t * t * t * p3.0;
            let by = u * u * u * p0.1
                + 3.0 * u * u * t * p1.1
                + 3.0 * u * t * t * p2.1
                + t * t * t * p3.1;
            let e = p.eval(t as f32);
            worst = worst.max((e.x as f64 - bx).abs().max((e.y as f64 - by).abs()));
        }
        assert_eq!(p.eval(f32::NAN), p.eval(0.0));
        assert_eq!(p.eval(-3.0), p.eval(0.0));
        assert_eq!(p.eval(f32::NEG_INFINITY), p.eval(0.0));
        assert_eq!(p.eval(7.0), p.eval(1.0));
        assert_eq!(p.eval(f32::INFINITY), p.eval(1.0));
        assert!(close(p.eval(0.0), c.p0, 1e-6));
        assert!(close(p.eval(1.0), c.p3, 1e-5));
    }
    // Control points in the unit square: f32 rounding of a few ulps of 1.
    assert!(worst < 2e-6, "worst {worst:e}");
}

#[test]
fn derivatives_match_finite_differences() {
    let mut rng = Rng(5);
    let h = 1e-3f32;
    for _ in 0..50 {
        let c = rng.cubic();
        let q = QuadBez::new(rng.point(), rng.point(), rng.point());
        let he = Hermite::new(rng.point(), rng.point(), rng.point(), rng.point());
        for i in 1..10 {
            let t = i as f32 / 10.0;
            let fd = (c.eval(t + h) - c.eval(t - h)) / (2.0 * h);
            assert!(close(fd, c.deriv_at(t), 1e-2), "cubic");
            assert!(close(c.deriv().eval(t), c.deriv_at(t), 1e-4));
            assert!(close(c.to_poly().deriv_at(t), c.deriv_at(t), 1e-4));
            let fd2 = (c.deriv_at(t + h) - c.deriv_at(t - h)) / (2.0 * h);
            assert!(close(fd2, c.deriv2_at(t), 2e-2), "cubic second");
            let fq = (q.eval(t + h) - q.eval(t - h)) / (2.0 * h);
            assert!(close(fq, q.deriv_at(t), 1e-2), "quad");
            let fh = (he.eval(t + h) - he.eval(t - h)) / (2.0 * h);
            assert!(close(fh, he.deriv_at(t), 1e-2), "hermite");
            assert!(close(he.eval(t), he.to_bezier().eval(t), 1e-5));
        }
    }
}

#[test]
fn split_subsegment_bounds_nearest() {
    let mut rng = Rng(9);
    for _ in 0..50 {
        let c = rng.cubic();
        let (l, r) = c.split(0.3);
        assert!(close(l.eval(0.5), c.eval(0.15), 1e-5));
        assert!(close(r.eval(0.5), c.eval(0.65), 1e-5));
        let sub = c.subsegment(0.2, 0.6);
        assert!(close(sub.eval(0.5), c.eval(0.4), 1e-5));
        let b = c.bounds();
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for i in 0..=1000 {
            let p = c.eval(i as f32 / 1000.0);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        assert!(
            close(b.min, lo, 1e-4) && close(b.max, hi, 1e-4),
            "bounds {b:?} vs {lo} {hi}"
        );
        // Nearest: a point on the curve, and an arbitrary point against brute force.
        let on = c.eval(0.37);
        assert!(c.nearest(on).distance_sq < 1e-9);
        let p = rng.point() * 2.0 - Vec2::splat(0.5);
        let brute = (0..=4000)
            .map(|i| c.eval(i as f32 / 4000.0).distance_squared(p))
            .fold(f32::INFINITY, f32::min);
        let got = c.nearest(p).distance_sq;
        assert!(got <= brute + 1e-6, "nearest {got} brute {brute}");
    }
}

// ---- timing ----

#[test]
fn timings_closed_forms() {
    let all = [
        Timing::Step,
        Timing::Linear,
        Timing::SineBlend,
        Timing::Cubic,
        Timing::Ease(EaseFunction::QuadraticInOut),
        Timing::Ease(EaseFunction::ElasticOut),
        Timing::CubicBezier(CubicBezierTiming::EASE),
    ];
    for tm in all {
        assert_eq!(tm.apply(0.0), 0.0, "{tm:?}");
        assert_eq!(tm.apply(1.0), 1.0, "{tm:?}");
        assert!(tm.apply(f32::NAN).is_finite());
    }
    assert_eq!(Timing::Step.apply(0.999), 0.0);
    assert!((Timing::SineBlend.apply(0.5) - 0.5).abs() < 1e-6);
    assert!((Timing::SineBlend.apply(1.0 / 3.0) - 0.25).abs() < 1e-6); // sin^2(pi/6)
    assert!((Timing::Cubic.apply(0.25) - (3.0 / 16.0 - 2.0 / 64.0)).abs() < 1e-6);
    // CSS `ease` at x = 0.5 (reference value from the W3C definition, solved to 1e-12).
    assert!((Timing::CubicBezier(CubicBezierTiming::EASE).apply(0.5) - 0.802_403_4).abs() < 1e-5);
    // Linear handles give the identity.
    let lin = CubicBezierTiming::new(1.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0);
    for i in 0..=20 {
        let x = i as f32 / 20.0;
        assert!((lin.apply(x) - x).abs() < 1e-6);
    }
    // Monotone for y handles in [0, 1], even with extreme x handles.
    let steep = CubicBezierTiming::new(1.0, 0.0, 0.0, 1.0);
    let mut prev = 0.0;
    for i in 0..=1000 {
        let y = steep.apply(i as f32 / 1000.0);
        assert!(y >= prev - 1e-6);
        prev = y;
    }
}

#[test]
fn timing_serializes() {
    let tm = Timing::CubicBezier(CubicBezierTiming::EASE_OUT);
    let text = ron::to_string(&tm).unwrap_or_default();
    let back: Timing = ron::from_str(&text).unwrap_or(Timing::Step);
    assert_eq!(back, tm);
    let kind = PathKind::CatmullRom(CatmullRomParam::Centripetal);
    let back: PathKind =
        ron::from_str(&ron::to_string(&kind).unwrap_or_default()).unwrap_or_default();
    assert_eq!(back, kind);
}

// ---- paths ----

fn keys() -> Vec<Vec2> {
    vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 2.0),
        Vec2::new(1.1, 2.0),
        Vec2::new(3.0, -1.0),
        Vec2::new(4.0, 0.0),
    ]
}

#[test]
fn paths_pass_through_keys() {
    let pts = keys();
    let kinds = [
        PathKind::Linear,
        PathKind::Bezier,
        PathKind::Hermite,
        PathKind::Cardinal { tension: 0.5 },
        PathKind::CatmullRom(CatmullRomParam::Uniform),
        PathKind::CatmullRom(CatmullRomParam::Centripetal),
        PathKind::CatmullRom(CatmullRomParam::Chordal),
    ];
    for kind in kinds {
        let path = Path2::from_points(kind, &pts).expect("finite keys");
        assert_eq!(path.segment_count(), pts.len() - 1);
        for (i, &p) in pts.iter().enumerate() {
            let at = if i < path.segment_count() {
                path.eval(i, 0.0)
            } else {
                path.eval(i - 1, 1.0)
            };
            assert!(close(at, p, 1e-5), "{kind:?} key {i}");
            assert!(close(path.eval_global(i as f32), p, 1e-5));
        }
    }
    assert_eq!(
        Path2::from_points(PathKind::Linear, &[]),
        Err(CurveError::NoKeys)
    );
    assert_eq!(
        Path2::from_points(PathKind::Linear, &[Vec2::ZERO, Vec2::NAN]),
        Err(CurveError::NonFinite { index: 1 })
    );
    let single = Path2::from_points(
        PathKind::CatmullRom(CatmullRomParam::Centripetal),
        &[Vec2::ONE],
    )
    .expect("one key");
    assert_eq!(single.eval(0, 0.5), Vec2::ONE);
}

#[test]
fn uniform_splines_are_c1_and_centripetal_g1() {
    let pts = keys();
    for segs in [cardinal_segments(&pts, 0.3), cardinal_segments(&pts, 0.0)] {
        for w in segs.windows(2) {
            assert!(close(w[0].deriv_at(1.0), w[1].deriv_at(0.0), 1e-5));
        }
    }
    let cen =
        Path2::from_points(PathKind::CatmullRom(CatmullRomParam::Centripetal), &pts).expect("keys");
    for w in cen.segments().windows(2) {
        let (a, b) = (
            w[0].deriv_at(1.0).normalize_or_zero(),
            w[1].deriv_at(0.0).normalize_or_zero(),
        );
        assert!(close(a, b, 1e-5));
    }
    // Coincident keys: no NaN anywhere.
    let dup = [Vec2::ZERO, Vec2::ZERO, Vec2::ONE, Vec2::ONE, Vec2::ONE];
    let p =
        Path2::from_points(PathKind::CatmullRom(CatmullRomParam::Centripetal), &dup).expect("keys");
    for s in p.segments() {
        assert!(s.is_finite());
    }
}

#[test]
fn mirrored_joins_are_c1_numerically() {
    let knot = |x: f32, y: f32, hx: f32, hy: f32, continuity| BezierKnot {
        position: Vec2::new(x, y),
        handle_in: Vec2::new(3.0, 3.0), // overwritten by continuity
        handle_out: Vec2::new(hx, hy),
        continuity,
    };
    let mut path = BezierPath::new(vec![
        knot(0.0, 0.0, 1.0, 0.0, Continuity::Mirrored),
        knot(2.0, 1.0, 0.5, 0.7, Continuity::Mirrored),
        knot(4.0, 0.0, 0.2, -0.4, Continuity::Aligned),
        knot(5.0, 1.0, 0.0, 1.0, Continuity::Corner),
    ])
    .expect("finite");
    // Move a handle; the mirrored knot keeps C1, the aligned keeps G1.
    path.set_handle_in(1, Vec2::new(-0.9, 0.1))
        .expect("in range");
    path.set_handle_out(2, Vec2::new(1.0, 1.0))
        .expect("in range");
    assert_eq!(
        path.set_handle_out(9, Vec2::ONE),
        Err(CurveError::IndexOutOfRange { index: 9, len: 4 })
    );
    let p = path.to_path().expect("knots");
    let h = 1e-3;
    // Numerical one-sided derivatives at the join of segments 0 and 1.
    let left = (p.eval(0, 1.0) - p.eval(0, 1.0 - h)) / h;
    let right = (p.eval(1, h) - p.eval(1, 0.0)) / h;
    assert!(close(left, right, 2e-2), "{left} vs {right}");
    assert!(close(p.deriv(0, 1.0), p.deriv(1, 0.0), 1e-5));
    let (a, b) = (p.deriv(1, 1.0).normalize(), p.deriv(2, 0.0).normalize());
    assert!(close(a, b, 1e-5), "aligned join is G1");
    assert!((p.deriv(1, 1.0).length() - p.deriv(2, 0.0).length()).abs() > 1e-3);
}

#[test]
fn constant_speed_is_even() {
    let pts = keys();
    let path =
        Path2::from_points(PathKind::CatmullRom(CatmullRomParam::Uniform), &pts).expect("keys");
    let reference: f64 = path
        .segments()
        .iter()
        .map(|s| arclen_reference(s, 1024))
        .sum();
    let even = ConstantSpeed::new(path.clone(), 1e-6);
    assert!((even.length() - reference).abs() < 1e-6 * reference);
    // Each sample's true arc length equals the requested one.
    let table = even.table();
    for i in 0..=200 {
        let s = even.length() * i as f64 / 200.0;
        let pp = table.param_at(s);
        let back = table.segment_start(pp.segment)
            + arclen_range(path.segment(pp.segment), 0.0, pp.t as f64, 1e-10);
        assert!((back - s).abs() < 2e-6 * reference, "s {s} back {back}");
        assert!(close(even.sample(s), path.eval(pp.segment, pp.t), 1e-5));
    }
    assert_eq!(even.sample(f64::NAN), pts[0]);
    assert!(close(even.sample(1e9), pts[4], 1e-5));
}

// ---- speed ----

#[test]
fn speed_profile_closed_forms() {
    let p = SpeedProfile::new(vec![
        SpeedKey {
            time: 0.0,
            speed: 0.0,
        },
        SpeedKey {
            time: 2.0,
            speed: 2.0,
        },
        SpeedKey {
            time: 3.0,
            speed: 2.0,
        },
    ])
    .expect("valid");
    assert!((p.distance_at(1.0) - 0.5).abs() < 1e-9); // v = t, s = t^2 / 2
    assert!((p.distance_at(2.0) - 2.0).abs() < 1e-9);
    assert!((p.distance_at(3.0) - 4.0).abs() < 1e-9);
    assert!((p.distance_at(4.0) - 6.0).abs() < 1e-9); // last speed held
    assert_eq!(p.distance_at(-1.0), 0.0);
    assert_eq!(p.distance_at(f32::NAN), 0.0);
    assert!((p.speed_at(1.0) - 1.0).abs() < 1e-6);
    assert_eq!(p.total_distance(), 4.0);
    assert_eq!(
        SpeedProfile::new(vec![
            SpeedKey {
                time: 1.0,
                speed: 1.0
            },
            SpeedKey {
                time: 0.0,
                speed: 1.0
            }
        ]),
        Err(CurveError::NotSorted { index: 1 })
    );

    let times =
        key_times_from_speeds(&[0.0, 2.0, 2.0, 5.0], &[1.0, 1.0, 3.0, 3.0], 10.0).expect("valid");
    assert_eq!(times, vec![10.0, 12.0, 12.0, 13.0]);
    assert_eq!(
        key_times_from_speeds(&[0.0, 1.0], &[0.0, 0.0], 0.0),
        Err(CurveError::ZeroSpeedInterval { index: 0 })
    );
    let mean = mean_speeds(&[0.0, 2.0, 2.0], &[0.0, 4.0, 4.0]).expect("valid");
    assert_eq!(mean, vec![2.0, 0.0]);

    let line =
        Path2::from_points(PathKind::Linear, &[Vec2::ZERO, Vec2::new(3.0, 4.0)]).expect("keys");
    assert!((key_time_speed(&line, &[0.0, 2.0], 1.0).expect("valid") - 2.5).abs() < 1e-6);
    // Profile along a constant-speed path.
    let even = ConstantSpeed::new(line, 1e-6);
    assert!(close(p.position(&even, 2.0), Vec2::new(1.2, 1.6), 1e-5));
}

// ---- values ----

#[test]
fn values_and_oklab() {
    let white = Oklab::from_srgba(Srgba::new(1.0, 1.0, 1.0, 1.0));
    assert!((white.l - 1.0).abs() < 1e-4 && white.a.abs() < 1e-4 && white.b.abs() < 1e-4);
    let red = Srgba::new(1.0, 0.0, 0.0, 1.0);
    let lab = Oklab::from_srgba(red);
    // Ottosson's published value for sRGB red: L 0.627955, a 0.224863, b 0.125846.
    assert!(
        (lab.l - 0.627_955).abs() < 1e-4
            && (lab.a - 0.224_863).abs() < 1e-4
            && (lab.b - 0.125_846).abs() < 1e-4
    );
    let back = lab.to_srgba();
    assert!((back.r - 1.0).abs() < 1e-4 && back.g.abs() < 1e-4 && back.b.abs() < 1e-4);
    let blue = Srgba::new(0.0, 0.0, 1.0, 0.0);
    let mid = interpolate(&Timing::Linear, red, blue, 0.5);
    assert!((mid.a - 0.5).abs() < 1e-6);
    assert_eq!(
        interpolate(&Timing::Linear, red, blue, 0.0),
        Srgba {
            r: back.r,
            g: back.g,
            b: back.b,
            a: 1.0
        }
    );
    assert!((interpolate(&Timing::Cubic, 0.0f32, 10.0, 0.5) - 5.0).abs() < 1e-6);
    // Angles are not wrapped: 0 -> 2 pi goes all the way round.
    let tau = std::f32::consts::TAU;
    assert!((interpolate(&Timing::Linear, 0.0f32, tau, 0.5) - tau / 2.0).abs() < 1e-6);
    assert_eq!(catmull_rom_scalar(0.0, 1.0, 2.0, 3.0, 0.5), 1.5);
    assert_eq!(hermite_scalar(0.0, 0.0, 1.0, 0.0, 0.5), 0.5);
    let nan = Oklab::from_srgba(Srgba::new(f32::NAN, f32::INFINITY, 0.5, f32::NAN)).to_srgba();
    assert!(nan.r.is_finite() && nan.g.is_finite() && nan.b.is_finite() && nan.a.is_finite());
}

// ---- totality ----

fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -10.0f32..10.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(0.0f32),
        1 => prop::num::f32::ANY,
    ]
}

fn finite_point() -> impl Strategy<Value = Vec2> {
    (-100.0f32..100.0, -100.0f32..100.0).prop_map(|(x, y)| Vec2::new(x, y))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn evaluation_is_total(ps in prop::collection::vec((any_f32(), any_f32()), 4), t in any_f32(), acc in any_f32()) {
        let pts: Vec<Vec2> = ps.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let c = CubicBez::new(pts[0], pts[1], pts[2], pts[3]);
        let _ = c.eval(t);
        let _ = c.arclen(acc as f64);
        let u = c.inv_arclen(t as f64, acc as f64);
        prop_assert!((0.0..=1.0).contains(&u));
        // Non-finite control points give 0 (detected from the rough profile, not the coordinates).
        if !c.is_finite() {
            prop_assert_eq!(u, 0.0);
        }
        let _ = c.bounds();
        let _ = c.nearest(pts[0]);
        let _ = c.split(t);
        let tm = Timing::CubicBezier(CubicBezierTiming::new(ps[0].0, ps[0].1, ps[1].0, ps[1].1));
        prop_assert!(tm.apply(t).is_finite());
        prop_assert!(Timing::SineBlend.apply(t).is_finite());
        for kind in [PathKind::Linear, PathKind::Cardinal { tension: acc }, PathKind::CatmullRom(CatmullRomParam::Centripetal)] {
            if let Ok(path) = Path2::from_points(kind, &pts) {
                prop_assert!(path.eval_global(t).is_finite());
            }
        }
    }

    #[test]
    fn cubic_poly_clamps_like_scalar(pts in prop::collection::vec(finite_point(), 4), t in any_f32()) {
        // The lane-wise clamp of CubicPoly::eval gives the documented scalar clamp (NaN counts as 0).
        let p = CubicBez::new(pts[0], pts[1], pts[2], pts[3]).to_poly();
        let tc = if t > 0.0 { t.min(1.0) } else { 0.0 };
        prop_assert_eq!(p.eval(t), p.eval(tc));
        prop_assert!(p.eval(t).is_finite());
    }

    #[test]
    fn finite_input_gives_finite_output(pts in prop::collection::vec(finite_point(), 1..12), t in any_f32(), s in any_f32()) {
        for kind in [
            PathKind::Linear,
            PathKind::Bezier,
            PathKind::Cardinal { tension: 0.5 },
            PathKind::CatmullRom(CatmullRomParam::Uniform),
            PathKind::CatmullRom(CatmullRomParam::Centripetal),
        ] {
            let path = Path2::from_points(kind, &pts).map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert!(path.eval_global(t).is_finite());
            let c = path.segment(0);
            prop_assert!(c.eval(t).is_finite());
            prop_assert!(c.arclen(1e-6).is_finite());
            let u = c.inv_arclen(s as f64, 1e-6);
            prop_assert!((0.0..=1.0).contains(&u));
            let even = ConstantSpeed::new(path.clone(), 1e-6);
            prop_assert!(even.sample(s as f64).is_finite());
            prop_assert!(even.length().is_finite());
        }
    }

    #[test]
    fn inverse_arclen_is_monotone(pts in prop::collection::vec(finite_point(), 2..8)) {
        let path = Path2::from_points(PathKind::CatmullRom(CatmullRomParam::Uniform), &pts)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let even = ConstantSpeed::new(path.clone(), 1e-6);
        let len = even.length();
        let mut prev = (0usize, 0.0f32);
        for i in 0..=64 {
            let p = even.param_at(len * i as f64 / 64.0);
            prop_assert!((p.segment, p.t) >= (prev.0, prev.1 - 1e-7) || p.segment > prev.0, "{p:?} after {prev:?}");
            prev = (p.segment, p.t);
        }
        let c = path.segment(0);
        let l0 = c.arclen(1e-9);
        let mut prev = 0.0f32;
        for i in 0..=32 {
            let t = c.inv_arclen(l0 * i as f64 / 32.0, 1e-6);
            prop_assert!(t >= prev - 1e-5, "t {t} after {prev}");
            prev = t;
        }
    }
}

/// Huge `Steps` counts overflow inside bevy_math (debug builds); they are refused before any sampling.
#[test]
fn steps_counts_out_of_range_are_refused_without_sampling() {
    use bevy_math::curve::JumpAt;
    let huge = [
        0usize,
        inbetween_curves::timing::MAX_EASE_STEPS + 1,
        u32::MAX as usize,
        isize::MAX as usize,
        isize::MAX as usize + 1,
        usize::MAX - 1,
        usize::MAX,
    ];
    for n in huge {
        for jump in [JumpAt::Start, JumpAt::End, JumpAt::None, JumpAt::Both] {
            let tm = Timing::Ease(EaseFunction::Steps(n, jump));
            assert!(!tm.is_finite(), "{tm:?}");
            assert_eq!(
                tm.check(),
                Err(TimingError::StepCount { count: n }),
                "{tm:?}"
            );
            // Applying one anyway (no validation) is linear, never a panic.
            for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
                assert_eq!(tm.apply(t), t, "{tm:?}");
            }
        }
    }
    let message = Timing::Ease(EaseFunction::Steps(usize::MAX, JumpAt::End))
        .check()
        .expect_err("huge")
        .to_string();
    assert!(message.contains(&usize::MAX.to_string()), "{message}");
    assert!(message.contains("1 to 10000"), "{message}");
    for n in [1, 2, 10, inbetween_curves::timing::MAX_EASE_STEPS] {
        for jump in [JumpAt::Start, JumpAt::End, JumpAt::None, JumpAt::Both] {
            let tm = Timing::Ease(EaseFunction::Steps(n, jump));
            assert_eq!(tm.check(), Ok(()), "{tm:?}");
            assert!(tm.is_finite());
        }
    }
    // The f32 parameters: NaN, infinities and the omega of 0 (0/0 inside) are refused as not finite.
    for omega in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.0, -0.0] {
        let tm = Timing::Ease(EaseFunction::Elastic(omega));
        assert_eq!(tm.check(), Err(TimingError::NotFinite), "{tm:?}");
        assert!(!tm.is_finite());
    }
    for omega in [1.0, -3.0, 1e-30, 1e30, f32::MAX, f32::MIN_POSITIVE] {
        let tm = Timing::Ease(EaseFunction::Elastic(omega));
        assert_eq!(tm.check(), Ok(()), "{tm:?}");
    }
    for bad in [f32::NAN, f32::INFINITY] {
        let tm = Timing::CubicBezier(CubicBezierTiming::new(0.1, bad, 0.5, 1.0));
        assert_eq!(tm.check(), Err(TimingError::NotFinite));
    }
}
