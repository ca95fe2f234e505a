//! The `serde` feature: what it derives, through JSON.
#![cfg(feature = "serde")]

use sac_scalar::{ParamError, ParamErrorKind};

#[test]
fn param_error_kinds_round_trip_with_kebab_case_names() {
    for (kind, json) in [
        (ParamErrorKind::NonFinite, "\"non-finite\""),
        (ParamErrorKind::NonPositive, "\"non-positive\""),
        (ParamErrorKind::Negative, "\"negative\""),
        (ParamErrorKind::OutOfRange, "\"out-of-range\""),
    ] {
        assert_eq!(serde_json::to_string(&kind).unwrap(), json);
        assert_eq!(serde_json::from_str::<ParamErrorKind>(json).unwrap(), kind);
    }
    assert!(serde_json::from_str::<ParamErrorKind>("\"NonFinite\"").is_err());
}

#[test]
fn a_param_error_serializes_as_its_kind_and_field() {
    assert_eq!(
        serde_json::to_string(&ParamError::NonPositive("dt")).unwrap(),
        r#"{"non-positive":"dt"}"#
    );
}
