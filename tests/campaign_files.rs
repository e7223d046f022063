//! The committed campaign files (docs/campaigns/, docs/reproduction.md "The
//! long runs: a campaign") are valid campaigns and sample at least the
//! strain the paper's protocol asks for at each of their rates: an edit that
//! breaks a file, or shortens a run below its target, fails here.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use jam::run::campaign::{self, Campaign};
use std::path::Path;

/// (file, N, [(rate, least strain sampled over all replicas)]).
type Target = (&'static str, usize, &'static [(f64, f64)]);

const TARGETS: &[Target] = &[
    (
        "ell-65536.toml",
        65536,
        &[(1e-4, 200.0), (5e-5, 100.0), (2e-5, 50.0)],
    ),
    ("ell-262144.toml", 262144, &[(1e-5, 10.0), (5e-6, 6.0)]),
];

#[test]
fn campaign_files_load_and_reach_their_strains() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/campaigns");
    for (file, n, targets) in TARGETS {
        let c = Campaign::load(&dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(c.run.n, *n, "{file}");
        assert_eq!(c.chains.len(), 1, "{file}: one chain at phi_J");
        let chain = &c.chains[0];
        assert_eq!(chain.phi, 0.8433, "{file}");
        for (rate, least) in *targets {
            let r = chain
                .rates
                .iter()
                .find(|r| r.rate == *rate)
                .unwrap_or_else(|| panic!("{file}: no rate {rate}"));
            let sampled = c.replicas as f64 * (r.strain - r.transient);
            assert!(
                sampled >= *least,
                "{file}: {rate} samples {sampled} strain units, the target is {least}"
            );
        }
        // One task per replica, each running the whole chain in order.
        let tasks = campaign::plan(&c);
        assert_eq!(tasks.len(), c.replicas, "{file}");
        assert!(tasks.iter().all(|t| t.dirs.len() == chain.rates.len()));
        campaign::sbatch_script(&c, Path::new("/opt/jam")).unwrap();
    }
}
