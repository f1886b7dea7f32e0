//! Shared by the labelling stage: the exponential integral E1 and the scaled ratios of it that the
//! spread inlier model's density and its EM step need, accurate over the whole range of arguments.

/// Beyond this x, e^-x is 0 in f64.
pub(crate) const EXP_UNDERFLOW: f64 = 745.2;

/// The exponential integral E1(x) = int_x^inf e^-t / t dt, x > 0 (infinite at 0).
pub(crate) fn exp_integral(x: f64) -> f64 {
    exp_integral_and_ratio(x).0
}

/// E1(x) and e^-x / E1(x) (infinite and 0 at 0; the ratio about x + 1 for large x), from one power
/// series or continued fraction, without under- or overflow of the ratio.
pub(crate) fn exp_integral_and_ratio(x: f64) -> (f64, f64) {
    if x <= 0.0 {
        (f64::INFINITY, 0.0)
    } else if x <= 1.0 {
        let e1 = small_exp_integral(x);
        (e1, (-x).exp() / e1)
    } else {
        let scaled = scaled_exp_integral(x);
        ((-x).exp() * scaled, 1.0 / scaled)
    }
}

/// E1(x) for 0 < x <= 1 by its power series, -gamma - ln x - sum_k (-x)^k / (k k!).
fn small_exp_integral(x: f64) -> f64 {
    const EULER: f64 = 0.577_215_664_901_532_9;
    let (mut sum, mut term) = (0.0, 1.0);
    for k in 1..60 {
        term *= -x / k as f64;
        let add = term / k as f64;
        sum += add;
        if add.abs() <= 1e-17 * sum.abs() {
            break;
        }
    }
    -EULER - x.ln() - sum
}

/// e^x E1(x) for x > 1 by the continued fraction 1 / (x + 1 - 1 / (x + 3 - 4 / (x + 5 - ...)))
/// (modified Lentz; relative error about 1e-15).
pub(crate) fn scaled_exp_integral(x: f64) -> f64 {
    let tiny = 1e-300;
    let mut b = x + 1.0;
    let mut c = 1.0 / tiny;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..200 {
        let a = -((i * i) as f64);
        b += 2.0;
        d = 1.0 / (a * d + b);
        c = b + a / c;
        let delta = c * d;
        h *= delta;
        if (delta - 1.0).abs() <= 1e-16 {
            break;
        }
    }
    h
}
