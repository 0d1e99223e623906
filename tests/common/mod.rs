//! Helpers shared by the command-line tests.

use std::path::Path;

/// The names of the files in `dir`, sorted (empty if it does not exist).
pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Every query of every blueprint view in `rrd` matches an entity logged in it (a query that
/// matches nothing opens as an empty plot, silently). Returns the number of queries.
#[allow(dead_code)] // not every test crate uses every helper
pub fn assert_blueprint_matches(rrd: &Path) -> usize {
    let entities = kneesim::RecordingFile::open(rrd)
        .unwrap_or_else(|e| panic!("{}: {e}", rrd.display()))
        .entities();
    let mut n = 0;
    for (origin, queries) in kneesim::RecordingFile::blueprint_views(rrd).expect("a blueprint") {
        assert!(!queries.is_empty(), "a view of {origin} without queries");
        for q in queries {
            assert!(
                kneesim::query_matches(&q, &entities) > 0,
                "{}: `{q}` (origin {origin}) matches nothing",
                rrd.display()
            );
            n += 1;
        }
    }
    n
}
