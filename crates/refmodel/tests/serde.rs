//! The `serde` feature: a reference model reads and writes as its parameters.
#![cfg(feature = "serde")]

use sac_refmodel::ReferenceModel;

#[test]
fn a_model_round_trips_as_its_parameters() {
    let model = ReferenceModel::<f64>::new(12.5, 0.75, 2e-3).unwrap();
    let json = serde_json::to_string(&model).unwrap();
    assert_eq!(json, r#"{"omega_n":12.5,"zeta":0.75,"dt":0.002}"#);
    // Read back, it is discretised again: the same model, bit for bit.
    let back: ReferenceModel<f64> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, model);
    let paper: ReferenceModel<f32> =
        serde_json::from_str(r#"{"omega_n":10.0,"zeta":0.9,"dt":0.001}"#).unwrap();
    assert_eq!(paper, ReferenceModel::paper(1e-3).unwrap());
}

#[test]
fn reading_a_model_validates_it() {
    let bad =
        serde_json::from_str::<ReferenceModel<f64>>(r#"{"omega_n":10.0,"zeta":0.0,"dt":0.001}"#);
    assert_eq!(
        bad.unwrap_err().to_string(),
        "`zeta` must be greater than zero"
    );
    let unknown = serde_json::from_str::<ReferenceModel<f64>>(
        r#"{"omega_n":10.0,"zeta":0.9,"dt":0.001,"ad":1}"#,
    );
    assert!(
        unknown
            .unwrap_err()
            .to_string()
            .contains("unknown field `ad`")
    );
    let missing = serde_json::from_str::<ReferenceModel<f64>>(r#"{"omega_n":10.0,"zeta":0.9}"#);
    assert!(
        missing
            .unwrap_err()
            .to_string()
            .contains("missing field `dt`")
    );
}
