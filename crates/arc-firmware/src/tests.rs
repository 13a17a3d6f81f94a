use super::*;

#[test]
fn fnv1a_matches_the_published_test_vectors() {
    // Fowler–Noll–Vo reference values for FNV-1a 64.
    let h = |b: &[u8]| {
        let mut f = Fnv1a::new();
        f.write_bytes(b);
        f.finish()
    };
    assert_eq!(h(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(h(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(h(b"foobar"), 0x8594_4171_f739_67e8);
}

#[test]
fn the_paper_flight_dips_and_recovers_like_the_cross_check() {
    // docs/derivation.md §13: the payload makes ARC dip 0.1462 m.
    let s = fly(&Scenario::paper()).unwrap();
    assert_eq!(s.steps, 30_000);
    assert!(!s.stopped);
    assert_eq!(s.rejected, 0);
    assert!(
        (s.max_drop - 0.1462).abs() <= 0.01 * 0.1462,
        "dip {}",
        s.max_drop
    );
    let [_, _, z, ..] = s.final_state;
    assert!((z - 1.0).abs() < 0.02, "final z {z}");
    // θ̂1 adapts towards cT/(m + 0.4).
    let theta1 = 12.0 / (1.73 + 0.4);
    assert!(
        (s.theta_hat[0] - theta1).abs() < 0.03 * theta1,
        "theta_hat1 {}",
        s.theta_hat[0]
    );
}

#[test]
fn the_digest_is_repeatable_and_sees_every_period() {
    let mut sc = Scenario::paper();
    sc.steps = 2_000;
    sc.payload_step = 1_500;
    let a = fly(&sc).unwrap();
    let b = fly(&sc).unwrap();
    assert_eq!(a.digest, b.digest);
    // The digest is over what the callback sees, in that order, then the final state.
    let mut h = Fnv1a::new();
    let c = fly_with(&sc, |_, s, w| {
        h.write_all(s);
        h.write_all(w);
    })
    .unwrap();
    h.write_all(&c.final_state);
    assert_eq!(h.finish(), a.digest);
    // A different flight gives a different digest.
    sc.payload_step = 1_501;
    assert_ne!(fly(&sc).unwrap().digest, a.digest);
}
