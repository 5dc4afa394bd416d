//! The C ABI (src/ffi): misuse returns an error code and a message, never a crash; a
//! borrowed field is the simulation's own memory; the header declares what the source
//! exports. (The C example itself runs in `.ci/run`, `tests/c/run.sh`, against the
//! built cdylib.)

use lbrmt::ffi::*;
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};

fn message(buf: &[u8]) -> String {
    CStr::from_bytes_until_nul(buf)
        .unwrap()
        .to_string_lossy()
        .into_owned()
}

fn taylor_green() -> CString {
    CString::new(lbrmt::scenario::preset("taylor-green").unwrap().to_toml()).unwrap()
}

#[test]
fn misuse_returns_a_code_and_a_message() {
    let mut err = [0u8; 256];
    let e = err.as_mut_ptr().cast();
    unsafe {
        // Bad TOML and a null string: no handle, a message.
        let bad = CString::new("name = \"x\"\n[domain\n").unwrap();
        assert!(lbrmt_create(bad.as_ptr(), e, err.len()).is_null());
        assert!(message(&err).contains("case file"), "{}", message(&err));
        assert!(lbrmt_create(null(), e, err.len()).is_null());
        assert!(message(&err).contains("case_toml is a null pointer"));
        // A message longer than the buffer is cut, still NUL-terminated.
        let mut tiny = [0xffu8; 8];
        assert!(lbrmt_create(bad.as_ptr(), tiny.as_mut_ptr().cast(), tiny.len()).is_null());
        assert_eq!(message(&tiny).len(), 7);

        let sim = lbrmt_create(taylor_green().as_ptr(), e, err.len());
        assert!(!sim.is_null(), "{}", message(&err));
        assert_eq!(lbrmt_step(null_mut(), 1, e, err.len()), LBRMT_NULL);
        assert_eq!(lbrmt_step(sim, 3, null_mut(), 0), LBRMT_OK);
        let (mut nx, mut ny, mut steps) = (0usize, 0usize, 0u64);
        assert_eq!(lbrmt_dims(sim, &mut nx, &mut ny, &mut steps), LBRMT_OK);
        assert_eq!((nx, ny, steps), (64, 64, 3));
        assert_eq!(lbrmt_dims(sim, null_mut(), &mut ny, &mut steps), LBRMT_NULL);

        let name = CString::new("velocity_x").unwrap();
        let mut small = vec![0.0; 64 * 64 - 1];
        assert_eq!(
            lbrmt_copy_field(
                sim,
                name.as_ptr(),
                small.as_mut_ptr(),
                small.len(),
                e,
                err.len()
            ),
            LBRMT_BUFFER_TOO_SMALL
        );
        assert!(message(&err).contains("4095") && message(&err).contains("4096"));
        assert_eq!(
            lbrmt_copy_field(sim, name.as_ptr(), null_mut(), 4096, e, err.len()),
            LBRMT_NULL
        );
        let unknown = CString::new("vorticity").unwrap();
        let mut out = vec![0.0; 64 * 64];
        assert_eq!(
            lbrmt_copy_field(
                sim,
                unknown.as_ptr(),
                out.as_mut_ptr(),
                out.len(),
                e,
                err.len()
            ),
            LBRMT_UNKNOWN_FIELD
        );
        assert!(message(&err).contains("\"vorticity\"") && message(&err).contains("velocity_x"));
        let body = CString::new("body0_level_set").unwrap();
        assert_eq!(
            lbrmt_copy_field(
                sim,
                body.as_ptr(),
                out.as_mut_ptr(),
                out.len(),
                e,
                err.len()
            ),
            LBRMT_UNKNOWN_FIELD
        );
        let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
        assert_eq!(
            lbrmt_body_area_centroid(sim, 0, &mut area, &mut cx, &mut cy),
            LBRMT_ERROR
        );
        let mut count = 9;
        assert_eq!(lbrmt_body_count(sim, &mut count), LBRMT_OK);
        assert_eq!(count, 0);
        assert_eq!(
            lbrmt_set_body_force(sim, f64::NAN, 0.0, e, err.len()),
            LBRMT_ERROR
        );
        assert!(message(&err).contains("force.x = NaN"));
        lbrmt_destroy(sim);
        lbrmt_destroy(null_mut());
    }
}

