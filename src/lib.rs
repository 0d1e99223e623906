//! kneesim: the knee during flexion after Lee & Guo (J. Biomech. 2010) — femoral condyle rolling
//! and sliding on the tibia, the bio-joint knee (BJK) against the pin-joint (PJ) approximation,
//! and the internal knee loads with and without a rehabilitation exoskeleton — written to Rerun
//! recordings.
//!
//! The modules follow the pipeline: [`params`] → [`model`] → [`trajectory`] → [`contact`] →
//! [`knee`] → [`exoskeleton`] → [`dynamics`] → [`flexion`] → [`recording`]. Physics modules are
//! pure functions over plain data; only [`recording`] and [`readback`] know Rerun.

pub mod cli;
pub mod contact;
pub mod dynamics;
pub mod error;
pub mod exoskeleton;
pub mod flexion;
pub mod knee;
pub mod model;
pub mod params;
pub mod planar;
pub mod trajectory;

pub use error::InputError;
pub use model::{KneeCase, Model};
pub use params::Params;
pub mod readback;
pub mod recording;
pub mod summary;
pub mod sweep;

pub use readback::{RecordingFile, SeriesRow, nearest_theta, nearest_time, read_series, round_sig};
