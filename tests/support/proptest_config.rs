//! The proptest configuration of the hostile-input tests: a fixed seed and case count
//! unless `PROPTEST_CASES` / `PROPTEST_RNG_SEED` say otherwise, and no regression files
//! (minimal failures are kept as plain tests in the test files).

use proptest::test_runner::{Config, RngSeed};

/// `cases` cases from seed `seed`, shrinking at most `max_shrink_iters` times.
pub fn config(cases: u32, seed: u64, max_shrink_iters: u32) -> Config {
    let from_env = Config::default();
    Config {
        cases: if std::env::var_os("PROPTEST_CASES").is_some() {
            from_env.cases
        } else {
            cases
        },
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            from_env.rng_seed
        } else {
            RngSeed::Fixed(seed)
        },
        failure_persistence: None,
        max_shrink_iters,
        ..from_env
    }
}
