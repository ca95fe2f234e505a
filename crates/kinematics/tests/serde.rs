//! The `serde` feature: `Channels` (a nalgebra matrix) goes through JSON in its channel order.
#![cfg(feature = "serde")]

use sac_kinematics::{Channels, channels};

#[test]
fn channels_round_trip_in_channel_order() {
    let c: Channels<f32, 3> = channels([1.0, 2.0, 3.0], [-0.5, 0.25, 4.0]);
    let json = serde_json::to_string(&c).unwrap();
    // nalgebra writes its column-major storage: positions first, then velocities.
    assert_eq!(json, "[1.0,2.0,3.0,-0.5,0.25,4.0]");
    let back: Channels<f32, 3> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, c);
}
