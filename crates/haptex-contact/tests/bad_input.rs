//! Bad input gets a clear error naming the value, and leaves the state as it was.
#![allow(clippy::unwrap_used)]

mod common;

use haptex_contact::{ContactError, ContactInput, FingertipParams};

fn good(k: usize) -> ContactInput {
    common::press_rub(400 + k)
}

#[test]
fn bad_inputs_are_rejected_without_panic_or_state_change() {
    let p = FingertipParams::default();
    let mut a = common::fingertip("royal-target", p);
    let mut b = common::fingertip("royal-target", p);
    let bads: Vec<(ContactInput, &str)> = vec![
        (
            ContactInput {
                bone: [0.0, 0.0, -1e-4],
                ..good(0)
            },
            "bone.z = -0.0001 m: the phalanx is below the stand",
        ),
        (
            ContactInput {
                bone: [f64::NAN, 0.0, 4e-3],
                ..good(0)
            },
            "bone.x = NaN: must be finite",
        ),
        (
            ContactInput {
                bone: [0.0, 0.0, f64::INFINITY],
                ..good(0)
            },
            "bone.z = inf: must be finite",
        ),
        (
            ContactInput {
                normal: [0.0, f64::NEG_INFINITY, -1.0],
                ..good(0)
            },
            "normal.y = -inf",
        ),
        (
            ContactInput {
                dt_s: 0.0,
                ..good(0)
            },
            "dt_s = 0 s",
        ),
        (
            ContactInput {
                dt_s: -1e-3,
                ..good(0)
            },
            "dt_s = -0.001 s",
        ),
        (
            ContactInput {
                dt_s: f64::NAN,
                ..good(0)
            },
            "dt_s = NaN s",
        ),
        (
            ContactInput {
                t_s: f64::NAN,
                ..good(0)
            },
            "t_s = NaN",
        ),
        (
            ContactInput {
                normal: [0.0, 0.0, -2.0],
                ..good(0)
            },
            "length 2 is not 1",
        ),
        (
            ContactInput {
                normal: [1.0, 0.0, 0.0],
                ..good(0)
            },
            "normal.z = 0: the pad must face the stand",
        ),
    ];
    for k in 0..300 {
        let oa = a.tick(&good(k)).unwrap();
        // Every so often, a bad input into `a` only.
        if k.is_multiple_of(30) {
            let (u, msg) = &bads[(k / 30) % bads.len()];
            let e = a.tick(u).unwrap_err();
            assert!(e.to_string().contains(msg), "{e} lacks {msg:?}");
        }
        let ob = b.tick(&good(k)).unwrap();
        assert_eq!(format!("{oa:?}"), format!("{ob:?}"), "tick {k}");
    }
    // Variants are typed.
    let e = a.tick(&bads[0].0).unwrap_err();
    assert!(matches!(e, ContactError::BelowStand { .. }));
}

#[test]
fn a_deep_press_is_clamped_at_the_fabric_floor() {
    // The bone 0.1 mm above the stand: the pad's apex 4.9 mm below the cloth surface.
    let mut ft = common::fingertip("royal-target", FingertipParams::default());
    let o = ft
        .tick(&ContactInput {
            bone: [0.0, 0.0, 1e-4],
            ..good(0)
        })
        .unwrap();
    assert!(o.normal_n.is_finite() && o.normal_n > 0.0);
    assert!(o.thickness_m > 0.0);
    let floor = ft.stand().layer().t_min;
    assert!(o.thickness_m >= floor);
}

#[test]
fn a_tilted_pad_presses_at_its_apex() {
    // 30° tilt about y: the apex bone + d·n must be at the same height as for a straight
    // press, so the normal force is the same; the apex moves by d·sin 30° in x.
    let p = FingertipParams::default();
    let d = p.pad.depth_m;
    let (s, c) = (0.5f64, 0.75f64.sqrt());
    let z_apex = 0.3e-3;
    let mut straight = common::fingertip("royal-target", p);
    let mut tilted = common::fingertip("royal-target", p);
    let a = straight
        .tick(&ContactInput {
            bone: [0.0, 0.0, z_apex + d],
            ..good(0)
        })
        .unwrap();
    let b = tilted
        .tick(&ContactInput {
            bone: [-d * s, 0.0, z_apex + d * c],
            normal: [s, 0.0, -c],
            ..good(0)
        })
        .unwrap();
    assert!(a.normal_n > 0.0);
    assert!((a.normal_n - b.normal_n).abs() <= 1e-9 * a.normal_n);
    assert!(tilted.friction().proxy()[0].abs() < 1e-15);
}
