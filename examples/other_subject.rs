//! Another subject's geometry from a TOML file, written to its own recordings:
//!
//! ```text
//! cargo run --release --example other_subject -- [PARAMS.toml] [OUT_DIR]
//! ```
//!
//! Defaults: `examples/subject_tall.toml` and `recordings/subject_tall/`.

use std::path::PathBuf;

use kneesim::app::write_recordings;
use kneesim::recording::{RecordingKind, check_size};
use kneesim::{Model, Params};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let file = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "examples/subject_tall.toml".into()),
    );
    let out = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "recordings/subject_tall".into()),
    );

    // Load and validate: every bad value is reported with its key and allowed range.
    let model = Model::new(Params::from_file(&file)?)?;
    check_size(&model, &RecordingKind::ALL)?;

    kneesim::output::check_dir(&out)?;
    for (path, _) in write_recordings(&model, &out, &RecordingKind::ALL, false)? {
        println!("wrote {}", path.display());
    }
    // The same numbers `kneesim summary --params FILE` prints.
    print!("{}", kneesim::summary::compute(&model)?);
    Ok(())
}
