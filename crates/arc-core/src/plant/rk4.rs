//! Classic fixed-step fourth-order Runge–Kutta.

/// x + a·k, element by element.
#[inline]
pub fn axpy<const N: usize>(x: &[f64; N], a: f64, k: &[f64; N]) -> [f64; N] {
    let mut out = *x;
    for (o, kv) in out.iter_mut().zip(k) {
        *o += a * kv;
    }
    out
}

/// One RK4 step of ẋ = f(x) over h (the input is held by the caller's closure).
#[inline]
pub fn rk4_step<const N: usize>(
    f: impl Fn(&[f64; N]) -> [f64; N],
    x: &[f64; N],
    h: f64,
) -> [f64; N] {
    let k1 = f(x);
    let k2 = f(&axpy(x, 0.5 * h, &k1));
    let k3 = f(&axpy(x, 0.5 * h, &k2));
    let k4 = f(&axpy(x, h, &k3));
    let mut out = *x;
    let c = h / 6.0;
    for ((((o, a), b), cc), d) in out.iter_mut().zip(&k1).zip(&k2).zip(&k3).zip(&k4) {
        *o += c * (a + 2.0 * b + 2.0 * cc + d);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourth_order_on_exponential() {
        // ẋ = −x: one step's local error is h⁵/120 + O(h⁶); global error over [0,1] is O(h⁴).
        let err = |n: u32| {
            let h = 1.0 / n as f64;
            let mut x = [1.0];
            for _ in 0..n {
                x = rk4_step(|x| [-x[0]], &x, h);
            }
            (x[0] - (-1.0f64).exp()).abs()
        };
        let ratio = err(20) / err(40);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }
}