#[test]
fn a_borrowed_field_is_the_simulations_memory_and_a_copy_equals_it() {
    let mut err = [0u8; 256];
    let e = err.as_mut_ptr().cast();
    let case = lbrmt::scenario::preset("cavity-disc").unwrap();
    let toml = CString::new(case.to_toml()).unwrap();
    let mut reference = case.simulation().unwrap();
    reference.run(20);
    unsafe {
        let sim = lbrmt_create(toml.as_ptr(), e, err.len());
        assert!(!sim.is_null(), "{}", message(&err));
        assert_eq!(lbrmt_step(sim, 20, e, err.len()), LBRMT_OK);
        for (name, grid) in [
            ("velocity_y", reference.uy()),
            ("force_x", reference.force()[0]),
        ] {
            let cname = CString::new(name).unwrap();
            let (mut data, mut first, mut stride) = (null(), 0usize, 0usize);
            assert_eq!(
                lbrmt_borrow_field(
                    sim,
                    cname.as_ptr(),
                    &mut data,
                    &mut first,
                    &mut stride,
                    e,
                    err.len()
                ),
                LBRMT_OK
            );
            let mut copy = vec![0.0; 200 * 200];
            assert_eq!(
                lbrmt_copy_field(
                    sim,
                    cname.as_ptr(),
                    copy.as_mut_ptr(),
                    copy.len(),
                    e,
                    err.len()
                ),
                LBRMT_OK
            );
            let expected = grid.to_vec();
            for j in 0..200 {
                for i in 0..200 {
                    let borrowed = *data.add(first + j * stride + i);
                    assert_eq!(
                        borrowed.to_bits(),
                        expected[j * 200 + i].to_bits(),
                        "{name} ({i}, {j})"
                    );
                    assert_eq!(copy[j * 200 + i].to_bits(), borrowed.to_bits());
                }
            }
        }
        let xi = CString::new("body0_xi_x").unwrap();
        let mut out = vec![0.0; 200 * 200];
        assert_eq!(
            lbrmt_copy_field(sim, xi.as_ptr(), out.as_mut_ptr(), out.len(), e, err.len()),
            LBRMT_OK
        );
        // At the disc's centre ξ ≈ x: it has hardly moved in 20 steps.
        let centre = 100 * 200 + 120;
        assert!((out[centre] - 120.5).abs() < 0.1, "{}", out[centre]);
        let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
        assert_eq!(
            lbrmt_body_area_centroid(sim, 0, &mut area, &mut cx, &mut cy),
            LBRMT_OK
        );
        let (a, c) = reference.body_area_and_centroid(0).unwrap();
        assert_eq!((area, cx, cy), (a, c[0], c[1]));
        lbrmt_destroy(sim);
    }
}

#[test]
fn the_header_declares_exactly_the_exported_functions() {
    let header = include_str!("../src/ffi/lbrmt.h");
    let source = include_str!("../src/ffi/mod.rs");
    let names = |text: &str, marker: &str| {
        let mut v: Vec<String> = text
            .match_indices(marker)
            .map(|(at, _)| {
                let rest = &text[at + marker.len()..];
                rest[..rest.find('(').unwrap()].trim().to_string()
            })
            .collect();
        v.sort();
        v.dedup();
        v
    };
    let exported = names(source, "pub unsafe extern \"C\" fn ");
    // Every `lbrmt_name(` in the header: a declared function.
    let mut declared: Vec<String> = header
        .match_indices("lbrmt_")
        .filter_map(|(at, _)| {
            let rest = &header[at..];
            let end = rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))?;
            rest[end..]
                .starts_with('(')
                .then(|| rest[..end].to_string())
        })
        .collect();
    declared.sort();
    declared.dedup();
    assert_eq!(exported.len(), 9, "{exported:?}");
    assert_eq!(declared, exported);
    assert_eq!(
        source.matches("#[unsafe(no_mangle)]").count(),
        exported.len()
    );
}
