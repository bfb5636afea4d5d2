//! Measurements on particle sets: heap angle of repose, bulk density, layer surface profile.
